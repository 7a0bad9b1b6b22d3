//! Kineto-elastodynamics of the actuator: small elastic deformation about the rigid motion
//! (Turcic & Midha 1984; Erdman & Sandor, *Mechanism Design*, ch. 7 "instantaneous structure").
//!
//! Model. At crank angle θ the structure is the FE model of `analyze` meshed at θ — the same
//! beams, shells, joints, drive spring and PRBM spring — with reduced stiffness K(θ) and mass
//! M(θ). The total motion of every nodal DOF is the rigid motion of its link plus the elastic
//! displacement u, in global axes; the rigid motion is prescribed (the crank turns at constant
//! ω₂ behind the gear train's compliance), so
//!
//! `M(θ) ü + C (u̇ − W(θ) u) + (K(θ) + K_σ(θ)) u = −M(θ) a_r(θ) + f_s(θ) + M(θ) g + f_a(θ)`
//!
//! - `a_r`: the rigid acceleration field of the mechanism ([`super::model::Topology::rigid_field`]);
//!   `f_s` the PRBM spring's moment on the rocker at the rigid configuration, `M g` gravity
//!   when `loads.gravity` is given, `f_a` the quasi-steady aerodynamic load of the rigid
//!   flapping ([`super::aerodynamics`]).
//! - `K_σ(θ)`: the geometric stiffness of the beams' axial forces in the quasi-static state
//!   under these loads (the coupler compressing or pulling the rocker, the spar's and battens'
//!   centrifugal tension; assembled as for prestressed modes, [`crate::assembly::geometric`]).
//!   The wing membrane's in-plane forces are left out: the untensioned film would wrinkle
//!   under their compressive part (K + K_σ indefinite), which a linear model cannot follow.
//! - Damping acts on the deformation rates in the links' own frames: the global rate of an
//!   elastic displacement riding on a link turning at ω is `u̇ = u̇_link + ω x̂ × u`, so the
//!   damping force is `C (u̇ − W u)` with `W` the block-diagonal `ω x̂ ×` of each node's link
//!   (this keeps the stiffness-proportional part from producing forces from the frame's
//!   rotation alone). C is the design's Rayleigh `αM + βK`, its discrete dampers, and its
//!   hysteretic loss factors as the equivalent viscous `K_η / ω₁` at the first elastic mode.
//!
//! Left out: the rate of change of the consistent mass matrix with the configuration (the
//! Coriolis/centripetal coupling of the rotating element interpolation, `Ṁ u̇`; the option
//! [`FlexibleOptions::coriolis`] adds it, and a test shows it changes the results by < 1 %),
//! and the elastic motion's effect back on the rigid motion (the crank speed is imposed).
//!
//! Numerics.
//! - **Crank-angle models.** The FE model is assembled at `model_angles` crank angles equally
//!   spaced over the turn (the same node numbering and constraint columns at every angle).
//! - **Configuration-dependent Ritz basis** (Wilson's load-dependent Ritz vectors with modes):
//!   the quasi-static responses `K⁻¹ f` to the inertial and to the remaining loads at
//!   `basis_angles` of those angles, and the lowest `modes_per_angle` modes of `K + K_σ` at
//!   `mode_angles` of them, M-orthonormalised together (vectors dependent to 1e-9 dropped).
//!   One basis serves the whole turn, so the elastic displacement `u = V q` is continuous and
//!   its coordinates mean the same at every angle. Convergence with the number of vectors is
//!   tested.
//! - **Interpolation.** The reduced matrices `VᵀKV`, `VᵀMV`, … and load vectors are periodic,
//!   smooth functions of θ; between the model angles they are interpolated trigonometrically
//!   (spectral accuracy; [`FlexibleModel::interpolation_error`] is measured against a model
//!   assembled half-way between two angles).
//! - **Time integration and the periodic steady state**: [`super::integration`].

use faer::sparse::linalg::cholesky::SymbolicCholesky;
use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;
use sprs::CsMat;

