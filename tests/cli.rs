//! The `flapmodal` binary end to end: the `--json` contract, report files, several designs,
//! option overrides, exit codes and messages on bad input, the schema command, each command's
//! own output folder, a reader that closes stdout early, and the help text.

use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use serde_json::Value;

fn flapmodal(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_flapmodal"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run flapmodal")
}

fn stdout_json(out: &Output) -> Value {
    let text = String::from_utf8_lossy(&out.stdout);
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("stdout is not JSON ({e}):\n{text}"))
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn path_str(p: &Path) -> &str {
    p.to_str().expect("utf-8 temp path")
}

/// Checks one design's report against the `--json` contract.
fn check_contract(report: &Value, name: &str, modes: usize) {
    assert_eq!(report["name"], name);
    assert!(report["dofs"].as_u64().expect("dofs") > 0);
    assert!(report["total_mass"].as_f64().expect("total_mass") > 0.0);
    assert!(
        report.get("rayleigh").is_some(),
        "rayleigh key (object or null)"
    );
    let list = report["modes"].as_array().expect("modes");
    assert_eq!(list.len(), modes);
    for (i, m) in list.iter().enumerate() {
        assert_eq!(m["mode"].as_u64(), Some(i as u64 + 1));
        let kind = m["kind"].as_str().expect("kind");
        assert!(kind == "elastic" || kind == "rigid", "{kind}");
        let f = m["frequency_hz"].as_f64().expect("frequency_hz");
        let w = m["angular_frequency"].as_f64().expect("angular_frequency");
        assert!((w - 2.0 * std::f64::consts::PI * f).abs() <= 1e-9 * w.max(1.0));
        if kind == "rigid" {
            assert!(m["damping_ratio"].is_null());
        } else {
            assert!(m["damping_ratio"].as_f64().is_some());
        }
        for d in ["ux", "uy", "uz"] {
            let v = m["effective_mass_fraction"][d].as_f64().expect("fraction");
            assert!((-1e-12..=1.0 + 1e-9).contains(&v));
        }
        assert!(m["max_displacement"].as_f64().expect("max_displacement") > 0.0);
    }
}

#[test]
fn timings_go_to_stderr_and_leave_the_json_alone() {
    // `--timings` prints one line per design with every stage, each a finite non-negative
    // number of seconds; stdout stays the same JSON as without it.
    let tmp = tempfile::tempdir().expect("tempdir");
    let args = [
        "analyze",
        "cases/cantilever-beam.json",
        "--json",
        "--out",
        path_str(tmp.path()),
    ];
    let plain = flapmodal(&args);
    let mut with = args.to_vec();
    with.push("--timings");
    let timed = flapmodal(&with);
    assert!(timed.status.success(), "{}", stderr(&timed));
    assert_eq!(stdout_json(&timed), stdout_json(&plain));
    let err = stderr(&timed);
    let line = err
        .lines()
        .find(|l| l.starts_with("timings: cases/cantilever-beam.json: "))
        .unwrap_or_else(|| panic!("no timings line in {err}"));
    for stage in ["mesh", "assembly", "solve", "post-processing", "report"] {
        let rest = line
            .split(&format!("{stage} "))
            .nth(1)
            .unwrap_or_else(|| panic!("{stage} missing: {line}"));
        let seconds: f64 = rest
            .split(' ')
            .next()
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("{stage} has no number: {line}"));
        assert!(seconds.is_finite() && seconds >= 0.0, "{line}");
    }
}

#[test]
fn analyze_json_prints_the_contract_and_writes_the_report() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let out = flapmodal(&[
        "analyze",
        "cases/cantilever-beam.json",
        "--json",
        "--out",
        path_str(tmp.path()),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(out.status.code(), Some(0));
    let report = stdout_json(&out);
    check_contract(&report, "cantilever-beam", 5);
    // The case's first mode: Euler–Bernoulli 8.3552 Hz (references.md; steel 1 m cantilever,
    // 20 × 10 mm), the Timoshenko element 1e-4 below it (shear of a 10 mm deep bar).
    let f1 = report["modes"][0]["frequency_hz"].as_f64().expect("f1");
    assert!((f1 - 8.3552).abs() / 8.3552 < 2e-4, "{f1}");
    assert!(report["rayleigh"]["alpha"].as_f64().is_some());
    assert!(report["rayleigh"]["beta"].as_f64().is_some());

    let dir: PathBuf = tmp.path().join("cantilever-beam");
    let written: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("modal.json")).expect("modal.json"))
            .expect("modal.json is JSON");
    assert_eq!(written, report);
    let csv = std::fs::read_to_string(dir.join("modes.csv")).expect("modes.csv");
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + 5, "{csv}");
    assert!(lines[0].starts_with("mode,kind,frequency_hz"));
    assert!(lines[1].starts_with("1,elastic,"));
    // Nothing else is left in the output directory (no temporary files).
    let entries: Vec<_> = std::fs::read_dir(tmp.path())
        .expect("read out")
        .map(|e| e.expect("entry").file_name())
        .collect();
    assert_eq!(entries, vec![std::ffi::OsString::from("cantilever-beam")]);
}

