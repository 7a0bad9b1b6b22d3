//! The `flapmodal` binary end to end: the `--json` contract, report files, several designs,
//! option overrides, exit codes and messages on bad input, and the schema command.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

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
    ] {
        assert!(properties.contains_key(key), "schema lacks {key}");
    }
}