use super::model::{model_at, motion_at, AngleModel, LinkId, Topology};
use crate::assembly::geometric::{assemble_geometric_stiffness, ElementPrestress};
use crate::element::DOFS_PER_NODE;
use crate::error::Error;
use crate::mechanism::{FourBar, LinkageMotion};
use crate::solve::{self, EigenOptions, SolverChoice};

/// How the periodic steady state is reached.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SteadyState {
    /// Shooting on the period map (exact; default).
    #[default]
    Shooting,
    /// Plain integration from the quasi-static state through `periods` periods.
    Transient,
}

/// Options of the flexible analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlexibleOptions {
    /// Crank angles at which the FE model is assembled (default 36).
    pub model_angles: usize,
    /// Model angles whose quasi-static responses join the basis (default 12).
    pub basis_angles: usize,
    /// Model angles whose modes join the basis (default 4).
    pub mode_angles: usize,
    /// Modes per mode angle (default 8).
    pub modes_per_angle: usize,
    /// Add the `Ṁ u̇` coupling (default false).
    pub coriolis: bool,
    /// HHT-α parameter in [−⅓, 0] (default −0.05; 0 is Newmark's average acceleration).
    pub hht_alpha: f64,
    /// Include the geometric stiffness of the beams' axial forces (default true).
    pub geometric_stiffness: bool,
    /// Damp the deformation rates in the links' frames, `C (u̇ − W u)` (default true); false
    /// damps the global elastic rates `C u̇`.
    pub frame_damping: bool,
    pub steady_state: SteadyState,
}

impl Default for FlexibleOptions {
    fn default() -> Self {
        Self {
            model_angles: 36,
            basis_angles: 12,
            mode_angles: 4,
            modes_per_angle: 8,
            coriolis: false,
            hht_alpha: -0.05,
            geometric_stiffness: true,
            frame_damping: true,
            steady_state: SteadyState::Shooting,
        }
    }
}

/// `Y = A X` for a CSC matrix and a dense matrix: per stored entry one axpy of length
/// `X.ncols()` on the transposed (row-contiguous) operands.
pub(crate) fn spmm(a: &CsMat<f64>, x: &DMatrix<f64>) -> DMatrix<f64> {
    let r = x.ncols();
    let xt = x.transpose();
    let mut yt = DMatrix::<f64>::zeros(r, a.rows());
    let (src, dst) = (xt.as_slice(), yt.as_mut_slice());
    for (j, col) in a.outer_iterator().enumerate() {
        let s = &src[j * r..(j + 1) * r];
        for (i, &v) in col.iter() {
            for (d, s) in dst[i * r..(i + 1) * r].iter_mut().zip(s) {
                *d += v * s;
            }
        }
    }
    yt.transpose()
}

fn csc_vec(a: &CsMat<f64>, x: &[f64]) -> Vec<f64> {
    crate::statics::load_vector::csc_matvec(a, x)
}

/// `Tᵀ f` for the reduction's T.
fn reduce(t: &CsMat<f64>, f: &[f64]) -> DVector<f64> {
    DVector::from_iterator(
        t.cols(),
        t.outer_iterator()
            .map(|col| col.iter().map(|(r, &v)| v * f[r]).sum::<f64>()),
    )
}

/// `a += w b`.
fn add_scaled(a: &mut [f64], w: f64, b: &[f64]) {
    for (x, y) in a.iter_mut().zip(b) {
        *x += w * y;
    }
}

/// Everything the time integration needs at one model angle, in the Ritz coordinates.
#[derive(Debug, Clone)]
pub struct ReducedModel {
    pub k: DMatrix<f64>,
    pub m: DMatrix<f64>,
    pub c: DMatrix<f64>,
    /// `−Vᵀ C W V`: the frame-rotation correction of the damping (a stiffness-like term).
    pub kw: DMatrix<f64>,
    pub f: DVector<f64>,
    /// Drive torque `= rk·q + rm·q̈ + rc·q̇ + rw·q − f_drive`.
    pub rk: DVector<f64>,
    pub rm: DVector<f64>,
    pub rc: DVector<f64>,
    pub rw: DVector<f64>,
    pub f_drive: f64,
    /// Wing centre-of-mass displacement rows (y, z), m per unit q.
    pub wing: [DVector<f64>; 2],
}

