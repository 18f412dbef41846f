//! DG16M's dual-grasp force test (SOCP, solved with Clarabel) and the classic
//! wrench-hull force-closure test as a second opinion.
//!
//! **Force test** ([`force_test`]). Four contacts (two per gripper), contact
//! `i` at `pᵢ` with outward normal `nᵢ`; its force in its contact frame
//! `(−nᵢ, t₁, t₂)` is `fᵢ = (fₙ, f₁, f₂)`. The grasp map column block is
//! `Gᵢ = [Rᵢ; [pᵢ − com]× Rᵢ]` (torques about the centre of mass). Solve
//!
//! ```text
//! min s  s.t.  (s, Σ Gᵢ fᵢ + w_ext) ∈ SOC₇,  (μ fₙ, f₁, f₂) ∈ SOC₃,  (F_max, fᵢ) ∈ SOC₄
//! ```
//!
//! with `w_ext = (0, 0, −m g, 0, 0, 0)` (gravity at the centre of mass). Units
//! are raw N and N·m as in DG16M (no torque scaling). The residual reported is
//! `‖Σ Gᵢ fᵢ + w_ext‖` recomputed in f64 from the returned forces; the pair
//! passes when it is `< threshold` (1e-5) and the solver reports success.
//! Clarabel's tolerances are tightened to 1e-10 so feasible problems come out
//! at ~1e-9 and the 1e-5 threshold separates cleanly (see the tests).
//!
//! **Wrench hull** ([`wrench_hull`]). Each friction cone is discretised with
//! 8 edges `−nᵢ + μ(cos φ t₁ + sin φ t₂)` (unit normal force); wrenches are
//! `(d, (p − com) × d / L)` with `L` the object's characteristic length (half
//! its AABB diagonal) so force and torque are commensurate. Origin strictly
//! inside the hull ⇔ the 6 × 32 wrench matrix has rank 6 and the LP
//! `max τ s.t. Σλⱼwⱼ = 0, Σλⱼ = 1, λⱼ ≥ τ` has τ* > 0 (exact, Clarabel).
//! The epsilon metric (radius of the largest origin-centred ball in the hull)
//! is approximated from above by `min_u max_j u·wⱼ` over 512 seeded unit
//! directions (plus ±axes); 0 when not in force closure.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Force-test parameters.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default)]
pub struct ForceConfig {
    /// Friction coefficient μ.
    pub friction: f64,
    /// Bound on each contact force's magnitude (N).
    pub max_force: f64,
    /// Gravity (m/s²).
    pub gravity: f64,
    /// Pass threshold on the residual.
    pub threshold: f64,
}

impl Default for ForceConfig {
    fn default() -> Self {
        Self { friction: 0.4, max_force: 60.0, gravity: 9.81, threshold: 1e-5 }
    }
}

/// Result of [`force_test`].
#[derive(Clone, Copy, Debug)]
pub struct ForceResult {
    /// `‖Σ Gᵢ fᵢ + w_ext‖` at the solution (N, N·m mixed as in DG16M).
    pub residual: f64,
    /// World-frame contact forces (N), applied by the fingers on the object.
    pub forces: [DVec3; 4],
    /// Residual below threshold and the solver converged.
    pub pass: bool,
}

/// A contact: position and outward normal (world, metres).
#[derive(Clone, Copy, Debug)]
pub struct Contact {
    /// Position.
    pub p: DVec3,
    /// Outward unit normal.
    pub n: DVec3,
}

/// Contact frame `(−n, t₁, t₂)`.
fn frame(n: DVec3) -> [DVec3; 3] {
    let e = -n.normalize();
    let t = if e.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    let t1 = (t - t.dot(e) * e).normalize();
    let t2 = e.cross(t1);
    [e, t1, t2]
}

fn settings() -> DefaultSettings<f64> {
    let mut s = DefaultSettings::<f64>::default();
    s.verbose = false;
    s.tol_gap_abs = 1e-10;
    s.tol_gap_rel = 1e-10;
    s.tol_feas = 1e-10;
    s.tol_ktratio = 1e-8;
    s.max_iter = 100;
    s
}

