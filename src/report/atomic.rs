//! Atomic writes of report files and report folders.
//!
//! Every file is written to a temporary name in the target directory and renamed into place,
//! and a report directory is assembled under a temporary name and swapped in only when
//! complete, so an interrupted run leaves the previous report or the new one, never a
//! half-written file. A file is flushed to disk before it is renamed into place; the files of a
//! report directory are flushed together, all at once, just before the directory is swapped in
//! (one journal commit instead of one per file). A command's folder is recognised by its key
//! file and replaced only when it is that command's ([`write_owned_report_dir`]).

use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use crate::error::Error;

/// Report directories being assembled ([`write_report_dir`]): their files are flushed to disk
/// together when the directory is complete, not one by one.
static STAGING: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

fn flushed_with_directory(dir: &Path) -> bool {
    STAGING
        .lock()
        .map(|dirs| dirs.iter().any(|d| d == dir))
        .unwrap_or(false)
}

/// Flushes every file of `dir` to disk, each on its own thread so that the file system commits
/// them together, then the directory itself.
fn sync_directory(dir: &Path) -> std::io::Result<()> {
    let files: Vec<PathBuf> = fs::read_dir(dir)?
        .map(|e| e.map(|e| e.path()))
        .collect::<std::io::Result<_>>()?;
    let files: Vec<&PathBuf> = files.iter().filter(|p| p.is_file()).collect();
    for group in files.chunks(32) {
        std::thread::scope(|scope| {
            let handles: Vec<_> = group
                .iter()
                .map(|p| scope.spawn(move || fs::File::open(p)?.sync_all()))
                .collect();
            handles.into_iter().try_for_each(|h| {
                h.join()
                    .unwrap_or_else(|_| Err(std::io::Error::other("flushing a report file")))
            })
        })?;
    }
    fs::File::open(dir)?.sync_all()
}

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    let werr = |source| Error::Write {
        path: path.display().to_string(),
        source,
    };
    let dir = path.parent().unwrap_or_else(|| Path::new("."));
    if !dir.as_os_str().is_empty() {
        fs::create_dir_all(dir).map_err(werr)?;
    }
    let file_name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".into());
    let tmp = dir.join(format!(".{file_name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        if !flushed_with_directory(dir) {
            f.sync_all()?;
        }
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result.map_err(werr)
}

/// Builds a report directory `parent/name` atomically: `fill` writes into a fresh temporary
/// directory, which then replaces any previous `parent/name` in one step — on Linux an atomic
/// exchange of the two directories (`renameat2(RENAME_EXCHANGE)`), so an interrupted run
/// leaves either the previous report or the new one, never neither. Where the exchange is not
/// available (another OS, or a file system without it) the previous report is moved aside
/// first, and restored if the new one cannot be moved in.
pub fn write_report_dir(
    parent: &Path,
    name: &str,
    fill: impl FnOnce(&Path) -> Result<(), Error>,
) -> Result<PathBuf, Error> {
    let target = parent.join(name);
    let werr = |p: &Path| {
        let p = p.display().to_string();
        move |source| Error::Write { path: p, source }
    };
    fs::create_dir_all(parent).map_err(werr(parent))?;
    let pid = std::process::id();
    let staging = parent.join(format!(".{name}.new-{pid}"));
    let _ = fs::remove_dir_all(&staging);
    fs::create_dir_all(&staging).map_err(werr(&staging))?;
    if let Ok(mut dirs) = STAGING.lock() {
        dirs.push(staging.clone());
    }
    let filled = fill(&staging).and_then(|()| sync_directory(&staging).map_err(werr(&staging)));
    if let Ok(mut dirs) = STAGING.lock() {
        dirs.retain(|d| d != &staging);
    }
    if let Err(e) = filled {
        let _ = fs::remove_dir_all(&staging);
        return Err(e);
    }
    if target.exists() && exchange(&staging, &target) {
        // `staging` now holds the previous report.
        let _ = fs::remove_dir_all(&staging);
        return Ok(target);
    }
    let old = parent.join(format!(".{name}.old-{pid}"));
    if target.exists() {
        fs::rename(&target, &old).map_err(werr(&target))?;
    }
    if let Err(source) = fs::rename(&staging, &target) {
        // Put the previous report back rather than leave none.
        if old.exists() {
            let _ = fs::rename(&old, &target);
        }
        return Err(Error::Write {
            path: target.display().to_string(),
            source,
        });
    }
    let _ = fs::remove_dir_all(&old);
    Ok(target)
}

/// [`write_report_dir`] for a folder that belongs to one command, recognised by its key file
/// (`modal.json` for `analyze`, `sweep.json` for `sweep`, …): an existing `parent/name` is
/// replaced only when it is empty or holds `key_file`. Anything else there — another
/// command's report whose folder name happens to match, or a user's own folder given as
/// `--out` — is refused (exit 2) and left untouched.
pub fn write_owned_report_dir(
    parent: &Path,
    name: &str,
    key_file: &str,
    fill: impl FnOnce(&Path) -> Result<(), Error>,
) -> Result<PathBuf, Error> {
    check_report_dir_owner(parent, name, key_file)?;
    write_report_dir(parent, name, fill)
}