impl ReducedModel {
    /// `self += w · o`, in place.
    fn axpy(&mut self, w: f64, o: &ReducedModel) {
        for (a, b) in [
            (&mut self.k, &o.k),
            (&mut self.m, &o.m),
            (&mut self.c, &o.c),
            (&mut self.kw, &o.kw),
        ] {
            add_scaled(a.as_mut_slice(), w, b.as_slice());
        }
        for (a, b) in [
            (&mut self.f, &o.f),
            (&mut self.rk, &o.rk),
            (&mut self.rm, &o.rm),
            (&mut self.rc, &o.rc),
            (&mut self.rw, &o.rw),
        ] {
            add_scaled(a.as_mut_slice(), w, b.as_slice());
        }
        for (a, b) in self.wing.iter_mut().zip(&o.wing) {
            add_scaled(a.as_mut_slice(), w, b.as_slice());
        }
        self.f_drive += w * o.f_drive;
    }

    fn zeros_like(o: &ReducedModel) -> Self {
        let r = o.k.nrows();
        let z = || DVector::zeros(r);
        ReducedModel {
            k: DMatrix::zeros(r, r),
            m: DMatrix::zeros(r, r),
            c: DMatrix::zeros(r, r),
            kw: DMatrix::zeros(r, r),
            f: z(),
            rk: z(),
            rm: z(),
            rc: z(),
            rw: z(),
            f_drive: 0.0,
            wing: [z(), z()],
        }
    }
}

/// Trigonometric interpolation weights (and their derivatives in x) of N equally spaced
/// periodic samples x_j = 2πj/N at x.
pub fn trig_weights(n: usize, x: f64) -> (Vec<f64>, Vec<f64>) {
    let nf = n as f64;
    let mut w = vec![0.0; n];
    let mut dw = vec![0.0; n];
    for j in 0..n {
        let d = x - std::f64::consts::TAU * j as f64 / nf;
        let s = (0.5 * d).sin();
        if s.abs() < 1e-12 {
            // At a node: the weight is 1 there (and its slope 0: the kernel is even).
            w[j] = 1.0;
            dw[j] = 0.0;
            continue;
        }
        let (sn, cn) = (0.5 * nf * d).sin_cos();
        let c = (0.5 * d).cos();
        if n % 2 == 1 {
            w[j] = sn / (nf * s);
            dw[j] = (0.5 * nf * cn * s - 0.5 * sn * c) / (nf * s * s);
        } else {
            w[j] = sn * c / (nf * s);
            dw[j] = (0.5 * nf * cn * c / s - 0.5 * sn / (s * s)) / nf;
        }
    }
    (w, dw)
}

/// The crank-angle models, the basis and the reduced models.
pub struct FlexibleModel {
    pub models: Vec<AngleModel>,
    pub motions: Vec<LinkageMotion>,
    pub topology: Topology,
    /// Ritz basis on the reduced DOFs, `n × r`.
    pub basis: DMatrix<f64>,
    /// The same on all nodal DOFs (`T V`).
    pub basis_full: DMatrix<f64>,
    pub reduced: Vec<ReducedModel>,
    /// First elastic natural frequency at the first model angle, Hz.
    pub first_frequency_hz: f64,
    /// Relative Frobenius error of the interpolated reduced K and M half-way between the first
    /// two model angles, against the model assembled there.
    pub interpolation_error: f64,
    pub warnings: Vec<String>,
}

/// Loads of the rigid motion at one model angle (all nodal DOFs): inertial, and the rest
/// (spring, gravity, air).
pub struct AngleLoads {
    pub inertial: Vec<f64>,
    pub other: Vec<f64>,
}

