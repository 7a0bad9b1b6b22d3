//! Robustness of the `flapmodal` binary and library (issue 6): determinism across runs and
//! thread counts, interrupted runs, resource bounds, an ill-conditioned model, warnings for
//! suspicious but legal input, one regression test per error class not covered by
//! `tests/design_errors.rs` and `tests/cli.rs`, and the fuzzers' reproducers.
//!
//! Hang guards (generous timeouts that kill a child) are not timing assertions: no test passes
//! or fails on how fast something ran.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use common::{euler_bernoulli_hz, rel, rigid_count, run_dense, Builder, STEEL_E, STEEL_RHO};
use flapmodal::design::Design;
use flapmodal::modal::{self, AnalysisOptions, ModeKind};
use flapmodal::solve::SolverChoice;
use serde_json::{json, Value};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");
/// Hang guard: far above any run in this file (the slowest takes a few seconds).
const HANG_GUARD: Duration = Duration::from_secs(300);

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_flapmodal"));
    c.current_dir(ROOT);
    c
}

/// Waits for `child`, killing it (and failing) if it outlives the hang guard.
fn wait_guarded(mut child: Child, what: &str) -> Output {
    let start = Instant::now();
    loop {
        if child.try_wait().expect("wait").is_some() {
            return child.wait_with_output().expect("output");
        }
        if start.elapsed() > HANG_GUARD {
            let _ = child.kill();
            panic!("{what} hung (killed after {HANG_GUARD:?})");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Runs the binary with `args` and extra environment, stdout/stderr captured, hang-guarded.
fn run(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = bin();
    c.args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .stdin(Stdio::null());
    for (k, v) in env {
        c.env(k, v);
    }
    wait_guarded(
        c.spawn().expect("spawn flapmodal"),
        &format!("flapmodal {args:?}"),
    )
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

fn case(name: &str) -> String {
    format!("{ROOT}/cases/{name}")
}

fn case_json(name: &str) -> Value {
    serde_json::from_str(&std::fs::read_to_string(case(name)).expect("case")).expect("JSON")
}

fn write_json(dir: &Path, file: &str, v: &Value) -> PathBuf {
    let p = dir.join(file);
    std::fs::write(&p, serde_json::to_string_pretty(v).expect("ser")).expect("write");
    p
}

/// The run failed on input: exit code 2, `error: <file>: ...` naming every string of `names`,
/// nothing on stdout.
fn assert_refused(o: &Output, file: &str, names: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "exit code, stderr:\n{err}");
    assert!(err.starts_with("error: "), "{err}");
    assert!(err.contains(file), "file {file:?} not named: {err}");
    for n in names {
        assert!(err.contains(n), "{n:?} missing from: {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
    assert!(o.stdout.is_empty(), "stdout on error");
}

// ---------------------------------------------------------------------------------------------
// Determinism
// ---------------------------------------------------------------------------------------------

/// Runs `args` (which must contain `{out}` for the report directory) under
/// `RAYON_NUM_THREADS=threads` into a fresh directory; returns stdout and the directory.
fn run_in(args: &[&str], threads: &str, tmp: &Path, tag: &str) -> (Vec<u8>, PathBuf) {
    let out = tmp.join(tag);
    let args: Vec<String> = args.iter().map(|a| a.replace("{out}", s(&out))).collect();
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = run(&refs, &[("RAYON_NUM_THREADS", threads)]);
    assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
    (o.stdout, out)
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Same input, same seed ⇒ byte-identical JSON on stdout and in the report files, whether
/// run twice or with one or two worker threads.
fn assert_deterministic(args: &[&str], files: &[&str]) {
    let tmp = tempfile::tempdir().expect("tempdir");
    let runs = [("1", "a"), ("2", "b"), ("2", "c")];
    let results: Vec<(Vec<u8>, PathBuf)> = runs
        .iter()
        .map(|(threads, tag)| run_in(args, threads, tmp.path(), tag))
        .collect();
    let (first_out, first_dir) = &results[0];
    assert!(!first_out.is_empty());
    for (out, dir) in &results[1..] {
        assert!(out == first_out, "{args:?}: stdout differs between runs");
        for f in files {
            let (a, b) = (read(&first_dir.join(f)), read(&dir.join(f)));
            assert!(!a.is_empty(), "{f} is empty");
            assert!(a == b, "{args:?}: {f} differs between runs");
        }
    }
}

#[test]
fn analyze_is_byte_identical_across_runs_and_thread_counts() {
    assert_deterministic(
        &[
            "analyze",
            &case("baseline.json"),
            &case("frame-joint.json"),
            "--json",
            "--out",
            "{out}",
        ],
        &[
            "baseline/modal.json",
            "baseline/modes.csv",
            "frame-joint/modal.json",
            "frame-joint/modes.csv",
        ],
    );
}

#[test]
fn compare_is_byte_identical_across_runs_and_thread_counts() {
    assert_deterministic(
        &[
            "compare",
            &case("baseline.json"),
            &case("optimized.json"),
            "--json",
            "--out",
            "{out}",
        ],
        &["compare-baseline-optimized/compare.json"],
    );
}

#[test]
fn optimize_is_byte_identical_across_runs_and_thread_counts() {
    // --modal analyses the front designs in parallel: the thread-count-sensitive path.
    assert_deterministic(
        &[
            "optimize",
            &case("requirements.json"),
            "--population",
            "12",
            "--generations",
            "6",
            "--seed",
            "7",
            "--modal",
            "--json",
            "--out",
            "{out}/opt",
        ],
        &[
            "opt/pareto.json",
            "opt/pareto.csv",
            "opt/baseline.json",
            "opt/compromise.json",
            "opt/front_modal.json",
        ],
    );
}

// ---------------------------------------------------------------------------------------------
// Interrupted runs
// ---------------------------------------------------------------------------------------------

/// A plate design named `name` meshed `n × n`.
fn plate_design(name: &str, n: usize) -> Value {
    let mut v = case_json("cantilever-plate.json");
    v["name"] = json!(name);
    v["shells"][0]["elements"] = json!([n, n]);
    v
}

/// Entries of `dir` that are not hidden temporary names (`.x.tmp-PID`, `.x.new-PID`,
/// `.x.old-PID`).
fn visible_entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("read_dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with('.'))
        .collect();
    names.sort();
    names
}

fn hidden_entries_are_temporary(dir: &Path) {
    for e in std::fs::read_dir(dir).expect("read_dir") {
        let n = e.expect("entry").file_name().to_string_lossy().into_owned();
        if n.starts_with('.') {
            assert!(
                n.contains(".tmp-") || n.contains(".new-") || n.contains(".old-"),
                "unexpected hidden entry {n} in {}",
                dir.display()
            );
        }
    }
}

#[test]
fn interrupted_analyze_leaves_the_previous_report_or_the_new_one() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let out = tmp.path().join("reports");
    // The previous report: a coarse plate.
    let old_file = write_json(tmp.path(), "old.json", &plate_design("plate", 4));
    let o = run(&["analyze", s(&old_file), "--out", s(&out)], &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let report = out.join("plate");
    let previous: Vec<(String, Vec<u8>)> = visible_entries(&report)
        .into_iter()
        .map(|n| {
            let bytes = read(&report.join(&n));
            (n, bytes)
        })
        .collect();
    assert!(previous.iter().any(|(n, _)| n == "modal.json"));
    let previous_nodes = 25;

    // The new run: a finer plate of the same name (a few seconds of meshing, solving,
    // figures and VTU), killed at various points.
    let new_file = write_json(tmp.path(), "new.json", &plate_design("plate", 40));
    let new_nodes = 41 * 41;
    let mut outcomes = Vec::new();
    for (signal, delay_ms) in [
        ("INT", 30u64),
        ("KILL", 150),
        ("INT", 400),
        ("KILL", 800),
        ("INT", 1500),
        ("KILL", 2500),
        ("KILL", 4000),
    ] {
        let child = bin()
            .args(["analyze", s(&new_file), "--out", s(&out)])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("spawn");
        let pid = child.id().to_string();
        std::thread::sleep(Duration::from_millis(delay_ms));
        let _ = Command::new("kill")
            .args([&format!("-{signal}"), &pid])
            .status();
        let status = wait_guarded(child, "interrupted analyze").status;
        // Whatever the moment of the kill: the report directory holds either exactly the
        // previous report or a complete new one, and nothing else is visible.
        assert_eq!(visible_entries(&out), vec!["plate".to_string()]);
        hidden_entries_are_temporary(&out);
        hidden_entries_are_temporary(&report);
        let modal: Value =
            serde_json::from_slice(&read(&report.join("modal.json"))).expect("modal.json parses");
        let nodes = modal["nodes"].as_u64().expect("nodes") as usize;
        if nodes == previous_nodes {
            for (n, bytes) in &previous {
                assert!(
                    &read(&report.join(n)) == bytes,
                    "{n} of the previous report changed"
                );
            }
            assert_eq!(visible_entries(&report).len(), previous.len());
            outcomes.push(("previous", signal, delay_ms, status.code()));
        } else {
            assert_eq!(nodes, new_nodes);
            // Complete: every file of a report is there and the JSON is whole.
            for f in [
                "modal.json",
                "modes.csv",
                "report.md",
                "modes.vtu",
                "modes.pvd",
            ] {
                assert!(report.join(f).exists(), "new report lacks {f}");
            }
            let csv = String::from_utf8(read(&report.join("modes.csv"))).expect("utf-8");
            let modes = modal["modes"].as_array().expect("modes").len();
            assert_eq!(csv.lines().count(), modes + 1, "modes.csv is truncated");
            outcomes.push(("new", signal, delay_ms, status.code()));
            // Put the previous report back for the next interruption.
            let o = run(&["analyze", s(&old_file), "--out", s(&out)], &[]);
            assert_eq!(o.status.code(), Some(0));
        }
    }
    eprintln!("outcomes (report, signal, delay ms, exit code): {outcomes:?}");
}

// ---------------------------------------------------------------------------------------------
// Resource bounds
// ---------------------------------------------------------------------------------------------

#[test]
fn absurd_sizes_are_refused_up_front_with_the_reason() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let out = tmp.path().join("out");
    let beam = case_json("cantilever-beam.json");
    let plate = case_json("cantilever-plate.json");
    let actuator = case_json("baseline.json");
    let mut cases: Vec<(&str, Value, Vec<&str>)> = Vec::new();
    let mut v = beam.clone();
    v["beams"][0]["elements"] = json!(1_000_000_000u64);
    cases.push((
        "elements.json",
        v,
        vec!["beams[0].elements", "between 1 and"],
    ));
    let mut v = beam.clone();
    v["modes"] = json!(1_000_000);
    cases.push(("modes.json", v, vec!["modes", "between 1 and"]));
    let mut v = plate.clone();
    v["shells"][0]["elements"] = json!([1_000_000, 1_000_000]);
    cases.push((
        "divisions.json",
        v,
        vec!["shells[0].elements", "exceeds the limit"],
    ));
    let mut v = plate.clone();
    v["shells"][0]["elements"] = json!([u64::MAX, u64::MAX]);
    cases.push(("divisions-max.json", v, vec!["shells[0].elements"]));
    let mut v = actuator.clone();
    // Divisible by the shipped 8 battens, so the size limit is what refuses it.
    v["actuator"]["wing"]["elements"] = json!([1_000_000, 1_000_000]);
    cases.push(("wing.json", v, vec!["elements"]));
    let mut v = actuator.clone();
    v["actuator"]["links"]["crank"]["elements"] = json!(1_000_000_000u64);
    cases.push(("links.json", v, vec!["elements"]));
    for (file, v, names) in &cases {
        let p = write_json(tmp.path(), file, v);
        let o = run(&["analyze", s(&p), "--out", s(&out)], &[]);
        assert_refused(&o, file, names);
        assert!(!out.exists(), "{file}: a report was written");
    }
    // Command-line sizes.
    let o = run(
        &[
            "analyze",
            &case("cantilever-beam.json"),
            "--modes",
            "1000000",
            "--out",
            s(&out),
        ],
        &[],
    );
    assert_refused(&o, "command line", &["--modes"]);
    let o = run(
        &[
            "sweep",
            &case("baseline.json"),
            "--crank-angles",
            "0:360:0.000001",
            "--out",
            s(&out),
        ],
        &[],
    );
    assert_refused(&o, "command line", &["--crank-angles", "too many"]);
    let o = run(
        &[
            "export",
            &case("cantilever-beam.json"),
            "--inp",
            s(&tmp.path().join("x.inp")),
            "--modes",
            "1000000",
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("modes"), "{}", stderr(&o));
    // The optimiser: population and generations.
    for (population, generations, culprit) in [
        ("1000000000", "10", "population"),
        ("100", "1000000000", "generations"),
        ("200000", "100000", "population"),
    ] {
        let o = run(
            &[
                "optimize",
                &case("requirements.json"),
                "--population",
                population,
                "--generations",
                generations,
                "--out",
                s(&out),
            ],
            &[],
        );
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(culprit) && err.contains("limit"), "{err}");
        assert!(!out.exists());
    }
    let o = run(
        &[
            "optimize",
            "--benchmark",
            "ZDT1",
            "--population",
            "1000000000",
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("population"), "{}", stderr(&o));
}

// ---------------------------------------------------------------------------------------------
// Ill-conditioned model
// ---------------------------------------------------------------------------------------------

#[test]
fn stiffness_ratio_of_1e12_between_parts_gives_the_closed_form() {
    // A 0.2 m "rigid" root beam (E × 1e12) clamped at x = 0, carrying a 1 m steel cantilever.
    // Clamped and 1e12 times stiffer, the root does not move in the low modes, so the soft
    // part is a cantilever clamped at x = 0.2: Euler–Bernoulli βL = 1.87510407, 4.69409113
    // (Blevins Table 8-1) in both planes, f = (βL)²/(2πL²)√(EI/ρA).
    let (w, h) = (0.02, 0.01);
    let mut b = Builder::new("ill-conditioned");
    b.material("rigid", STEEL_E * 1e12, 0.3, STEEL_RHO);
    b.rectangle("bar", w, h);
    let p0 = b.point([0.0, 0.0, 0.0]);
    let p1 = b.point([0.2, 0.0, 0.0]);
    let p2 = b.point([1.2, 0.0, 0.0]);
    b.beam_of(p0, p1, "bar", "rigid", 4, Some([0.0, 0.0, 1.0]));
    b.beam_of(p1, p2, "bar", "steel", 40, Some([0.0, 0.0, 1.0]));
    b.support_point(p0, &["ux", "uy", "uz", "rx", "ry", "rz"]);
    // The dense path factors K unshifted; the automatic choice (264 DOFs, sparse) cannot
    // separate the low modes with its negative shift and falls back to it.
    let dense = common::run(&b, 4, SolverChoice::Dense);
    let auto = common::run(&b, 4, SolverChoice::Auto);
    assert_eq!(auto.result.solver, "dense");
    for (x, y) in dense.result.modes.iter().zip(&auto.result.modes) {
        assert_eq!(x.frequency_hz, y.frequency_hz);
    }
    let a = dense;
    let area = w * h;
    let weak = w * h.powi(3) / 12.0; // bending along z (height)
    let strong = h * w.powi(3) / 12.0;
    let mut expected = [
        euler_bernoulli_hz(1.87510407, 1.0, STEEL_E, weak, STEEL_RHO, area),
        euler_bernoulli_hz(1.87510407, 1.0, STEEL_E, strong, STEEL_RHO, area),
        euler_bernoulli_hz(4.69409113, 1.0, STEEL_E, weak, STEEL_RHO, area),
        euler_bernoulli_hz(4.69409113, 1.0, STEEL_E, strong, STEEL_RHO, area),
    ];
    expected.sort_by(f64::total_cmp);
    for (m, f) in a.result.modes.iter().zip(expected) {
        eprintln!(
            "mode {}: {:.5} Hz (closed form {f:.5})",
            m.mode, m.frequency_hz
        );
        assert_eq!(m.kind, ModeKind::Elastic);
        // The Timoshenko element with 40 elements is within 0.1 % of Euler–Bernoulli on the
        // first two bending modes of each plane of this slender bar (cases/README.md: −0.008 …
        // −0.22 % at 20 elements on the same bar).
        assert!(rel(m.frequency_hz, f) < 2.5e-3, "{} vs {f}", m.frequency_hz);
        assert!(m.converged, "mode {} not converged", m.mode);
    }
}

/// Fuzz reproducer (fuzz/regressions/crash-686141e4…, `analyze_small`): a free beam with
/// E = 1.9e219 Pa squared its stiffness entries past double range, and the solver reported a
/// −3.4e204 eigenvalue with a NaN residual. Such a modulus is refused with the key.
#[test]
fn an_overflowing_youngs_modulus_is_refused_with_the_key() {
    let mut b = Builder::new("fuzz");
    b.material("m0", 1.890_639_806_611_471_2e219, 0.3, 7850.0);
    b.rectangle("s0", 0.01, 0.02);
    let p0 = b.point([0.0, 0.01, 0.02]);
    let p1 = b.point([0.01, 0.0, 0.03]);
    b.beam_of(p0, p1, "s0", "m0", 4, None);
    let err = b.design().unwrap_err().to_string();
    assert!(
        err.contains("fuzz.json") && err.contains("materials.m0.youngs_modulus"),
        "{err}"
    );
    assert!(err.contains("overflow"), "{err}");
    // The same fuzz target, later: ρ = 5.4e-299 kg/m³ put ω² past double range (NaN and
    // infinite values in mode 3).
    let mut b = Builder::new("fuzz");
    b.material("m0", 210e9, 0.3, 5.377_648_999_444_176e-299);
    b.rectangle("s0", 0.01, 0.02);
    let p0 = b.point([3.0, 3.0, 3.0]);
    let p1 = b.point([3.0, 3.0, 0.0]);
    b.beam_of(p1, p0, "s0", "m0", 3, None);
    let err = b.design().unwrap_err().to_string();
    assert!(err.contains("materials.m0.density"), "{err}");
    // And again: a grounded spring of 1.3e247 N/m (NaN and infinite values in mode 1).
    let mut b = Builder::new("fuzz");
    b.rectangle("s0", 0.01, 0.02);
    let p0 = b.point([3.0, 3.0, 3.0]);
    let p1 = b.point([3.0, 0.0, 0.0]);
    b.beam(p1, p0, "s0", 3, None);
    b.spring(&[p1], 1.286_136_990_492_554_1e247, [0.0, 0.0, 1.0], false);
    let err = b.design().unwrap_err().to_string();
    assert!(err.contains("springs[0].stiffness"), "{err}");
}

/// Fuzz reproducer (`analyze_small`): a damping anchor at 1.15e248 Hz made
/// ω² overflow and α NaN in the report. Refused at `damping.ratios`.
#[test]
fn a_damping_anchor_that_overflows_the_coefficients_is_refused() {
    let mut b = Builder::new("fuzz");
    b.rectangle("s0", 0.01, 0.02);
    let p0 = b.point([0.0, 0.0, 0.0]);
    let p1 = b.point([1.0, 0.0, 0.0]);
    b.beam(p0, p1, "s0", 4, None);
    b.damping(json!({"ratios": [
        {"frequency_hz": 100.0, "ratio": 0.02},
        {"frequency_hz": 1.149_422_139_160_992_7e248, "ratio": 0.05}
    ]}));
    let err = b.design().unwrap_err().to_string();
    assert!(
        err.contains("fuzz.json") && err.contains("damping.ratios"),
        "{err}"
    );
    assert!(err.contains("non-finite"), "{err}");
}

/// Fuzz reproducer (fuzz/regressions/crash-61b2a941…, `analyze_small`): a free
/// beam with a point tied to it twice by rigid links. The dense solver took the six rigid
/// modes from one pass and returned their round-off eigenvalues (|λ| ≤ 1e-5 against 3.5e5
/// for the first elastic mode) out of order; every solution is now ascending.
#[test]
fn a_free_beam_with_a_doubled_rigid_link_reports_ascending_eigenvalues() {
    let mut b = Builder::new("fuzz");
    b.material("m2", 210_000.0, 0.3, 7.85e-6);
    b.rectangle("s0", 0.01, 0.02);
    let p0 = b.point([3.0, 1.0, 3.0]);
    let p1 = b.point([0.0, 3.0, 0.0]);
    let p2 = b.point([3.0, 3.0, 3.0]);
    b.beam_of(p2, p1, "s0", "m2", 4, None);
    b.rigid_link(p0, p2);
    b.rigid_link(p0, p2);
    let a = run_dense(&b, 7);
    let lambdas: Vec<f64> = a.result.modes.iter().map(|m| m.eigenvalue).collect();
    assert!(
        lambdas.windows(2).all(|w| w[0] <= w[1]),
        "not ascending: {lambdas:?}"
    );
    // A free body in space: six rigid-body modes, then the first elastic one.
    assert_eq!(rigid_count(&a), 6);
    assert!(a.result.modes.iter().all(|m| m.converged));
}

/// Fuzz reproducer (`analyze_small`): `tests/fixtures/soft-spring-lossy-beam.json`, one free
/// steel beam element (L = √10 m) with a 0.001 N/m spring along z between its two ends, 10¹²
/// softer than the beam, and a loss factor of 5 (complex modes). Round-off mixed the spring's
/// mode into the rigid cluster: one of the rigid motions failed the rigid test, came out
/// "elastic" at ω² ≈ 1e-10 rad²/s² (the rigid modes' round-off level), and the complex path,
/// which listed the rigid modes first, reported the eigenvalues out of order. Now the list is
/// ascending, such a mode is named in a warning, and the spring's own mode is right.
#[test]
fn an_unresolved_mode_among_the_rigid_ones_is_warned_and_the_list_is_ascending() {
    let design = Design::load(&Path::new(ROOT).join("tests/fixtures/soft-spring-lossy-beam.json"))
        .expect("fixture");
    let a = modal::analyze_design(&design, "soft-spring-lossy-beam.json", &Default::default())
        .expect("analyze");
    let modes = &a.result.modes;
    let lambdas: Vec<f64> = modes.iter().map(|m| m.eigenvalue).collect();
    assert!(
        lambdas.windows(2).all(|w| w[0] <= w[1]),
        "not ascending: {lambdas:?}"
    );
    // The warning's own definition (modal::checks::unresolved_warnings): elastic modes within
    // a factor UNRESOLVED_FACTOR of the largest rigid |ω²|.
    let noise = modes
        .iter()
        .filter(|m| m.kind == ModeKind::Rigid)
        .map(|m| m.eigenvalue.abs())
        .fold(0.0, f64::max);
    let unresolved: Vec<usize> = modes
        .iter()
        .filter(|m| {
            m.kind != ModeKind::Rigid
                && m.eigenvalue.abs() <= flapmodal::modal::checks::UNRESOLVED_FACTOR * noise
        })
        .map(|m| m.mode)
        .collect();
    // A free body has six zero modes; the spring holds one of them (below), so five remain at
    // round-off level, whatever the rigid test calls them.
    let near_zero = modes.iter().filter(|m| m.eigenvalue.abs() <= 1e-6).count();
    assert_eq!(near_zero, 5, "{lambdas:?}");
    let warned: Vec<&String> = a
        .result
        .warnings
        .iter()
        .filter(|w| w.contains("not resolved from zero"))
        .collect();
    assert_eq!(warned.len(), unresolved.len(), "{warned:?}");
    for (w, mode) in warned.iter().zip(&unresolved) {
        assert!(w.starts_with(&format!("mode {mode} ")), "{w}");
    }
    // The spring turns the beam about the horizontal axis normal to it through its centre:
    // the ends move ±θL/2 along z, so ω² = kL²/J with J = mL²/12, i.e. 12k/m (the section's
    // rotary inertia adds h²/L² ≈ 4e-5 to J).
    let m = 7850.0 * 0.01 * 0.02 * 10f64.sqrt();
    let omega = (12.0 * 0.001 / m).sqrt();
    let spring_mode = modes
        .iter()
        .find(|m| {
            m.strain_energy_fraction
                .get("springs")
                .is_some_and(|f| *f > 0.99)
        })
        .expect("the spring's mode");
    assert!(
        rel(spring_mode.angular_frequency, omega) < 1e-4,
        "{} vs {omega}",
        spring_mode.angular_frequency
    );
}

#[test]
fn soft_spring_under_a_stiff_body_gives_the_closed_form() {
    // A steel bar 1e12 times stiffer than its support: a 1 m bar (mass ρAL) on grounded
    // translational springs k along z at both ends, all else free in the plane held by
    // supports. Its two low modes are rigid-bar bounce and pitch on the springs (the bar's own
    // bending is ~1e6 times higher): ω² = 2k/m and ω² = 6k/m... (pitch: J = mL²/12, moment
    // stiffness 2k(L/2)² ⇒ ω² = 6k/m).
    let (w, h) = (0.02, 0.02);
    let k = 1e-2; // N/m: EA/L of the bar is 8.4e7 N/m, 8e9 times stiffer.
    let mut b = Builder::new("soft-spring");
    b.rectangle("bar", w, h);
    let p0 = b.point([0.0, 0.0, 0.0]);
    let p1 = b.point([1.0, 0.0, 0.0]);
    b.beam(p0, p1, "bar", 10, Some([0.0, 0.0, 1.0]));
    b.spring(&[p0], k, [0.0, 0.0, 1.0], false);
    b.spring(&[p1], k, [0.0, 0.0, 1.0], false);
    b.support_all(&["ux", "uy", "rx", "rz"]);
    let a = run_dense(&b, 2);
    let m = STEEL_RHO * w * h;
    // Pitch also turns every cross-section: the rotary inertia m h²/12 of the Timoshenko
    // element adds to mL²/12 (L = 1), so ω² = 6k/m · L²/(L² + h²).
    let expected = [(2.0 * k / m).sqrt(), (6.0 * k / m / (1.0 + h * h)).sqrt()];
    for (mode, omega) in a.result.modes.iter().zip(expected) {
        eprintln!(
            "mode {}: ω {:.6e} rad/s (closed form {omega:.6e}), {:?}",
            mode.mode, mode.angular_frequency, mode.kind
        );
        assert_eq!(mode.kind, ModeKind::Elastic);
        assert!(rel(mode.angular_frequency, omega) < 1e-6);
    }
}

// ---------------------------------------------------------------------------------------------
// Suspicious but legal input: a warning on stderr and in the report
// ---------------------------------------------------------------------------------------------

/// Runs `analyze` on `v`; returns stderr and the report's warnings (modal.json and report.md).
fn warnings_of(v: &Value, file: &str) -> (String, Vec<String>, String) {
    let tmp = tempfile::tempdir().expect("tempdir");
    let p = write_json(tmp.path(), file, v);
    let out = tmp.path().join("out");
    let o = run(&["analyze", s(&p), "--out", s(&out)], &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let name = v["name"].as_str().expect("name");
    let modal: Value =
        serde_json::from_slice(&read(&out.join(name).join("modal.json"))).expect("modal.json");
    let warnings = modal["warnings"]
        .as_array()
        .expect("warnings")
        .iter()
        .map(|w| w.as_str().expect("string").to_string())
        .collect();
    let md = String::from_utf8(read(&out.join(name).join("report.md"))).expect("utf-8");
    (stderr(&o), warnings, md)
}

fn assert_warned(v: &Value, file: &str, needle: &str) {
    let (err, warnings, md) = warnings_of(v, file);
    let w = warnings
        .iter()
        .find(|w| w.contains(needle))
        .unwrap_or_else(|| panic!("no warning with {needle:?} in {warnings:?}"));
    assert!(
        err.contains("warning: ") && err.contains(w.as_str()),
        "stderr lacks {w:?}: {err}"
    );
    assert!(md.contains(w.as_str()), "report.md lacks {w:?}");
}

#[test]
fn millimetres_in_an_si_file_are_warned() {
    // The 1 m bar of cases/cantilever-beam.json with its coordinates typed in mm (1000) but
    // its section and material in SI: a 1 km beam 20 mm wide.
    let mut v = case_json("cantilever-beam.json");
    v["points"] = json!([[0.0, 0.0, 0.0], [1000.0, 0.0, 0.0]]);
    assert_warned(&v, "mm-coordinates.json", "mm");
    // Everything in mm (N/mm² and t/mm³ are the usual consistent mm units).
    let mut v = case_json("cantilever-beam.json");
    v["materials"]["steel"] = json!({"youngs_modulus": 210000.0, "poisson_ratio": 0.3,
                                     "density": 7.85e-9});
    assert_warned(&v, "mm-material.json", "density");
}

#[test]
fn extreme_aspect_ratio_and_warped_shells_are_warned() {
    let mut v = case_json("cantilever-plate.json");
    // 10 m × 10 m in 40 × 2 elements: aspect ratio 20.
    v["shells"][0]["elements"] = json!([40, 2]);
    assert_warned(&v, "aspect.json", "aspect ratio");
    // One corner lifted by 5e-4 of the edge: a legal (≤ 1e-3) but warped patch.
    let mut v = case_json("cantilever-plate.json");
    let corner = v["shells"][0]["points"][2].as_u64().expect("corner") as usize;
    v["points"][corner][2] = json!(0.005);
    v["shells"][0]["elements"] = json!([4, 4]);
    assert_warned(&v, "warped.json", "warped");
}

#[test]
fn very_short_timoshenko_beam_is_warned() {
    // A 20 mm × 10 mm bar 15 mm long: 12EI/(kGAL²) ≈ 1.4 > 1.
    let mut v = case_json("cantilever-beam.json");
    v["points"] = json!([[0.0, 0.0, 0.0], [0.015, 0.0, 0.0]]);
    assert_warned(&v, "short.json", "shear deformation dominates");
}

// ---------------------------------------------------------------------------------------------
// Error classes not covered elsewhere: exit code 2, the file and the key path named
// ---------------------------------------------------------------------------------------------

#[test]
fn error_classes_name_the_file_and_the_key_path() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let out = tmp.path().join("out");
    let beam = std::fs::read_to_string(case("cantilever-beam.json")).expect("case");
    let texts: Vec<(&str, String, Vec<&str>)> = vec![
        // A number too large for f64 (serde_json refuses it; never an infinity).
        ("huge.json", beam.replace("210e9", "1e400"), vec!["materials.steel.youngs_modulus"]),
        // NaN and Infinity are not JSON.
        ("nan.json", beam.replace("7850.0", "NaN"), vec!["materials.steel.density"]),
        ("inf.json", beam.replace("[1.0, 0.0, 0.0]", "[Infinity, 0.0, 0.0]"), vec!["points"]),
        // A material defined twice.
        (
            "twice.json",
            beam.replace(
                "\"steel\": {",
                "\"steel\": { \"youngs_modulus\": 1e9, \"poisson_ratio\": 0.3, \"density\": 1.0 },\n    \"steel\": {",
            ),
            vec!["materials", "defined twice"],
        ),
        // A negative index (usize).
        ("negative.json", beam.replace("\"points\": [0, 1]", "\"points\": [0, -1]"), vec!["beams[0].points"]),
        // A string where a list was expected, in a nested key.
        ("type.json", beam.replace("[\"ux\", \"uy\", \"uz\", \"rx\", \"ry\", \"rz\"]", "\"all\""), vec!["supports[0].fixed"]),
        // An empty file and a bare value.
        ("empty.json", String::new(), vec!["EOF"]),
        ("bare.json", "[]".to_string(), vec!["expected"]),
        // Units other than SI.
        ("units.json", beam.replace("\"SI\"", "\"mm\""), vec!["units", "SI"]),
        // A design name that cannot be a directory.
        ("name.json", beam.replace("\"cantilever-beam\"", "\"../x\""), vec!["name"]),
    ];
    for (file, text, names) in &texts {
        let p = tmp.path().join(file);
        std::fs::write(&p, text).expect("write");
        let o = run(&["analyze", s(&p), "--out", s(&out)], &[]);
        assert_refused(&o, file, names);
    }

    // Actuator classes: a linkage that is not a crank-rocker, one that cannot be assembled,
    // a wing attached to nothing (no spar section).
    let act = case_json("baseline.json");
    let mut v = act.clone();
    v["actuator"]["crank"] = json!(0.025);
    let mut cases: Vec<(&str, Value, Vec<&str>)> =
        vec![("not-crank-rocker.json", v, vec!["actuator"])];
    let mut v = act.clone();
    v["actuator"]["ground"] = json!(10.0);
    cases.push(("open-loop.json", v, vec!["actuator"]));
    let mut v = act.clone();
    v["actuator"]["wing"]["spar_section"] = json!("no-such-section");
    cases.push(("wing.json", v, vec!["actuator.wing"]));
    let mut v = act.clone();
    v["actuator"]["coupler"] = json!(-0.027);
    cases.push(("negative-link.json", v, vec!["actuator.coupler"]));
    // Fuzz finding (design_mutate): zero spanwise wing divisions with battens panicked in
    // step_by(0) during the actuator expansion.
    let mut v = act.clone();
    v["actuator"]["wing"]["elements"] = json!([0, 6]);
    cases.push(("wing-zero.json", v, vec!["actuator.wing.elements"]));
    // Fuzz finding (requirements): a flapping frequency of 7.5e168 Hz overflowed
    // the rocker-velocity variance; designs and requirements stop at 1e5 Hz.
    let mut v = act.clone();
    v["actuator"]["flapping_frequency_hz"] = json!(7.5e168);
    cases.push((
        "fast.json",
        v,
        vec!["actuator.flapping_frequency_hz", "1e5"],
    ));
    for (file, v, names) in &cases {
        let p = write_json(tmp.path(), file, v);
        let o = run(&["analyze", s(&p), "--out", s(&out)], &[]);
        assert_refused(&o, file, names);
    }

    // Every command names the file: compare (the second file bad), sweep, export, optimize.
    let bad = tmp.path().join("bad-second.json");
    std::fs::write(&bad, beam.replace("\"elements\": 20", "\"elements\": 0")).expect("write");
    let o = run(
        &[
            "compare",
            &case("cantilever-beam.json"),
            s(&bad),
            "--out",
            s(&out),
        ],
        &[],
    );
    assert_refused(&o, "bad-second.json", &["beams[0].elements"]);
    let o = run(&["sweep", s(&bad), "--out", s(&out)], &[]);
    assert_refused(&o, "bad-second.json", &["beams[0].elements"]);
    let o = run(
        &["export", s(&bad), "--inp", s(&tmp.path().join("x.inp"))],
        &[],
    );
    assert_refused(&o, "bad-second.json", &["beams[0].elements"]);
    let o = run(
        &["sweep", &case("cantilever-beam.json"), "--out", s(&out)],
        &[],
    );
    assert_refused(&o, "cantilever-beam.json", &["actuator"]);
    let mut req = case_json("requirements.json");
    req["bounds"]["crank_ratio"] = json!([0.4, 0.1]);
    let p = write_json(tmp.path(), "req-bounds.json", &req);
    let o = run(&["optimize", s(&p), "--out", s(&out)], &[]);
    assert_refused(&o, "req-bounds.json", &["bounds.crank_ratio"]);
    let mut req = case_json("requirements.json");
    req["template"]["wing"]["unknown"] = json!(1);
    let p = write_json(tmp.path(), "req-unknown.json", &req);
    let o = run(&["optimize", s(&p), "--out", s(&out)], &[]);
    assert_refused(&o, "req-unknown.json", &["template.wing", "unknown"]);
    assert!(!out.exists(), "a report was written for bad input");
}

// ---------------------------------------------------------------------------------------------
// Library: an unconstrained or partially constrained structure is analysed, not refused
// ---------------------------------------------------------------------------------------------

#[test]
fn partially_constrained_structure_reports_its_rigid_modes() {
    // The bar of cases/cantilever-beam.json held only against translation along z at its
    // root (one DOF of six): five rigid-body modes remain (translations x, y; rotations about
    // x, y through the root... and z), counted by kinematics: 6 − 1 = 5.
    let mut v = case_json("cantilever-beam.json");
    v["supports"] = json!([{"at": {"point": 0}, "fixed": ["uz"]}]);
    v["modes"] = json!(8);
    let text = v.to_string();
    let d = Design::from_json_str(&text, "partial.json").expect("valid");
    let a = modal::analyze(&d, "partial.json", &AnalysisOptions::default()).expect("analyses");
    let rigid = a
        .result
        .modes
        .iter()
        .filter(|m| m.kind == ModeKind::Rigid)
        .count();
    assert_eq!(rigid, 5);
    assert!(a.result.modes.iter().all(|m| m.frequency_hz.is_finite()));
}