#[test]
fn several_files_give_a_json_array() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let out = flapmodal(&[
        "analyze",
        "cases/cantilever-beam.json",
        "cases/free-free-beam.json",
        "--json",
        "--out",
        path_str(tmp.path()),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let reports = stdout_json(&out);
    let list = reports.as_array().expect("an array for several files");
    assert_eq!(list.len(), 2);
    check_contract(&list[0], "cantilever-beam", 5);
    check_contract(&list[1], "free-free-beam", 10);
    // The free–free bar: six rigid modes first.
    let kinds: Vec<&str> = list[1]["modes"]
        .as_array()
        .expect("modes")
        .iter()
        .map(|m| m["kind"].as_str().expect("kind"))
        .collect();
    assert_eq!(
        &kinds[..7],
        &["rigid", "rigid", "rigid", "rigid", "rigid", "rigid", "elastic"]
    );
    for name in ["cantilever-beam", "free-free-beam"] {
        assert!(tmp.path().join(name).join("modal.json").is_file());
        assert!(tmp.path().join(name).join("modes.csv").is_file());
    }
}

#[test]
fn modes_option_overrides_the_design() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let out = flapmodal(&[
        "analyze",
        "cases/cantilever-beam.json",
        "--json",
        "--modes",
        "3",
        "--solver",
        "dense",
        "--out",
        path_str(tmp.path()),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let report = stdout_json(&out);
    check_contract(&report, "cantilever-beam", 3);
    assert_eq!(report["solver"], "dense");
}

#[test]
fn table_output_names_the_report_directory() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let out = flapmodal(&[
        "analyze",
        "cases/frame-joint.json",
        "--out",
        path_str(tmp.path()),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("frame-joint"), "{text}");
    assert!(text.contains("report:"), "{text}");
    assert!(tmp.path().join("frame-joint").join("modal.json").is_file());
}

#[test]
fn bad_file_exits_2_names_the_file_and_writes_nothing() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let bad = tmp.path().join("broken-design.json");
    std::fs::write(
        &bad,
        "{\n  \"name\": \"broken\",\n  \"points\": [[0, 0, 0],]\n}\n",
    )
    .expect("write");
    let out_dir = tmp.path().join("out");
    let out = flapmodal(&[
        "analyze",
        path_str(&bad),
        "--json",
        "--out",
        path_str(&out_dir),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(err.starts_with("error:"), "{err}");
    assert!(err.contains("broken-design.json"), "{err}");
    assert!(err.contains(":3:"), "line number missing: {err}");
    assert!(out.stdout.is_empty());
    assert!(!out_dir.exists(), "a report was written for a bad design");

    // A valid JSON file that is not a valid design: same exit code, key path named.
    let invalid = tmp.path().join("invalid-design.json");
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/cantilever-beam.json"),
    )
    .expect("case")
    .replace("\"density\": 7850.0", "\"density\": -7850.0");
    std::fs::write(&invalid, text).expect("write");
    let out = flapmodal(&["analyze", path_str(&invalid), "--out", path_str(&out_dir)]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(
        err.starts_with("error:") && err.contains("invalid-design.json"),
        "{err}"
    );
    assert!(err.contains("materials.steel.density"), "{err}");
    assert!(!out_dir.exists());

    // A missing file.
    let missing = tmp.path().join("no-such-design.json");
    let out = flapmodal(&["analyze", path_str(&missing), "--out", path_str(&out_dir)]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("no-such-design.json"));
    assert!(!out_dir.exists());
}

#[test]
fn bad_options_exit_2() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let out = flapmodal(&[
        "analyze",
        "cases/cantilever-beam.json",
        "--modes",
        "0",
        "--out",
        path_str(tmp.path()),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(
        err.starts_with("error:") && err.contains("--modes"),
        "{err}"
    );
    assert!(!tmp.path().join("cantilever-beam").exists());
}

#[test]
fn schema_prints_a_json_schema() {
    let out = flapmodal(&["schema"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let schema = stdout_json(&out);
    let properties = schema["properties"].as_object().expect("properties");
    for key in [
        "name",
        "materials",
        "points",
        "beams",
        "shells",
        "supports",
        "damping",
        "harmonic",
    ] {
        assert!(properties.contains_key(key), "schema lacks {key}");
    }
}

#[test]
fn schema_requirements_prints_the_requirements_schema() {
    let out = flapmodal(&["schema", "--requirements"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let schema = stdout_json(&out);
    let properties = schema["properties"].as_object().expect("properties");
    // The top-level keys of `optimize::actuator::Requirements` (cases/requirements.json).
    for key in [
        "name",
        "time_ratio",
        "time_ratio_tolerance",
        "flapping_amplitude_deg",
        "flapping_amplitude_tolerance_deg",
        "ground",
        "flapping_frequency_hz",
        "transmission_angle_band_deg",
        "bounds",
        "template",
    ] {
        assert!(properties.contains_key(key), "schema lacks {key}");
    }
    // The keys without a default are required; the shipped requirements use only known keys.
    let required: Vec<&str> = schema["required"]
        .as_array()
        .expect("required")
        .iter()
        .map(|v| v.as_str().expect("key"))
        .collect();
    for key in ["name", "time_ratio", "ground", "bounds", "template"] {
        assert!(required.contains(&key), "{key} not required: {required:?}");
    }
    assert!(
        !required.contains(&"flapping_frequency_hz"),
        "has a default"
    );
    for case in [
        "cases/requirements.json",
        "cases/requirements-dynamics.json",
    ] {
        let case: Value = serde_json::from_str(
            &std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(case))
                .expect("case"),
        )
        .expect("JSON");
        for key in case.as_object().expect("object").keys() {
            assert!(
                properties.contains_key(key),
                "{key} of the case not in the schema"
            );
        }
    }
    // And it is not the design schema.
    assert!(!properties.contains_key("beams"));
}

/// Sorted names in `dir`.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn each_command_keeps_its_own_folder() {
    // analyze, sweep and compare of the same design into one report directory: re-running
    // analyze replaces DIR/<name>/ only, and leaves the sweep and the comparison alone.
    let tmp = tempfile::tempdir().expect("tempdir");
    let dir = path_str(tmp.path());
    let run = |args: &[&str]| {
        let o = flapmodal(args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        o
    };
    run(&["analyze", "cases/baseline.json", "--out", dir]);
    let sweep = run(&[
        "sweep",
        "cases/baseline.json",
        "--crank-angles",
        "0:90:90",
        "--modes",
        "2",
        "--out",
        dir,
    ]);
    let sweep_dir = tmp.path().join("sweep-baseline");
    assert!(
        String::from_utf8_lossy(&sweep.stdout)
            .contains(&format!("report: {}", sweep_dir.display())),
        "{}",
        String::from_utf8_lossy(&sweep.stdout)
    );
    run(&[
        "compare",
        "cases/baseline.json",
        "cases/optimized.json",
        "--modes",
        "2",
        "--out",
        dir,
    ]);
    let sweep_files = names(&sweep_dir);
    assert_eq!(
        sweep_files,
        ["sweep.csv", "sweep.json", "sweep.png", "sweep.svg"]
    );
    let sweep_json = std::fs::read(sweep_dir.join("sweep.json")).expect("sweep.json");
    run(&[
        "analyze",
        "cases/baseline.json",
        "--modes",
        "3",
        "--out",
        dir,
    ]);
    assert_eq!(
        names(tmp.path()),
        ["baseline", "compare-baseline-optimized", "sweep-baseline"]
    );
    assert_eq!(names(&sweep_dir), sweep_files, "analyze touched the sweep");
    assert_eq!(
        std::fs::read(sweep_dir.join("sweep.json")).expect("sweep.json"),
        sweep_json
    );
    assert!(tmp
        .path()
        .join("compare-baseline-optimized/compare.json")
        .is_file());
    assert!(!names(&tmp.path().join("baseline"))
        .iter()
        .any(|n| n.starts_with("sweep")));
}

#[test]
fn a_folder_of_another_kind_is_refused_and_left_untouched() {
    let tmp = tempfile::tempdir().expect("tempdir");
    // A user's folder that happens to carry the design's name.
    let mine = tmp.path().join("frame-joint");
    std::fs::create_dir(&mine).expect("mkdir");
    std::fs::write(mine.join("notes.txt"), "keep me").expect("write");
    let out = flapmodal(&[
        "analyze",
        "cases/frame-joint.json",
        "--out",
        path_str(tmp.path()),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.starts_with("error:") && err.contains("modal.json"),
        "{err}"
    );
    assert!(err.contains(&mine.display().to_string()), "{err}");
    assert_eq!(names(&mine), ["notes.txt"]);
    // The same for an optimisation's --out, refused before the optimisation runs.
    let out = flapmodal(&[
        "optimize",
        "cases/requirements.json",
        "--population",
        "8",
        "--generations",
        "2",
        "--out",
        path_str(&mine),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("pareto.json"), "{}", stderr(&out));
    assert_eq!(names(&mine), ["notes.txt"]);
}

#[test]
fn two_designs_with_one_name_are_refused_naming_both_files() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let copy = tmp.path().join("copy-of-cantilever.json");
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/cantilever-beam.json"),
        &copy,
    )
    .expect("copy");
    let out_dir = tmp.path().join("out");
    let out = flapmodal(&[
        "analyze",
        "cases/cantilever-beam.json",
        path_str(&copy),
        "--out",
        path_str(&out_dir),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(err.starts_with("error:"), "{err}");
    assert!(err.contains("cases/cantilever-beam.json"), "{err}");
    assert!(err.contains("copy-of-cantilever.json"), "{err}");
    assert!(err.contains("name"), "{err}");
    assert!(out.stdout.is_empty());
    assert!(!out_dir.exists(), "a report was written");
}

/// Runs the binary with stdout on a pipe that the reader closes after `keep` bytes (0: at
/// once), like `flapmodal … | head -c KEEP`.
fn with_stdout_closed_after(args: &[&str], keep: usize) -> (Option<i32>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_flapmodal"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    let mut stdout = child.stdout.take().expect("stdout");
    let mut first = vec![0u8; keep];
    stdout.read_exact(&mut first).expect("first bytes");
    drop(stdout);
    let out = child.wait_with_output().expect("wait");
    (out.status.code(), stderr(&out))
}

#[test]
fn a_reader_that_closes_stdout_early_gets_a_quiet_exit() {
    // `optimize --benchmark ZDT1 --json | head -1`: the JSON (about 90 kB: 30 variables per
    // front design) overflows the pipe, so the writer is blocked when the reader goes.
    for keep in [0, 2] {
        let (code, err) =
            with_stdout_closed_after(&["optimize", "--benchmark", "ZDT1", "--json"], keep);
        assert_eq!(code, Some(0), "keep {keep}: {err}");
        assert!(err.is_empty(), "keep {keep}: {err}");
    }
    // A table: the report is still written whole.
    let tmp = tempfile::tempdir().expect("tempdir");
    let (code, err) = with_stdout_closed_after(
        &[
            "analyze",
            "cases/cantilever-beam.json",
            "cases/free-free-beam.json",
            "--out",
            path_str(tmp.path()),
        ],
        0,
    );
    assert_eq!(code, Some(0), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    for name in ["cantilever-beam", "free-free-beam"] {
        assert!(tmp.path().join(name).join("modal.json").is_file());
    }
}

#[test]
fn benchmark_out_writes_the_front() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let dir = tmp.path().join("zdt1");
    let args = [
        "optimize",
        "--benchmark",
        "ZDT1",
        "--generations",
        "20",
        "--json",
        "--out",
        path_str(&dir),
    ];
    let out = flapmodal(&args);
    assert!(out.status.success(), "{}", stderr(&out));
    let report = stdout_json(&out);
    let written: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("benchmark.json")).expect("json"))
            .expect("benchmark.json is JSON");
    assert_eq!(written, report);
    let front = report["front"].as_array().expect("front");
    let csv = std::fs::read_to_string(dir.join("front.csv")).expect("front.csv");
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), front.len() + 1);
    // ZDT1 has 30 variables (Deb et al. 2002), then the two objectives.
    let header: Vec<&str> = lines[0].split(',').collect();
    assert_eq!(header.len(), 32);
    assert_eq!(
        (header[0], header[29], header[30], header[31]),
        ("x1", "x30", "f1", "f2")
    );
    for (line, p) in lines[1..].iter().zip(front) {
        let cells: Vec<f64> = line
            .split(',')
            .map(|c| c.parse().expect("number"))
            .collect();
        // The CSV holds Rust's shortest round-trip decimals; serde_json's default float
        // parser (no `float_roundtrip` feature) may land one ulp away from them.
        for (cell, f) in cells[30..].iter().zip(p["f"].as_array().expect("f")) {
            let f = f.as_f64().expect("f");
            assert!(
                (cell - f).abs() <= 4.0 * f64::EPSILON * f.abs(),
                "{cell} vs {f}"
            );
        }
    }
    // Without --out nothing is written (and a table run names no report).
    let out = flapmodal(&["optimize", "--benchmark", "ZDT1", "--generations", "5"]);
    assert!(out.status.success());
    assert!(!String::from_utf8_lossy(&out.stdout).contains("report:"));
}

#[test]
fn every_argument_has_help_text() {
    for command in [
        "analyze", "static", "buckle", "frf", "cycle", "compare", "sweep", "optimize", "export",
        "schema",
    ] {
        let out = flapmodal(&[command, "--help"]);
        assert!(out.status.success(), "{command}: {}", stderr(&out));
        let text = String::from_utf8_lossy(&out.stdout);
        let lines: Vec<&str> = text.lines().collect();
        let mut in_list = false;
        let mut seen = 0;
        for (i, line) in lines.iter().enumerate() {
            if *line == "Arguments:" || *line == "Options:" {
                in_list = true;
                continue;
            }
            if !line.starts_with(' ') {
                in_list = false;
            }
            // An entry starts with its name (`-s`, `--long`, `<VALUE>`, `[VALUE]`); its help
            // follows on the same line after two spaces, or (clap's layout when some help is
            // long) on the next line, indented deeper than the entry.
            let indent = line.len() - line.trim_start().len();
            let entry = Some(line.trim_start()).filter(|l| l.starts_with(['-', '<', '[']));
            if let (true, Some(entry)) = (in_list, entry) {
                seen += 1;
                let same_line = entry.split_once("  ").map(|(_, h)| h.trim());
                let next_line = lines.get(i + 1).filter(|next| {
                    let next_indent = next.len() - next.trim_start().len();
                    next_indent > indent && !next.trim().is_empty()
                });
                assert!(
                    same_line.is_some_and(|h| !h.is_empty()) || next_line.is_some(),
                    "{command}: no help for {entry:?}\n{text}"
                );
            }
        }
        assert!(seen >= 2, "{command}: no arguments found in\n{text}");
    }
    // The crank-angle format is explained, periodicity included.
    let text = String::from_utf8_lossy(&flapmodal(&["sweep", "--help"]).stdout).into_owned();
    assert!(
        text.contains("START:STOP:STEP") && text.contains("360"),
        "{text}"
    );
}

/// A requirements file's `search` sets the run's population and generations; the command
/// line overrides either; an odd population is refused naming `search.population` (NSGA-II's
/// children come in pairs, Deb et al. 2002).
#[test]
fn the_requirements_search_settings_apply_and_the_command_line_overrides_them() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let mut v: Value = serde_json::from_str(
        &std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/requirements.json"),
        )
        .expect("case"),
    )
    .expect("JSON");
    // The one-parameter family of exact K and ψ: every evaluated design is feasible, so a
    // tiny run has a front.
    v["hold_nominal"] = true.into();
    v["search"] = serde_json::json!({ "population": 6, "generations": 2 });
    let file = tmp.path().join("req.json");
    std::fs::write(&file, v.to_string()).expect("write");
    let run = |extra: &[&str], out: &str| {
        let out_dir = tmp.path().join(out);
        let mut args = vec!["optimize", path_str(&file), "--json", "--out"];
        args.push(path_str(&out_dir));
        args.extend_from_slice(extra);
        let out = flapmodal(&args);
        assert!(out.status.success(), "{}", stderr(&out));
        let json = stdout_json(&out);
        (
            json["settings"]["population"].as_u64().expect("population"),
            json["settings"]["generations"]
                .as_u64()
                .expect("generations"),
        )
    };
    assert_eq!(run(&[], "a"), (6, 2));
    assert_eq!(run(&["--population", "8"], "b"), (8, 2));
    assert_eq!(run(&["--generations", "3"], "c"), (6, 3));
    v["search"]["population"] = 5.into();
    std::fs::write(&file, v.to_string()).expect("write");
    let out = flapmodal(&["optimize", path_str(&file), "--out", path_str(tmp.path())]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains("search.population") && err.contains("req.json"),
        "{err}"
    );
}