/// The loads of the rigid motion on the model.
pub fn rigid_loads(
    model: &AngleModel,
    topology: &Topology,
    motion: &LinkageMotion,
    spring: Option<super::rigid::RockerSpring>,
    gravity: Option<[f64; 3]>,
    aero: Option<&super::aerodynamics::WingAerodynamics>,
) -> AngleLoads {
    let a = topology.rigid_field(&model.mesh, motion, true);
    let inertial: Vec<f64> = csc_vec(&model.system.m_full, &a)
        .into_iter()
        .map(|v| -v)
        .collect();
    let n = model.mesh.node_count();
    let mut other = vec![0.0; n * DOFS_PER_NODE];
    if let Some(g) = gravity {
        let field = crate::statics::load_vector::uniform_translation(n, &g);
        other = csc_vec(&model.system.m_full, &field);
    }
    if let Some(s) = spring {
        other[topology.rocker_d * DOFS_PER_NODE + 3] -=
            s.stiffness * (motion.rocker.angle - s.unstressed_angle);
    }
    if let Some(a) = aero {
        let fa = a.nodal_loads(&model.mesh, &model.design, topology, &motion.rocker);
        for (o, v) in other.iter_mut().zip(fa) {
            *o += v;
        }
    }
    AngleLoads { inertial, other }
}

/// Inputs of [`FlexibleModel::build`].
pub struct FlexibleSetup<'a> {
    pub design: &'a crate::design::Design,
    pub file: &'a str,
    pub linkage: &'a FourBar,
    /// Crank angle of the first sample, rad.
    pub start_angle: f64,
    /// Signed crank speed, rad/s.
    pub crank_speed: f64,
    pub spring: Option<super::rigid::RockerSpring>,
    pub gravity: Option<[f64; 3]>,
    pub aero: Option<&'a super::aerodynamics::WingAerodynamics>,
    pub drive_damping: Option<f64>,
    pub options: FlexibleOptions,
}

fn solve_err(file: &str) -> impl Fn(solve::SolveError) -> Error + '_ {
    move |source| Error::Solve {
        file: file.to_string(),
        source,
    }
}

/// The symbolic Cholesky analysis (AMD ordering, supernodal) shared by the reduced
/// stiffnesses of the crank-angle models: they have one pattern (the same mesh, joints and
/// constraint columns at every angle), so it is analysed once; a model whose pattern differs
/// (an entry that vanishes exactly at one angle and is dropped by the assembly) is analysed on
/// its own.
struct StaticAnalysis {
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    symbolic: SymbolicCholesky<usize>,
}

impl StaticAnalysis {
    fn of(k: &CsMat<f64>, file: &str) -> Result<Self, Error> {
        use faer::sparse::linalg::cholesky::{
            factorize_symbolic_cholesky, CholeskySymbolicParams, SymmetricOrdering,
        };
        use faer::sparse::linalg::SupernodalThreshold;
        let kf = solve::as_faer(k).map_err(solve_err(file))?;
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
            ..Default::default()
        };
        let symbolic = factorize_symbolic_cholesky(
            kf.symbolic(),
            faer::Side::Lower,
            SymmetricOrdering::Amd,
            params,
        )
        .map_err(|e| {
            solve_err(file)(solve::SolveError::NotConverged(format!(
                "symbolic factorization failed: {e:?}"
            )))
        })?;
        Ok(Self {
            col_ptr: k.indptr().into_raw_storage().to_vec(),
            row_idx: k.indices().to_vec(),
            symbolic,
        })
    }

    fn matches(&self, k: &CsMat<f64>) -> bool {
        k.indptr().into_raw_storage() == self.col_ptr.as_slice() && k.indices() == self.row_idx
    }
}