/// The check of [`write_owned_report_dir`] alone, for a command to refuse a folder before its
/// work rather than after.
pub fn check_report_dir_owner(parent: &Path, name: &str, key_file: &str) -> Result<(), Error> {
    let target = parent.join(name);
    let replaceable = match fs::symlink_metadata(&target) {
        Err(_) => true,
        Ok(meta) if meta.is_dir() => {
            target.join(key_file).is_file()
                || fs::read_dir(&target).is_ok_and(|mut entries| entries.next().is_none())
        }
        Ok(_) => false,
    };
    if !replaceable {
        return Err(Error::invalid(
            "command line",
            "--out",
            format!(
                "{} exists and holds no {key_file}, so it is not this command's report folder \
                 (another command's report of the same name, or other files); it is left \
                 untouched: remove it, rename the design or choose another --out",
                target.display()
            ),
        ));
    }
    Ok(())
}

/// Atomically swaps two existing paths; `false` where the system cannot.
#[cfg(any(target_os = "linux", target_os = "android"))]
fn exchange(a: &Path, b: &Path) -> bool {
    use rustix::fs::{renameat_with, RenameFlags, CWD};
    renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE).is_ok()
}

#[cfg(not(any(target_os = "linux", target_os = "android")))]
fn exchange(_: &Path, _: &Path) -> bool {
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entries(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(dir)
            .expect("read_dir")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn a_report_directory_is_replaced_whole_and_nothing_is_left_behind() {
        let tmp = tempfile::tempdir().expect("tempdir");
        let write = |file: &str| {
            write_report_dir(tmp.path(), "r", |dir| {
                write_atomic(&dir.join(file), file.as_bytes())
            })
            .expect("report written")
        };
        let target = write("first.txt");
        assert_eq!(entries(&target), ["first.txt"]);
        write("second.txt");
        assert_eq!(entries(&target), ["second.txt"], "the old files are gone");
        assert_eq!(
            entries(tmp.path()),
            ["r"],
            "no staging or old directory left"
        );
        // A failing fill leaves the previous report untouched.
        let failed = write_report_dir(tmp.path(), "r", |_| {
            Err(Error::invalid("x", "y", "fill failed"))
        });
        assert!(failed.is_err());
        assert_eq!(entries(&target), ["second.txt"]);
        assert_eq!(entries(tmp.path()), ["r"]);
    }

    #[test]
    fn an_owned_report_folder_replaces_only_its_own_kind() {
        let tmp = tempfile::tempdir().expect("tempdir");
        let write = |key: &str| {
            write_owned_report_dir(tmp.path(), "r", key, |dir| {
                write_atomic(&dir.join(key), b"{}")
            })
        };
        // Absent, then its own kind: written and replaced.
        write("modal.json").expect("absent folder");
        write("modal.json").expect("own kind");
        // Another command's key file: refused, the folder untouched.
        let err = write("sweep.json").expect_err("another kind");
        assert!(err.is_input_error());
        assert!(err.to_string().contains("sweep.json"), "{err}");
        assert_eq!(entries(&tmp.path().join("r")), ["modal.json"]);
        // A user's folder of other files, and a plain file: refused.
        fs::create_dir(tmp.path().join("mine")).expect("mkdir");
        fs::write(tmp.path().join("mine").join("notes.txt"), "keep").expect("write");
        fs::write(tmp.path().join("file"), "keep").expect("write");
        for name in ["mine", "file"] {
            let r = write_owned_report_dir(tmp.path(), name, "modal.json", |_| Ok(()));
            assert!(r.is_err(), "{name} replaced");
        }
        assert_eq!(entries(&tmp.path().join("mine")), ["notes.txt"]);
        // An empty folder is taken.
        fs::create_dir(tmp.path().join("empty")).expect("mkdir");
        write_owned_report_dir(tmp.path(), "empty", "modal.json", |dir| {
            write_atomic(&dir.join("modal.json"), b"{}")
        })
        .expect("empty folder");
        assert_eq!(entries(&tmp.path().join("empty")), ["modal.json"]);
    }

    #[cfg(any(target_os = "linux", target_os = "android"))]
    #[test]
    fn exchange_swaps_two_directories_in_one_step() {
        // tmpfs, ext4, xfs and btrfs support RENAME_EXCHANGE; the test directory lives on one
        // of them here.
        let tmp = tempfile::tempdir().expect("tempdir");
        let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
        for (d, f) in [(&a, "in_a"), (&b, "in_b")] {
            fs::create_dir(d).expect("mkdir");
            fs::write(d.join(f), f).expect("write");
        }
        assert!(exchange(&a, &b));
        assert_eq!(entries(&a), ["in_b"]);
        assert_eq!(entries(&b), ["in_a"]);
    }
}
