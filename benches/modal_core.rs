//! Assembly and eigen-solve timings of shell models of about 2,000 and 5,000 DOF (the
//! cantilevered FV16 plate), dense and sparse paths. Prints one table; no assertions.
//!
//! `cargo bench --bench modal_core`

mod common;

use common::{best_of, plate};
use flapmodal::assembly;
use flapmodal::mesh::Mesh;
use flapmodal::solve::{self, EigenOptions, SolverChoice};

fn main() {
    println!("| DOF | mesh+assembly [s] | dense solve, 10 modes [s] | sparse solve, 10 modes [s] | f1 dense [Hz] | f1 sparse [Hz] |");
    println!("|---|---|---|---|---|---|");
    for n in [18, 28] {
        let design = plate(n);
        let (t_asm, system) = best_of(3, || {
            let mesh = Mesh::generate(&design, "bench").expect("mesh");
            assembly::assemble(&design, &mesh, "bench").expect("assembly")
        });
        let options = EigenOptions {
            modes: 10,
            ..Default::default()
        };
        let (t_dense, dense) = best_of(2, || {
            solve::solve(&system.k, &system.m, SolverChoice::Dense, &options).expect("dense")
        });
        let (t_sparse, sparse) = best_of(3, || {
            solve::solve(&system.k, &system.m, SolverChoice::Sparse, &options)
        });
        let f = |l: f64| l.max(0.0).sqrt() / (2.0 * std::f64::consts::PI);
        let (ts, fs) = match sparse {
            Ok((s, _)) => (
                format!("{t_sparse:.3}"),
                format!("{:.6}", f(s.eigenvalues[0])),
            ),
            Err(e) => ("n/a".into(), format!("{e}")),
        };
        println!(
            "| {} | {t_asm:.3} | {t_dense:.3} | {ts} | {:.6} | {fs} |",
            system.k.rows(),
            f(dense.0.eigenvalues[0])
        );
    }
}
