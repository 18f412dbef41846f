//! Physics pair score (`shaders/pair_physics.wgsl`): DG16M's dual-grasp force
//! test on every candidate pair, solved by a fixed-iteration accelerated
//! projected gradient, under a few centres of mass.
use super::{f, groups_1d, Bindings, Kernel, Work};
use super::Shader;

/// Pairing modes (`mode`): how the physics share and the critic's score combine.
pub mod mode {
    /// `share + 1e-3 · critic` (the critic only breaks ties).
    pub const PHYSICS: u32 = 1;
    /// `share · critic`.
    pub const BOTH: u32 = 2;
}

/// Floats per candidate in `contacts`: p₀ (3), n₀ (3), p₁ (3), n₁ (3), valid, 3 pad.
pub const CONTACT_RECORD: usize = 16;

/// `pairs [P][2]`, `contacts [K][16]`, `coms [C][4]` (x, y, z, weight; weights
/// sum to 1), `critic [P]` (−1 = not a pair) → `score [P]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct PairPhysicsParams {
    /// Unordered pairs.
    pub pairs: u32,
    /// Centres of mass in `coms`.
    pub ncom: u32,
    /// Solver iterations.
    pub iters: u32,
    /// [`mode`].
    pub mode: u32,
    /// Friction coefficient μ.
    pub mu: f32,
    /// Bound on each contact force (N).
    pub fmax: f32,
    /// Object weight m·g (N).
    pub weight: f32,
    /// Pass threshold on the residual, relative to the weight.
    pub tau: f32,
    /// Softness: a centre where the pair fails still counts
    /// `exp(−(‖r‖ − τw) / (soft·w))` (0 = pass or fail only).
    pub soft: f32,
    /// Padding.
    pub _pad: [u32; 3],
}

impl Kernel for PairPhysicsParams {
    type Params = Self;
    fn params(&self) -> Self {
        *self
    }
    const SHADER: Shader = Shader::PairPhysics;
    const BINDINGS: Bindings = Bindings { read: &["pairs", "contacts", "coms", "critic"], write: &["score"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d(self.pairs as usize, 64)
    }
    fn work(&self) -> Work {
        // per iteration: residual (4 crosses + sums ≈ 60), gradients (4 × 12),
        // step, 4 cone-and-ball projections (≈ 30 each), momentum (24 × 3)
        let per = 300.0 * f(self.iters) + 400.0;
        Work::new(per * f(self.pairs) * f(self.ncom), f(self.pairs) * 4.0 + 4.0 * f(self.ncom) + 32.0 * f(self.pairs))
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[pairs, contacts, coms, critic], [score]) = (r, w) else { return };
        forward(self, pairs, contacts, coms, critic, score);
    }
}

// ---- CPU twin ----

use crate::kernels::layout::contact;

type V = [f32; 3];

