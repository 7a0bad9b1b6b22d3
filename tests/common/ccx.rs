//! Running CalculiX 2.20 (`ccx`) on an exported deck and reading its `.dat` tables, for the
//! tests that cross-check flapmodal against it. Without `ccx` on the PATH those tests print a
//! notice and return.

use std::process::Command;

/// The heading of ccx's frequency table.
pub const EIGENVALUE_OUTPUT: &str = "E I G E N V A L U E   O U T P U T";
/// The heading of ccx's buckling-factor table.
pub const BUCKLING_OUTPUT: &str = "B U C K L I N G   F A C T O R   O U T P U T";

/// True when `ccx` can be started; prints a notice naming `test` otherwise.
pub fn available(test: &str) -> bool {
    match Command::new("ccx").arg("-v").output() {
        Ok(_) => true,
        Err(_) => {
            println!(
                "SKIPPED {test}: ccx (CalculiX 2.20) is not on PATH; install it with `apt-get install -y calculix-ccx`"
            );
            false
        }
    }
}

/// Runs ccx on `deck` in a temporary directory (one thread); returns the `.dat` text. Fails the
/// test when ccx reports an error or writes no `.dat`.
pub fn run(deck: &str) -> String {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(dir.path().join("model.inp"), deck).expect("write deck");
    let output = Command::new("ccx")
        .args(["-i", "model"])
        .current_dir(dir.path())
        .env("OMP_NUM_THREADS", "1")
        .output()
        .expect("run ccx");
    let log = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success() && !log.contains("*ERROR"),
        "ccx reported an error:\n{log}\n--- deck ---\n{deck}"
    );
    let dat = std::fs::read_to_string(dir.path().join("model.dat"))
        .unwrap_or_else(|e| panic!("ccx wrote no .dat ({e}):\n{log}"));
    assert!(!dat.is_empty(), "ccx wrote an empty .dat:\n{log}");
    dat
}

/// Column `col` of the numbered rows (`width` fields, the first a mode number) of the last
/// table headed `heading`, up to the participation or effective-mass tables that follow it.
pub fn table(dat: &str, heading: &str, width: usize, col: usize) -> Vec<f64> {
    let mut out = Vec::new();
    let mut inside = false;
    for line in dat.lines() {
        if line.contains(heading) {
            inside = true;
            out.clear();
            continue;
        }
        if !inside {
            continue;
        }
        if line.contains("P A R T I C I P A T I O N") || line.contains("E F F E C T I V E") {
            inside = false;
            continue;
        }
        let f: Vec<&str> = line.split_whitespace().collect();
        if f.len() == width && f[0].parse::<usize>().is_ok() {
            out.push(f[col].parse().expect("number"));
        }
    }
    out
}

/// Frequencies (Hz) of the frequency table: MODE NO, EIGENVALUE, RAD/TIME, CYCLES/TIME,
/// IMAGINARY PART.
pub fn frequencies(dat: &str) -> Vec<f64> {
    table(dat, EIGENVALUE_OUTPUT, 5, 3)
}

/// The `*NODE PRINT` U table of a `*STEADY STATE DYNAMICS` step for one ccx `node`: per
/// frequency (Hz) the real and imaginary parts of (ux, uy, uz). ccx prints each frequency's
/// real part first, then its imaginary part, both headed "displacements … and time f".
pub fn steady_state_displacements(dat: &str, node: usize) -> Vec<(f64, [f64; 3], [f64; 3])> {
    let mut blocks: Vec<(f64, [f64; 3])> = Vec::new();
    let mut time = None;
    for line in dat.lines() {
        if line.contains("displacements (vx,vy,vz)") {
            time = line
                .split_whitespace()
                .last()
                .and_then(|t| t.parse::<f64>().ok());
            continue;
        }
        if line.chars().any(|c| c.is_ascii_alphabetic() && c != 'E') {
            // Another table (the participation factors of the next frequency).
            time = None;
            continue;
        }
        let f: Vec<&str> = line.split_whitespace().collect();
        if let (Some(t), 4) = (time, f.len()) {
            if f[0].parse::<usize>().ok() == Some(node) {
                let v = [1, 2, 3].map(|i| f[i].parse::<f64>().expect("number"));
                blocks.push((t, v));
            }
        }
    }
    blocks
        .chunks(2)
        .filter(|c| c.len() == 2)
        .map(|c| (c[0].0, c[0].1, c[1].1))
        .collect()
}
