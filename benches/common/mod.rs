//! Shared by the benches: the cantilevered FV16 plate and best-of-N timing.

use std::time::Instant;

use flapmodal::design::Design;

/// The cantilevered plate (10 m × 10 m × 0.05 m steel, edge x = 0 clamped), n × n MITC4 shells.
pub fn plate(n: usize) -> Design {
    let text = format!(
        r#"{{ "name": "plate{n}", "materials": {{ "steel": {{ "youngs_modulus": 2.0e11, "poisson_ratio": 0.3, "density": 8000.0 }} }},
  "points": [[0,0,0],[10,0,0],[10,10,0],[0,10,0]],
  "shells": [ {{ "points": [0,1,2,3], "thickness": 0.05, "material": "steel", "elements": [{n}, {n}] }} ],
  "supports": [ {{ "at": {{ "line": [0, 3] }}, "fixed": ["ux","uy","uz","rx","ry","rz"] }} ] }}"#
    );
    Design::from_json_str(&text, "bench").expect("valid plate")
}

/// The shortest of `runs` timings of `f` (s), with its last result.
pub fn best_of<T>(runs: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..runs {
        let t = Instant::now();
        let r = f();
        best = best.min(t.elapsed().as_secs_f64());
        out = Some(r);
    }
    (best, out.expect("at least one run"))
}
