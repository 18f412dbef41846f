//! GS%: a physics trial per pair in rapier3d (single-threaded, deterministic).
//!
//! The object is a dynamic body made of its primitives (or a convex
//! decomposition of its mesh) with the dataset's mass and centre of mass
//! (inertia of a solid box of its AABB), resting on a floor at `z = 0`. Each
//! grasp of the pair is a floating gripper: a kinematic palm + stem at the
//! predicted pose and two dynamic fingers on prismatic joints, each pushed
//! towards the other by a constant `finger_force` (60 N, the force test's
//! per-contact bound; a velocity motor with a force limit let the fingers
//! pass through thin walls in rapier 0.36), damped so they close gently;
//! 1 kg fingers and 120 Hz contact springs keep the pads on the surface
//! (rapier's contact springs scale with mass: 0.1 kg fingers at the default
//! 30 Hz sank centimetres into the object under 60 N). Friction μ everywhere (0.4, the force test's),
//! gravity 9.81. Trial: close for `close_time`, lift both palms `lift` (0.2 m)
//! along +z over `lift_time` (smooth-step profile), hold `hold_time` (2 s).
//! Success when the object's centre of mass ends at least `success_rise`
//! (half the lift) above where it started, i.e. it rose with the grippers
//! and is still held after the hold, and it turned by at most `max_tilt_deg`
//! (20°) — an object that swings down about the contacts is not held stably.
//! Coulomb friction per contact point (rapier's `FrictionModel::Coulomb`).
//! The grippers do not touch the floor.

use glam::{Mat4, Quat, Vec3};
use partialbigrasp::geometry::gripper::{mat4_to_pose, GripperConfig};
use partialbigrasp_data::solid::PrimSpec;
use rapier3d::prelude::*;
use serde::{Deserialize, Serialize};

/// Trial parameters.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default)]
pub struct SimConfig {
    /// Time step (s).
    pub dt: f32,
    /// Solver iterations per step.
    pub solver_iterations: usize,
    /// Closing phase (s).
    pub close_time: f32,
    /// Lifting phase (s).
    pub lift_time: f32,
    /// Holding phase (s).
    pub hold_time: f32,
    /// Lift height (m).
    pub lift: f32,
    /// Motor force limit per finger (N).
    pub finger_force: f32,
    /// Linear damping of the fingers (1/s), so they close gently.
    pub finger_damping: f32,
    /// Mass of each finger (kg).
    pub finger_mass: f32,
    /// Natural frequency of the contact springs (Hz).
    pub contact_hz: f32,
    /// Required rise of the object's centre of mass at the end (m).
    pub success_rise: f32,
    /// Largest rotation of the object over the trial for a success (degrees):
    /// an object that swings or twists in the fingers is not held stably.
    pub max_tilt_deg: f32,
    /// Gravity (m/s²).
    pub gravity: f32,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            dt: 1.0 / 240.0,
            solver_iterations: 8,
            close_time: 0.5,
            lift_time: 1.0,
            hold_time: 2.0,
            lift: 0.2,
            finger_force: 60.0,
            finger_damping: 20.0,
            finger_mass: 1.0,
            contact_hz: 120.0,
            success_rise: 0.1,
            max_tilt_deg: 20.0,
            gravity: 9.81,
        }
    }
}

/// The object as the simulator needs it.
#[derive(Clone)]
pub struct SimObject {
    /// Convex pieces (world frame).
    pub shapes: Vec<(Pose, SharedShape)>,
    /// Centre of mass (world).
    pub com: Vec3,
    /// Mass (kg).
    pub mass: f32,
    /// Friction coefficient.
    pub friction: f32,
    /// AABB (for the inertia estimate).
    pub aabb: (Vec3, Vec3),
}

impl SimObject {
    /// From the object's primitives.
    pub fn from_prims(prims: &[PrimSpec], com: Vec3, mass: f32, friction: f32) -> Self {
        let mut shapes = Vec::new();
        let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
        for p in prims {
            let (pose, shape) = match *p {
                PrimSpec::Cuboid { center, half_extents, rotation } => (
                    Pose::from_parts(center.into(), Quat::from_array(rotation).normalize()),
                    SharedShape::cuboid(half_extents[0], half_extents[1], half_extents[2]),
                ),
                PrimSpec::Cylinder { center, axis, radius, half_height } => (
                    Pose::from_parts(center.into(), Quat::from_rotation_arc(Vec3::Y, Vec3::from(axis).normalize())),
                    SharedShape::cylinder(half_height, radius),
                ),
                PrimSpec::Capsule { a, b, radius } => (Pose::IDENTITY, SharedShape::capsule(a.into(), b.into(), radius)),
            };
            let bb = shape.compute_aabb(&pose);
            lo = lo.min(bb.mins);
            hi = hi.max(bb.maxs);
            shapes.push((pose, shape));
        }
        Self { shapes, com, mass, friction, aabb: (lo, hi) }
    }

    /// From a closed triangle mesh (convex decomposition).
    pub fn from_mesh(verts: &[Vec3], tris: &[[u32; 3]], com: Vec3, mass: f32, friction: f32) -> Self {
        let shape = SharedShape::convex_decomposition(verts, tris);
        let bb = shape.compute_aabb(&Pose::IDENTITY);
        Self { shapes: vec![(Pose::IDENTITY, shape)], com, mass, friction, aabb: (bb.mins, bb.maxs) }
    }
}

/// Outcome of one trial.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct SimResult {
    /// Lifted and still held.
    pub success: bool,
    /// Rise of the centre of mass at the end (m).
    pub rise: f32,
    /// Rotation of the object over the trial (degrees).
    pub tilt: f32,
}