/// Sparse Cholesky of a reduced stiffness, solving for several right-hand sides; the symbolic
/// analysis is `shared`'s when the pattern is its own.
fn static_solves(
    k: &CsMat<f64>,
    rhs: &[DVector<f64>],
    shared: &StaticAnalysis,
    file: &str,
) -> Result<Vec<DVector<f64>>, Error> {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::cholesky::llt::factor::LltRegularization;
    use faer::sparse::linalg::cholesky::LltRef;
    let own;
    let analysis = if shared.matches(k) {
        shared
    } else {
        own = StaticAnalysis::of(k, file)?;
        &own
    };
    let symbolic = &analysis.symbolic;
    let kf = solve::as_faer(k).map_err(solve_err(file))?;
    let mut values = vec![0.0; symbolic.len_val()];
    let mut mem = MemBuffer::new(
        symbolic.factorize_numeric_llt_scratch::<f64>(faer::Par::Seq, Default::default()),
    );
    symbolic
        .factorize_numeric_llt(
            &mut values,
            kf,
            faer::Side::Lower,
            LltRegularization::default(),
            faer::Par::Seq,
            MemStack::new(&mut mem),
            Default::default(),
        )
        .map_err(|_| {
            Error::invalid(
                file,
                "actuator",
                "the structure at a crank angle of the cycle is not held (its stiffness is singular): every link must be held by the drive and the joints",
            )
        })?;
    let n = k.rows();
    let mut b = faer::Mat::<f64>::from_fn(n, rhs.len(), |i, j| rhs[j][i]);
    let mut solve_mem =
        MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(rhs.len(), faer::Par::Seq));
    LltRef::new(symbolic, &values).solve_in_place_with_conj(
        faer::Conj::No,
        b.as_mut(),
        faer::Par::Seq,
        MemStack::new(&mut solve_mem),
    );
    Ok((0..rhs.len())
        .map(|j| DVector::from_iterator(n, (0..n).map(|i| b[(i, j)])))
        .collect())
}