/// DG16M force test for four contacts of an object of `mass` (kg) with centre of mass `com`.
pub fn force_test(contacts: &[Contact; 4], com: DVec3, mass: f64, cfg: &ForceConfig) -> ForceResult {
    let frames: Vec<[DVec3; 3]> = contacts.iter().map(|c| frame(c.n)).collect();
    // wrench columns
    let mut cols = [[0.0f64; 6]; 12];
    for i in 0..4 {
        let r = contacts[i].p - com;
        for k in 0..3 {
            let d = frames[i][k];
            let tq = r.cross(d);
            cols[3 * i + k] = [d.x, d.y, d.z, tq.x, tq.y, tq.z];
        }
    }
    let w_ext = [0.0, 0.0, -mass * cfg.gravity, 0.0, 0.0, 0.0];
    let nvar = 13;
    let (mut ri, mut ci, mut vv) = (Vec::new(), Vec::new(), Vec::new());
    let mut b = Vec::new();
    // SOC7: (s, W f + w)
    ri.push(0);
    ci.push(12);
    vv.push(-1.0);
    b.push(0.0);
    for row in 0..6 {
        for (j, col) in cols.iter().enumerate() {
            if col[row] != 0.0 {
                ri.push(1 + row);
                ci.push(j);
                vv.push(-col[row]);
            }
        }
        b.push(w_ext[row]);
    }
    let mut r0 = 7;
    for i in 0..4 {
        // SOC3 friction: (mu fn, f1, f2)
        ri.extend([r0, r0 + 1, r0 + 2]);
        ci.extend([3 * i, 3 * i + 1, 3 * i + 2]);
        vv.extend([-cfg.friction, -1.0, -1.0]);
        b.extend([0.0, 0.0, 0.0]);
        r0 += 3;
    }
    for i in 0..4 {
        // SOC4 magnitude: (Fmax, f)
        b.push(cfg.max_force);
        for k in 0..3 {
            ri.push(r0 + 1 + k);
            ci.push(3 * i + k);
            vv.push(-1.0);
            b.push(0.0);
        }
        r0 += 4;
    }
    let a = CscMatrix::new_from_triplets(r0, nvar, ri, ci, vv);
    let p = CscMatrix::<f64>::zeros((nvar, nvar));
    let mut q = vec![0.0; nvar];
    q[12] = 1.0;
    let mut cones = vec![SupportedConeT::SecondOrderConeT(7)];
    cones.extend(std::iter::repeat_n(SupportedConeT::SecondOrderConeT(3), 4));
    cones.extend(std::iter::repeat_n(SupportedConeT::SecondOrderConeT(4), 4));
    let fail = ForceResult { residual: f64::INFINITY, forces: [DVec3::ZERO; 4], pass: false };
    let Ok(mut solver) = DefaultSolver::new(&p, &q, &a, &b, &cones, settings()) else {
        return fail;
    };
    solver.solve();
    let ok = matches!(solver.solution.status, SolverStatus::Solved | SolverStatus::AlmostSolved);
    let x = &solver.solution.x;
    if x.len() != nvar || x.iter().any(|v| !v.is_finite()) {
        return fail;
    }
    let mut forces = [DVec3::ZERO; 4];
    let mut res = w_ext;
    for i in 0..4 {
        let f = DVec3::new(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
        forces[i] = frames[i][0] * f.x + frames[i][1] * f.y + frames[i][2] * f.z;
        for k in 0..3 {
            for (row, r) in res.iter_mut().enumerate() {
                *r += cols[3 * i + k][row] * x[3 * i + k];
            }
        }
    }
    let residual = res.iter().map(|v| v * v).sum::<f64>().sqrt();
    ForceResult { residual, forces, pass: ok && residual < cfg.threshold }
}

/// Result of [`wrench_hull`].
#[derive(Clone, Copy, Debug)]
pub struct HullResult {
    /// Origin strictly inside the convex hull of the discretised cone wrenches.
    pub force_closure: bool,
    /// Approximate epsilon metric (0 when not in force closure).
    pub epsilon: f64,
}

fn rank(rows: &mut [Vec<f64>], tol: f64) -> usize {
    let (m, n) = (rows.len(), rows[0].len());
    let mut r = 0;
    for c in 0..n {
        if r == m {
            break;
        }
        let piv = (r..m).max_by(|&a, &b| rows[a][c].abs().total_cmp(&rows[b][c].abs())).unwrap();
        if rows[piv][c].abs() <= tol {
            continue;
        }
        rows.swap(r, piv);
        for k in 0..m {
            if k != r {
                let f = rows[k][c] / rows[r][c];
                for j in c..n {
                    rows[k][j] -= f * rows[r][j];
                }
            }
        }
        r += 1;
    }
    r
}

/// Wrench-hull force-closure test with 8-edge friction cones; `length` scales torques (m).
pub fn wrench_hull(contacts: &[Contact], com: DVec3, friction: f64, length: f64) -> HullResult {
    const EDGES: usize = 8;
    let mut w: Vec<[f64; 6]> = Vec::new();
    for c in contacts {
        let [e, t1, t2] = frame(c.n);
        for k in 0..EDGES {
            let phi = std::f64::consts::TAU * k as f64 / EDGES as f64;
            let d = e + friction * (t1 * phi.cos() + t2 * phi.sin());
            let tq = (c.p - com).cross(d) / length;
            w.push([d.x, d.y, d.z, tq.x, tq.y, tq.z]);
        }
    }
    let nw = w.len();
    let none = HullResult { force_closure: false, epsilon: 0.0 };
    let mut rows: Vec<Vec<f64>> = (0..6).map(|r| w.iter().map(|x| x[r]).collect()).collect();
    if rank(&mut rows, 1e-9) < 6 {
        return none;
    }
    // variables [lambda (nw), tau]; minimise -tau
    let nvar = nw + 1;
    let (mut ri, mut ci, mut vv) = (Vec::new(), Vec::new(), Vec::new());
    let mut b = Vec::new();
    for row in 0..6 {
        for (j, x) in w.iter().enumerate() {
            ri.push(row);
            ci.push(j);
            vv.push(x[row]);
        }
        b.push(0.0);
    }
    for j in 0..nw {
        ri.push(6);
        ci.push(j);
        vv.push(1.0);
    }
    b.push(1.0);
    for j in 0..nw {
        // slack = lambda_j - tau >= 0
        ri.extend([7 + j, 7 + j]);
        ci.extend([j, nw]);
        vv.extend([-1.0, 1.0]);
        b.push(0.0);
    }
    let a = CscMatrix::new_from_triplets(7 + nw, nvar, ri, ci, vv);
    let p = CscMatrix::<f64>::zeros((nvar, nvar));
    let mut q = vec![0.0; nvar];
    q[nw] = -1.0;
    let cones = [SupportedConeT::ZeroConeT(7), SupportedConeT::NonnegativeConeT(nw)];
    let mut s = settings();
    s.tol_gap_abs = 1e-9;
    s.tol_gap_rel = 1e-9;
    s.tol_feas = 1e-9;
    let Ok(mut solver) = DefaultSolver::new(&p, &q, &a, &b, &cones, s) else {
        return none;
    };
    solver.solve();
    let solved = matches!(solver.solution.status, SolverStatus::Solved | SolverStatus::AlmostSolved);
    let tau = solver.solution.x.get(nw).copied().unwrap_or(0.0);
    if !solved || tau <= 1e-7 {
        return none;
    }
    // epsilon: min over directions of the support function
    let mut rng = crate::rng::Rng::new(0xE95, 0);
    let mut eps = f64::INFINITY;
    let mut dirs: Vec<[f64; 6]> = Vec::with_capacity(524);
    for k in 0..12 {
        let mut u = [0.0; 6];
        u[k / 2] = if k % 2 == 0 { 1.0 } else { -1.0 };
        dirs.push(u);
    }
    for _ in 0..512 {
        let mut u = [0.0; 6];
        for x in u.iter_mut() {
            *x = rng.normal() as f64;
        }
        let n = u.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-12);
        u.iter_mut().for_each(|x| *x /= n);
        dirs.push(u);
    }
    for u in &dirs {
        let h = w.iter().map(|x| (0..6).map(|r| x[r] * u[r]).sum::<f64>()).fold(f64::NEG_INFINITY, f64::max);
        eps = eps.min(h);
    }
    HullResult { force_closure: true, epsilon: eps.max(0.0) }
}
