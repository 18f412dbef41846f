//! Scoring predicted pairs on the true object (SPEC §9, paper Appendix C):
//! FC (close each gripper on the exact solid, DG16M's force test on the four
//! contacts), PC (either gripper body at full opening intersects the object)
//! and coverage (graspable surface points inside the closing regions of the
//! FC-valid pairs).

use crate::data::Object;
use glam::{DVec3, Mat4, Vec3};
use partialbigrasp::geometry::gripper::GripperConfig;
use partialbigrasp_data::force::{force_test, Contact};
use partialbigrasp_data::grasps::{close_on, gripper_collides, swept_boxes};
use serde::{Deserialize, Serialize};

/// Outcome of one pair on the true object.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct PairScore {
    /// Both grippers found two contacts within the opening.
    pub closed: bool,
    /// Passes the force test on the closed contacts.
    pub fc: bool,
    /// Force-test residual (∞ / 1e30 when not closed).
    pub residual: f64,
    /// Either gripper body (open at `max_width`) intersects the object.
    pub pc: bool,
}

/// Closes both grippers and runs the force test; checks collisions.
pub fn score_pair(obj: &Object, a: Mat4, b: Mat4) -> PairScore {
    let boxes = swept_boxes(&obj.gripper, 0.0);
    let pc = gripper_collides(&obj.solid, &boxes, a, false) || gripper_collides(&obj.solid, &boxes, b, false);
    let (Some((pa, na)), Some((pb, nb))) = (close_on(&obj.solid, a, &obj.gripper), close_on(&obj.solid, b, &obj.gripper)) else {
        return PairScore { closed: false, fc: false, residual: 1e30, pc };
    };
    let c = |p: Vec3, n: Vec3| Contact { p: p.as_dvec3(), n: n.as_dvec3() };
    let contacts = [c(pa[0], na[0]), c(pa[1], na[1]), c(pb[0], nb[0]), c(pb[1], nb[1])];
    let r = force_test(&contacts, DVec3::from(obj.com.as_dvec3()), obj.mass as f64, &obj.force);
    PairScore { closed: true, fc: r.pass, residual: r.residual.min(1e30), pc }
}

/// True when `p` (world) lies in the closing region of a gripper at `pose`:
/// between the open finger pads (`|x| ≤ max_width/2`), along the fingers
/// (`y ∈ [finger_base, finger_tip]`), within the finger width (`|z| ≤ w/2`).
pub fn in_closing_region(g: &GripperConfig, inv_pose: Mat4, p: Vec3) -> bool {
    let l = inv_pose.transform_point3(p);
    l.x.abs() <= 0.5 * g.max_width && l.y >= g.finger_base() && l.y <= g.finger_tip() && l.z.abs() <= 0.5 * g.finger_width
}

/// Coverage of one scene: positive surface points enclosed by the closing
/// regions of the given (FC-valid) pairs, and the number of positive points.
pub fn coverage(obj: &Object, fc_pairs: &[(Mat4, Mat4)]) -> (usize, usize) {
    let inv: Vec<Mat4> = fc_pairs.iter().flat_map(|(a, b)| [a.inverse(), b.inverse()]).collect();
    let mut enclosed = 0;
    let mut total = 0;
    for (p, &pos) in obj.surface.iter().zip(&obj.positive) {
        if !pos {
            continue;
        }
        total += 1;
        if inv.iter().any(|m| in_closing_region(&obj.gripper, *m, *p)) {
            enclosed += 1;
        }
    }
    (enclosed, total)
}