fn add(a: V, b: V) -> V {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn sub(a: V, b: V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn mul(a: V, s: f32) -> V {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn dot(a: V, b: V) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: V, b: V) -> V {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn len(a: V) -> f32 {
    dot(a, a).sqrt()
}

/// Projection onto the cone of axis `e` (unit) and half-angle atan μ.
fn cone(x: V, e: V, mu: f32) -> V {
    let s = dot(x, e);
    let v = sub(x, mul(e, s));
    let t = len(v);
    if t <= mu * s {
        return x;
    }
    if mu * t <= -s {
        return [0.0; 3];
    }
    let c = 1.0 / (1.0 + mu * mu).sqrt();
    // boundary ray d = c (e + μ v/t); projection = max(0, x·d) d
    let d = mul(add(e, mul(v, mu / t.max(1e-30))), c);
    mul(d, dot(x, d).max(0.0))
}

/// Exact projection onto the cone ∩ ball of radius `fmax`.
fn project(x: V, e: V, mu: f32, fmax: f32) -> V {
    let y = cone(x, e, mu);
    let l = len(y);
    if l > fmax {
        mul(y, fmax / l)
    } else {
        y
    }
}

/// Cholesky factor (lower) of a symmetric positive definite 6 × 6 matrix.
fn cholesky(m: &[[f32; 6]; 6]) -> [[f32; 6]; 6] {
    let mut l = [[0.0f32; 6]; 6];
    for i in 0..6 {
        for j in 0..=i {
            let mut s = m[i][j];
            for k in 0..j {
                s -= l[i][k] * l[j][k];
            }
            l[i][j] = if i == j { s.max(1e-20).sqrt() } else { s / l[j][j] };
        }
    }
    l
}

/// Solve `L Lᵀ z = r`.
fn chol_solve(l: &[[f32; 6]; 6], r: [f32; 6]) -> [f32; 6] {
    let mut y = [0.0f32; 6];
    for i in 0..6 {
        let mut s = r[i];
        for k in 0..i {
            s -= l[i][k] * y[k];
        }
        y[i] = s / l[i][i];
    }
    let mut z = [0.0f32; 6];
    for i in (0..6).rev() {
        let mut s = y[i];
        for k in i + 1..6 {
            s -= l[k][i] * z[k];
        }
        z[i] = s / l[i][i];
    }
    z
}

/// One solve's outcome.
#[derive(Clone, Copy, Debug)]
pub struct Solve {
    /// `‖r‖` at the last iterate (N, torque rows divided by ℓ): an upper bound on the distance.
    pub upper: f32,
    /// The dual value at `r/‖r‖`: a lower bound on the distance (> 0 proves the pair cannot hold).
    pub lower: f32,
}

/// The force test for contacts `p`, outward normals `n`, centre of mass `c`.
pub fn solve(p: &[V; 4], n: &[V; 4], c: V, prm: &PairPhysicsParams) -> Solve {
    let (mu, fmax, w) = (prm.mu, prm.fmax, prm.weight);
    let e: [V; 4] = std::array::from_fn(|i| {
        let l = len(n[i]).max(1e-12);
        mul(n[i], -1.0 / l)
    });
    let a: [V; 4] = std::array::from_fn(|i| sub(p[i], c));
    let ell = (a.iter().map(|x| len(*x)).sum::<f32>() / 4.0).max(0.05);
    let il = 1.0 / ell;
    // A = W Wᵀ + εI (6 × 6) and its Cholesky factor: the iteration minimises
    // ½‖L⁻¹ r‖², whose Hessian Wᵀ A⁻¹ W is (nearly) a projection, so step 1 is
    // safe and the conditioning of W does not matter.
    let mut am = [[0.0f32; 6]; 6];
    for ai in &a {
        for k in 0..3 {
            let mut ek = [0.0f32; 3];
            ek[k] = 1.0;
            let tq = mul(cross(*ai, ek), il);
            let col = [ek[0], ek[1], ek[2], tq[0], tq[1], tq[2]];
            for r in 0..6 {
                for q in 0..6 {
                    am[r][q] += col[r] * col[q];
                }
            }
        }
    }
    let tr: f32 = (0..6).map(|k| am[k][k]).sum();
    for (k, row) in am.iter_mut().enumerate() {
        row[k] += 1e-4 * tr / 6.0;
    }
    let lc = cholesky(&am);
    let precond = |rf: V, rt: V| -> (V, V) {
        let z = chol_solve(&lc, [rf[0], rf[1], rf[2], rt[0], rt[1], rt[2]]);
        ([z[0], z[1], z[2]], [z[3], z[4], z[5]])
    };
    let step = 1.0f32;
    let resid = |f: &[V; 4]| -> (V, V) {
        let mut rf = [0.0, 0.0, -w];
        let mut rt = [0.0; 3];
        for i in 0..4 {
            rf = add(rf, f[i]);
            rt = add(rt, mul(cross(a[i], f[i]), il));
        }
        (rf, rt)
    };
    let mut x = [[0.0f32; 3]; 4];
    let mut y = x;
    let mut t = 1.0f32;
    for _ in 0..prm.iters {
        let (rf, rt) = resid(&y);
        let (zf, zt) = precond(rf, rt);
        let mut xn = x;
        let mut restart = 0.0f32;
        for i in 0..4 {
            let g = add(zf, mul(cross(zt, a[i]), il));
            xn[i] = project(sub(y[i], mul(g, step)), e[i], mu, fmax);
            restart += dot(g, sub(xn[i], x[i]));
        }
        if restart > 0.0 {
            t = 1.0;
        }
        let tn = 0.5 * (1.0 + (1.0 + 4.0 * t * t).sqrt());
        let beta = (t - 1.0) / tn;
        for i in 0..4 {
            y[i] = add(xn[i], mul(sub(xn[i], x[i]), beta));
        }
        x = xn;
        t = tn;
    }
    let (rf, rt) = resid(&x);
    let upper = (dot(rf, rf) + dot(rt, rt)).sqrt();
    // dual direction: A⁻¹ r (the whitened residual pulled back), unit length
    let (zf, zt) = precond(rf, rt);
    let zn = (dot(zf, zf) + dot(zt, zt)).sqrt();
    let lower = if zn > 0.0 {
        let (uf, ut) = (mul(zf, 1.0 / zn), mul(zt, 1.0 / zn));
        let mut v = -w * uf[2];
        for i in 0..4 {
            let wt = add(uf, mul(cross(ut, a[i]), il));
            v -= fmax * len(cone(mul(wt, -1.0), e[i], mu));
        }
        v
    } else {
        0.0
    };
    Solve { upper, lower }
}

/// Weighted share of the centres of mass under which the pair holds (softened by `soft`);
/// 0 when either grasp has no contact (`valid` slot 12 < ½).
pub fn share(prm: &PairPhysicsParams, ci: &[f32], cj: &[f32], coms: &[f32]) -> f32 {
    if ci[contact::VALID] < 0.5 || cj[contact::VALID] < 0.5 {
        return 0.0;
    }
    let v = |r: &[f32], o: usize| -> V { [r[o], r[o + 1], r[o + 2]] };
    let p = [v(ci, contact::P0), v(ci, contact::P1), v(cj, contact::P0), v(cj, contact::P1)];
    let n = [v(ci, contact::N0), v(ci, contact::N1), v(cj, contact::N0), v(cj, contact::N1)];
    let mut s = 0.0;
    for k in 0..prm.ncom as usize {
        let c = &coms[4 * k..4 * k + 4];
        let ub = solve(&p, &n, [c[0], c[1], c[2]], prm).upper;
        let over = ub - prm.tau * prm.weight;
        if over < 0.0 {
            s += c[3];
        } else if prm.soft > 0.0 {
            s += c[3] * (-over / (prm.soft * prm.weight)).exp();
        }
    }
    s
}

/// Scores of unordered pairs: −1 where the critic's score is −1 (not a pair),
/// else the physics share combined with the critic's score by `mode`.
pub fn forward(p: &PairPhysicsParams, pairs: &[f32], contacts: &[f32], coms: &[f32], critic: &[f32], score: &mut [f32]) {
    let r = CONTACT_RECORD;
    for q in 0..p.pairs as usize {
        let c = critic[q];
        score[q] = -1.0;
        if c < 0.0 {
            continue;
        }
        let (i, j) = (pairs[2 * q] as usize, pairs[2 * q + 1] as usize);
        let s = share(p, &contacts[r * i..r * i + r], &contacts[r * j..r * j + r], coms);
        score[q] = if p.mode == mode::BOTH { s * c } else { s + 1e-3 * c };
    }
}
