//! The engine's physics pair score (`cpu::pair_physics`, the CPU twin of
//! `shaders/pair_physics.wgsl`) against the dataset's Clarabel force test, on
//! the dataset's own contacts and normals of generated objects.
use glam::DVec3;
use partialbigrasp::geometry::gripper::GripperConfig;
use partialbigrasp::kernels::pair_physics::{solve, PairPhysicsParams};
use partialbigrasp::model::config::PhysicsConfig;
use partialbigrasp_data::force::{force_test, Contact, ForceConfig};
use partialbigrasp_data::grasps::{sample_grasps, sample_pairs, GraspConfig};
use partialbigrasp_data::objects::build;
use partialbigrasp_data::rng::Rng;
use partialbigrasp_data::solid::Solid;

struct Case {
    p: [[f32; 3]; 4],
    n: [[f32; 3]; 4],
    com: [f32; 3],
    label: bool,
}

fn cases() -> Vec<Case> {
    let (gripper, gcfg, fcfg) = (GripperConfig::default(), GraspConfig::default(), ForceConfig::default());
    let mut out = Vec::new();
    for (k, cat) in ["box", "crate", "tray", "stool", "chair", "table", "monitor", "toolbox", "basket"].iter().enumerate() {
        let mut rng = Rng::new(77, k as u64);
        let solid = Solid::from_prims(&build(cat, &mut rng).unwrap()).unwrap();
        let (_, com) = solid.volume_and_centroid(&mut rng, 20000);
        let grasps = sample_grasps(&solid, &gripper, &gcfg, &mut rng);
        let pairs = sample_pairs(&grasps, &gripper, &gcfg, &mut rng);
        for [i, j] in pairs {
            let (a, b) = (&grasps[i], &grasps[j]);
            let c = |g: &partialbigrasp_data::grasps::Grasp, e: usize| Contact { p: g.contacts[e].as_dvec3(), n: g.normals[e].as_dvec3() };
            let cs = [c(a, 0), c(a, 1), c(b, 0), c(b, 1)];
            let label = force_test(&cs, DVec3::from(com.as_dvec3()), 6.0, &fcfg).pass;
            out.push(Case { p: cs.map(|c| c.p.as_vec3().to_array()), n: cs.map(|c| c.n.as_vec3().to_array()), com: com.to_array(), label });
        }
    }
    out
}

/// The pass threshold on the residual (relative to the weight) whose decision is
/// compared with Clarabel's. The shipped ranking (`PhysicsConfig`) may use a
/// soft score instead; the solver and its iterations are the same.
const PASS_TAU: f32 = 1e-2;

fn params(iters: u32, tau: f32) -> PairPhysicsParams {
    PairPhysicsParams { iters, mu: 0.4, fmax: 60.0, weight: 6.0 * 9.81, tau, ..Default::default() }
}

/// Agreement on both classes (positives, negatives) and the counts.
fn agreement(cases: &[Case], prm: &PairPhysicsParams) -> (f64, f64, usize, usize) {
    let (mut tp, mut pos, mut tn, mut neg) = (0, 0, 0, 0);
    for c in cases {
        let s = solve(&c.p, &c.n, c.com, prm);
        let pass = s.upper < prm.tau * prm.weight;
        if c.label {
            pos += 1;
            tp += pass as usize;
        } else {
            neg += 1;
            tn += (!pass) as usize;
        }
    }
    (tp as f64 / pos.max(1) as f64, tn as f64 / neg.max(1) as f64, pos, neg)
}

#[test]
fn physics_score_agrees_with_clarabel_on_both_classes() {
    let cases = cases();
    let d = PhysicsConfig::default();
    if std::env::var("PHYS_TUNE").is_ok() {
        for iters in [32u32, 48, 64, 100] {
            for tau in [3e-3f32, 1e-2, 2e-2] {
                let (a, b, p, n) = agreement(&cases, &params(iters, tau));
                println!("iters {iters:4} tau {tau:.0e}: positives {:.4} ({p}) negatives {:.4} ({n})", a, b);
            }
        }
    }
    let (a, b, p, n) = agreement(&cases, &params(d.iters, PASS_TAU));
    println!("iters {} (the default), tau {PASS_TAU}: positives {a:.4} of {p}, negatives {b:.4} of {n}", d.iters);
    assert!(p >= 200 && n >= 2000, "too few cases: {p} positive, {n} negative");
    assert!(a >= 0.97 && b >= 0.97, "agreement {a:.4} on positives, {b:.4} on negatives");
}

#[test]
fn the_dual_bound_never_exceeds_the_primal_residual() {
    let cases = cases();
    let d = PhysicsConfig::default();
    let prm = params(d.iters, PASS_TAU);
    let mut certified = 0;
    for c in cases.iter().take(3000) {
        let s = solve(&c.p, &c.n, c.com, &prm);
        assert!(s.lower <= s.upper * (1.0 + 1e-3) + 1e-3, "lower {} > upper {}", s.lower, s.upper);
        if s.lower > 0.0 {
            certified += 1;
            assert!(!c.label, "a Clarabel-feasible pair was certified infeasible (lower bound {})", s.lower);
        }
    }
    assert!(certified > 100, "only {certified} pairs certified infeasible");
}