impl FlexibleModel {
    /// Assembles the crank-angle models, builds the Ritz basis and the reduced models.
    pub fn build(setup: &FlexibleSetup<'_>) -> Result<Self, Error> {
        let o = &setup.options;
        let nm = o.model_angles;
        let file = setup.file;
        let dir = setup.crank_speed.signum();
        let angles: Vec<f64> = (0..nm)
            .map(|j| setup.start_angle + dir * std::f64::consts::TAU * j as f64 / nm as f64)
            .collect();
        let models: Vec<AngleModel> = angles
            .par_iter()
            .map(|&a| model_at(setup.design, file, a))
            .collect::<Result<_, _>>()?;
        let motions: Vec<LinkageMotion> = angles
            .iter()
            .map(|&a| motion_at(setup.linkage, a, setup.crank_speed, file))
            .collect::<Result<_, _>>()?;
        let topology = Topology::of(&models[0], &motions[0], file)?;
        let rayleigh = crate::modal::damping::rayleigh_coefficients(setup.design.damping.as_ref())
            .unwrap_or(crate::modal::damping::RayleighCoefficients {
                alpha: 0.0,
                beta: 0.0,
            });
        // Per angle: loads, quasi-static state, geometric stiffness.
        struct PerAngle {
            f_in: DVector<f64>,
            f_other: DVector<f64>,
            f_full: Vec<f64>,
            statics: [DVector<f64>; 2],
            k_sigma: Option<crate::assembly::geometric::GeometricStiffness>,
        }
        let analysis = StaticAnalysis::of(&models[0].system.k, file)?;
        let per: Vec<PerAngle> = models
            .par_iter()
            .zip(&motions)
            .map(|(model, motion)| -> Result<PerAngle, Error> {
                let loads = rigid_loads(
                    model,
                    &topology,
                    motion,
                    setup.spring,
                    setup.gravity,
                    setup.aero,
                );
                let t = &model.system.reduction.t;
                let f_in = reduce(t, &loads.inertial);
                let f_other = reduce(t, &loads.other);
                let total = &f_in + &f_other;
                let sol = static_solves(
                    &model.system.k,
                    &[f_in.clone(), f_other.clone(), total],
                    &analysis,
                    file,
                )?;
                let u_full = model.system.reduction.expand(sol[2].as_slice());
                let mut plain = model.design.clone();
                plain.loads = None;
                let r = crate::statics::recovery::element_resultants(
                    &plain,
                    &model.mesh,
                    &u_full,
                    file,
                )?;
                // Beams only: the membrane's in-plane compression would wrinkle the untensioned
                // film (K + K_σ indefinite), which a linear model cannot follow.
                let prestress = ElementPrestress {
                    beams: r.beam_axial_force,
                    shells: vec![[0.0; 3]; r.shell_membrane_force.len()],
                };
                let k_sigma = if !setup.options.geometric_stiffness {
                    None
                } else {
                    Some(assemble_geometric_stiffness(
                        &model.design,
                        &model.mesh,
                        &model.system,
                        &prestress,
                        file,
                    )?)
                };
                let f_full: Vec<f64> = loads
                    .inertial
                    .iter()
                    .zip(&loads.other)
                    .map(|(a, b)| a + b)
                    .collect();
                Ok(PerAngle {
                    f_in,
                    f_other,
                    f_full,
                    statics: [sol[0].clone(), sol[1].clone()],
                    k_sigma,
                })
            })
            .collect::<Result<_, _>>()?;
        let k_total = |j: usize| -> CsMat<f64> {
            match &per[j].k_sigma {
                Some(g) => crate::assembly::geometric::sum(&models[j].system.k, &g.k),
                None => models[j].system.k.clone(),
            }
        };
        // Modes at the mode angles.
        let every = |count: usize| -> Vec<usize> {
            let count = count.clamp(1, nm);
            (0..count).map(|i| i * nm / count).collect()
        };
        let mode_sets: Vec<(Vec<f64>, faer::Mat<f64>)> = every(o.mode_angles)
            .par_iter()
            .map(|&j| {
                let k = k_total(j);
                let n = k.rows();
                let (sol, _) = solve::solve(
                    &k,
                    &models[j].system.m,
                    SolverChoice::Auto,
                    &EigenOptions {
                        modes: o.modes_per_angle.min(n),
                        shift: None,
                        tolerance: 1e-8,
                    },
                )
                .map_err(solve_err(file))?;
                Ok((sol.eigenvalues, sol.eigenvectors))
            })
            .collect::<Result<_, Error>>()?;
        let first_frequency_hz = mode_sets[0]
            .0
            .iter()
            .find(|&&l| l > 0.0)
            .map(|l| l.sqrt() / std::f64::consts::TAU)
            .unwrap_or(0.0);
        // Candidate vectors.
        let n = models[0].system.k.rows();
        let mut cand: Vec<DVector<f64>> = Vec::new();
        for j in every(o.basis_angles) {
            for s in &per[j].statics {
                cand.push(s.clone());
            }
        }
        for (_, vecs) in &mode_sets {
            for c in 0..vecs.ncols() {
                cand.push(DVector::from_iterator(n, (0..n).map(|i| vecs[(i, c)])));
            }
        }
        // M-orthonormalisation in the first model's mass: classical Gram–Schmidt applied twice
        // (CGS2; Giraud, Langou & Rozložník 2005: as orthogonal as modified Gram–Schmidt
        // twice). The projections need only the stored M bᵢ; the remaining norm is taken on a
        // fresh M w (an updated one would carry the cancellation error of the projections
        // into the dependence test), so each candidate costs two products with M.
        let m0 = &models[0].system.m;
        let mut basis: Vec<DVector<f64>> = Vec::new();
        let mut m_basis: Vec<DVector<f64>> = Vec::new();
        for v in cand {
            let mv = DVector::from_vec(csc_vec(m0, v.as_slice()));
            let norm0 = v.dot(&mv).sqrt();
            // A zero or NaN norm (a candidate with no mass) is skipped.
            if norm0.is_nan() || norm0 <= 0.0 {
                continue;
            }
            let mut w = v / norm0;
            for _ in 0..2 {
                let p: Vec<f64> = m_basis.iter().map(|mb| mb.dot(&w)).collect();
                for (b, &pi) in basis.iter().zip(&p) {
                    w.axpy(-pi, b, 1.0);
                }
            }
            let mw = DVector::from_vec(csc_vec(m0, w.as_slice()));
            let nw = w.dot(&mw).sqrt();
            if nw > 1e-9 {
                basis.push(w / nw);
                m_basis.push(mw / nw);
            }
        }
        let r = basis.len();
        let v = DMatrix::from_columns(&basis);
        let t = &models[0].system.reduction.t;
        let v_full = spmm(t, &v);
        // W V_full at each angle: ω x̂ × on translations and rotations of each node.
        let w_times = |motion: &LinkageMotion| -> DMatrix<f64> {
            let omega = topology.node_angular_velocity(motion);
            let mut out = DMatrix::zeros(v_full.nrows(), r);
            for (node, w) in omega.iter().enumerate() {
                if *w == 0.0 {
                    continue;
                }
                for c in 0..r {
                    for off in [0, 3] {
                        let b = node * DOFS_PER_NODE + off;
                        let (y, z) = (v_full[(b + 1, c)], v_full[(b + 2, c)]);
                        out[(b + 1, c)] = -w * z;
                        out[(b + 2, c)] = w * y;
                    }
                }
            }
            out
        };
        let (alpha, beta) = (rayleigh.alpha, rayleigh.beta);
        let omega1 = std::f64::consts::TAU * first_frequency_hz;
        let drive_damper = setup
            .drive_damping
            .filter(|_| topology.drive_dof / DOFS_PER_NODE != topology.link_nodes[0][0]);
        let crank_a_rx = topology.link_nodes[0][0] * DOFS_PER_NODE + 3;
        let wing_mass_rows = |model: &AngleModel| -> Option<[Vec<f64>; 2]> {
            if !topology.wing_node.iter().any(|&w| w) {
                return None;
            }
            let nf = model.mesh.node_count() * DOFS_PER_NODE;
            let mut rows = [vec![0.0; nf], vec![0.0; nf]];
            for (k, row) in rows.iter_mut().enumerate() {
                let mut e = vec![0.0; nf];
                for (i, &w) in topology.wing_node.iter().enumerate() {
                    if w {
                        e[i * DOFS_PER_NODE + 1 + k] = 1.0;
                    }
                }
                *row = csc_vec(&model.system.m_full, &e);
            }
            Some(rows)
        };
        // Per angle three sparse products on all nodal DOFs (Vᵀ Tᵀ K T V = V_fullᵀ K_full V_full).
        let reduced: Vec<(ReducedModel, DMatrix<f64>)> = (0..nm)
            .into_par_iter()
            .map(|j| {
                let model = &models[j];
                let sys = &model.system;
                let kfv = spmm(&sys.k_full, &v_full);
                let mfv = spmm(&sys.m_full, &v_full);
                let vt = v_full.transpose();
                let k_el = &vt * &kfv;
                let mr = &vt * &mfv;
                let mut kr = k_el.clone();
                let mut rk: DVector<f64> = kfv.row(topology.drive_dof).transpose();
                if let Some(g) = &per[j].k_sigma {
                    let gv = spmm(&g.k_full, &v_full);
                    kr += &vt * &gv;
                    rk += gv.row(topology.drive_dof).transpose();
                }
                let mut cr = &mr * alpha + &k_el * beta;
                if let Some(cd) = &model.damping.c_discrete {
                    cr += v.transpose() * spmm(cd, &v);
                }
                if let (Some(kl), true) = (&model.damping.k_loss, omega1 > 0.0) {
                    cr += v.transpose() * spmm(kl, &v) / omega1;
                }
                // C_full W V_full = W-rotated columns through the symmetric C_full:
                // (C V)ᵀ (W V) projects Tᵀ C W u on the basis.
                let cv = &mfv * alpha + &kfv * beta;
                let wv = w_times(&motions[j]);
                let wv = if setup.options.frame_damping {
                    wv
                } else {
                    DMatrix::zeros(wv.nrows(), wv.ncols())
                };
                let kw = -(cv.transpose() * &wv);
                let dof = topology.drive_dof;
                // Row `dof` of C_full W V_full: the column `dof` of the symmetric C_full against
                // W V_full.
                let mut cw_row = DVector::<f64>::zeros(r);
                for (mat, coef) in [(&sys.m_full, alpha), (&sys.k_full, beta)] {
                    if coef == 0.0 {
                        continue;
                    }
                    if let Some(col) = mat.outer_view(dof) {
                        for (i, &x) in col.iter() {
                            cw_row += wv.row(i).transpose() * (coef * x);
                        }
                    }
                }
                let f = v.transpose() * (&per[j].f_in + &per[j].f_other);
                let rm: DVector<f64> = mfv.row(dof).transpose();
                let mut rc: DVector<f64> = &rm * alpha + kfv.row(dof).transpose() * beta;
                if let Some(c) = drive_damper {
                    rc -= v_full.row(crank_a_rx).transpose() * c;
                }
                let rw: DVector<f64> = -cw_row;
                let wing = match wing_mass_rows(model) {
                    Some(rows) => {
                        let mass: f64 = {
                            let mut e = vec![0.0; rows[0].len()];
                            for (i, &w) in topology.wing_node.iter().enumerate() {
                                if w {
                                    e[i * DOFS_PER_NODE + 1] = 1.0;
                                }
                            }
                            e.iter().zip(&rows[0]).map(|(a, b)| a * b).sum()
                        };
                        rows.map(|row| {
                            let row = DVector::from_vec(row);
                            (v_full.transpose() * row) / mass
                        })
                    }
                    None => [DVector::zeros(r), DVector::zeros(r)],
                };
                (
                    ReducedModel {
                        k: kr,
                        m: mr,
                        c: cr,
                        kw,
                        f,
                        rk,
                        rm,
                        rc,
                        rw,
                        f_drive: per[j].f_full[dof],
                        wing,
                    },
                    k_el,
                )
            })
            .collect();
        let (reduced, k_elastic): (Vec<ReducedModel>, Vec<DMatrix<f64>>) =
            reduced.into_iter().unzip();
        // Interpolation check half-way between the first two angles.
        let half = setup.start_angle + dir * 0.5 * std::f64::consts::TAU / nm as f64;
        let mid = model_at(setup.design, file, half)?;
        let kv = spmm(&mid.system.k, &v);
        let k_direct = v.transpose() * kv;
        let m_direct = v.transpose() * spmm(&mid.system.m, &v);
        let (w, _) = trig_weights(nm, 0.5 * std::f64::consts::TAU / nm as f64);
        let mut k_int = DMatrix::zeros(r, r);
        let mut m_int = DMatrix::zeros(r, r);
        for j in 0..nm {
            k_int += &k_elastic[j] * w[j];
            m_int += &reduced[j].m * w[j];
        }
        let interpolation_error = ((&k_int - &k_direct).norm() / k_direct.norm())
            .max((&m_int - &m_direct).norm() / m_direct.norm());
        let mut warnings = Vec::new();
        if interpolation_error > 1e-3 {
            warnings.push(format!(
                "the reduced matrices interpolated between the {nm} crank-angle models differ by {:.1e} from a model assembled between them: use more model angles",
                interpolation_error
            ));
        }
        Ok(FlexibleModel {
            models,
            motions,
            topology,
            basis: v,
            basis_full: v_full,
            reduced,
            first_frequency_hz,
            interpolation_error,
            warnings,
        })
    }

    /// The reduced model interpolated at crank phase x = ω t (rad, in the direction of
    /// motion), and its derivative in x.
    pub fn at(&self, x: f64) -> (ReducedModel, ReducedModel) {
        let n = self.reduced.len();
        let (w, dw) = trig_weights(n, x);
        let mut a = ReducedModel::zeros_like(&self.reduced[0]);
        let mut d = ReducedModel::zeros_like(&self.reduced[0]);
        for j in 0..n {
            if w[j] != 0.0 {
                a.axpy(w[j], &self.reduced[j]);
            }
            if dw[j] != 0.0 {
                d.axpy(dw[j], &self.reduced[j]);
            }
        }
        (a, d)
    }

    /// The basis size r.
    pub fn basis_size(&self) -> usize {
        self.basis.ncols()
    }

    /// Link of each mesh node.
    pub fn node_link(&self) -> &[LinkId] {
        &self.topology.node_link
    }
}