const OBJ: Group = Group::GROUP_1;
const FLOOR: Group = Group::GROUP_2;
const GRIP: Group = Group::GROUP_3;

fn smoothstep(x: f32) -> f32 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// Runs one trial with grippers at `poses` (SPEC §1 frame, world).
pub fn simulate(obj: &SimObject, gripper: &GripperConfig, poses: &[Mat4], cfg: &SimConfig) -> SimResult {
    let mut w = PhysicsWorld::new();
    w.gravity = Vec3::new(0.0, 0.0, -cfg.gravity);
    w.integration_parameters.dt = cfg.dt;
    w.integration_parameters.num_solver_iterations = cfg.solver_iterations;
    w.integration_parameters.friction_model = FrictionModel::Coulomb;
    // rapier's contacts are springs scaled by the bodies' masses: with light
    // fingers and the default 30 Hz a 60 N squeeze sinks them centimetres
    // into the object (through thin walls); 1 kg fingers at 120 Hz sink < 0.2 mm
    w.integration_parameters.contact_softness.natural_frequency = cfg.contact_hz;

    // floor
    let floor = ColliderBuilder::cuboid(20.0, 20.0, 0.5)
        .translation(Vec3::new(0.0, 0.0, -0.5))
        .friction(obj.friction)
        .collision_groups(InteractionGroups::new(FLOOR, OBJ, InteractionTestMode::And));
    w.insert(RigidBodyBuilder::fixed(), floor);

    // object: colliders carry no mass; the body gets the dataset's mass and com
    let ext = obj.aabb.1 - obj.aabb.0;
    let m = obj.mass;
    let inertia = Vec3::new(
        m / 12.0 * (ext.y * ext.y + ext.z * ext.z),
        m / 12.0 * (ext.x * ext.x + ext.z * ext.z),
        m / 12.0 * (ext.x * ext.x + ext.y * ext.y),
    )
    .max(Vec3::splat(1e-4));
    let body = RigidBodyBuilder::dynamic().additional_mass_properties(MassProperties::new(obj.com, m, inertia)).can_sleep(false);
    let ob = w.insert_body(body);
    for (pose, shape) in &obj.shapes {
        let c = ColliderBuilder::new(shape.clone())
            .position(*pose)
            .density(0.0)
            .friction(obj.friction)
            .collision_groups(InteractionGroups::new(OBJ, Group::ALL, InteractionTestMode::And));
        w.insert_collider(c, Some(ob));
    }

    // grippers
    let boxes = gripper.collision_boxes(gripper.max_width);
    let groups = InteractionGroups::new(GRIP, OBJ | GRIP, InteractionTestMode::And);
    let mut palms = Vec::new();
    for &pose in poses {
        let gp = mat4_to_pose(pose);
        let palm = w.insert_body(RigidBodyBuilder::kinematic_position_based().pose(gp));
        for (bp, c) in &boxes[2..] {
            let col = ColliderBuilder::cuboid(c.half_extents.x, c.half_extents.y, c.half_extents.z)
                .position(*bp)
                .friction(obj.friction)
                .collision_groups(groups);
            w.insert_collider(col, Some(palm));
        }
        let limit = 0.5 * gripper.max_width - 0.001;
        for (k, s) in [(0usize, 1.0f32), (1, -1.0)] {
            // finger k sits at x = ∓(max/2 + t/2) and closes towards x = 0
            let (bp, c) = &boxes[k];
            let fpose = gp * *bp;
            // closing force: constant `finger_force` along the baseline, towards the centre
            let push = gp.rotation * Vec3::X * (s * cfg.finger_force);
            let finger = w.insert_body(
                RigidBodyBuilder::dynamic().pose(fpose).gravity_scale(0.0).linear_damping(cfg.finger_damping).can_sleep(false),
            );
            w.bodies[finger].add_force(push, true);
            let vol = 8.0 * c.half_extents.x * c.half_extents.y * c.half_extents.z;
            let col = ColliderBuilder::cuboid(c.half_extents.x, c.half_extents.y, c.half_extents.z)
                .density(cfg.finger_mass / vol)
                .friction(obj.friction)
                .collision_groups(groups);
            w.insert_collider(col, Some(finger));
            let lim = if s > 0.0 { [0.0, limit] } else { [-limit, 0.0] };
            let joint = PrismaticJointBuilder::new(Vec3::X)
                .local_anchor1(bp.translation)
                .local_anchor2(Vec3::ZERO)
                .limits(lim)
                .contacts_enabled(false);
            w.insert_impulse_joint(palm, finger, joint);
        }
        palms.push((palm, gp));
    }

    // the body starts at the identity, so its centre of mass is `obj.com`
    // (the body's own world com is only updated inside a step)
    let z0 = obj.com.z;
    let steps = |t: f32| (t / cfg.dt).round() as usize;
    let (n_close, n_lift, n_hold) = (steps(cfg.close_time), steps(cfg.lift_time), steps(cfg.hold_time));
    for i in 0..(n_close + n_lift + n_hold) {
        if i >= n_close {
            let u = smoothstep((i + 1 - n_close) as f32 / n_lift as f32);
            for (palm, gp) in &palms {
                let mut p = *gp;
                p.translation += Vec3::Z * (cfg.lift * u);
                w.bodies[*palm].set_next_kinematic_position(p);
            }
        }
        w.step();
    }
    let c = w.bodies[ob].position().transform_point(obj.com);
    let rise = if c.is_finite() { c.z - z0 } else { f32::NEG_INFINITY };
    let q = w.bodies[ob].rotation();
    let tilt = if q.is_finite() { 2.0 * q.w.abs().min(1.0).acos().to_degrees() } else { 180.0 };
    SimResult { success: rise >= cfg.success_rise && tilt <= cfg.max_tilt_deg, rise, tilt }
}
