//! The contact-geometry metric (issue 30): where the fingers of the
//! predicted grasps land on the learned field, against the true solid.
//!
//! For each val view the grasp heads run at every cloud point and the
//! [`N_GRASPS`] most graspable points give a predicted grasp each
//! (SPEC §3.4). Each finger closes along the baseline, from its open
//! position (`±max_width/2` at the grasp centre) towards the other finger,
//! over the whole opening. Along that closing line:
//! - the **true contact** is the first entry into the object's exact solid
//!   (`Solid::first_hit`, with its outward normal);
//! - the **field contact** is the first point where the occupancy logit
//!   crosses 0 (sampled every [`STEP`], linearly interpolated), for the global
//!   field and for the local field of the grasp's own crop; its normal is
//!   `−∇logit / |∇logit|` by central differences ([`GRAD_H`]).
//!
//! Per finger whose line meets the solid: the contact error `|t_field − t_true|`
//! (a field with no crossing on the line counts as the whole opening, 85 mm
//! with the default gripper) and the angle between the two normals (fingers
//! where both exist). A finger is **seen** when its true contact lies within
//! [`SEEN_RADIUS`] of a point of the view's observed cloud (all of it, not the
//! network's resampled input), **hidden** otherwise. The occupancy queries are
//! split by the same rule.

use std::collections::HashMap;

use glam::{Mat3, Vec3};

use crate::solid::Solid;

/// Predicted grasps per view (the most graspable cloud points).
pub const N_GRASPS: usize = 32;
/// Sampling step along a closing line (m).
pub const STEP: f32 = 0.001;
/// Central-difference step of the field normal (m).
pub const GRAD_H: f32 = 0.002;
/// A contact or query within this distance (m) of an observed point is seen.
pub const SEEN_RADIUS: f32 = 0.01;
/// The contact-error bound of the "within" share (m).
pub const WITHIN_M: f32 = 0.005;
/// The normal-error bound of the "within" share (degrees).
pub const WITHIN_DEG: f32 = 15.0;

/// Points of a cloud in a hash grid, for "is any point within r" tests.
pub struct NearSet {
    r: f32,
    cells: HashMap<(i32, i32, i32), Vec<Vec3>>,
}

impl NearSet {
    /// The points of `pts`, for tests at radius `r`.
    pub fn new(pts: &[Vec3], r: f32) -> Self {
        let mut cells: HashMap<(i32, i32, i32), Vec<Vec3>> = HashMap::new();
        for p in pts {
            cells.entry(Self::key(*p, r)).or_default().push(*p);
        }
        Self { r, cells }
    }
    fn key(p: Vec3, r: f32) -> (i32, i32, i32) {
        let c = (p / r).floor();
        (c.x as i32, c.y as i32, c.z as i32)
    }
    /// Is a point of the set within `r` of `p`?
    pub fn near(&self, p: Vec3) -> bool {
        let (x, y, z) = Self::key(p, self.r);
        let r2 = self.r * self.r;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(v) = self.cells.get(&(x + dx, y + dy, z + dz)) {
                        if v.iter().any(|q| q.distance_squared(p) <= r2) {
                            return true;
                        }
                    }
                }
            }
        }
        false
    }
}

/// The first zero crossing (inside = logit > 0) of logits sampled at
/// `t_k = k·step` along a line: the interpolated `t`, or `None`.
pub fn first_crossing(logits: &[f32], step: f32) -> Option<f32> {
    let k = logits.iter().position(|&l| l > 0.0)?;
    if k == 0 {
        return Some(0.0);
    }
    let (a, b) = (logits[k - 1], logits[k]);
    Some(step * ((k - 1) as f32 + (0.0 - a) / (b - a)))
}

/// The outward normal `−∇l/|∇l|` from the six central-difference logits
/// `[+x, −x, +y, −y, +z, −z]`; `None` where the gradient vanishes.
pub fn field_normal(six: &[f32]) -> Option<Vec3> {
    let g = Vec3::new(six[0] - six[1], six[2] - six[3], six[4] - six[5]);
    (g.length() > 1e-12).then(|| -g.normalize())
}

/// The six central-difference offsets of [`field_normal`].
pub fn grad_offsets(h: f32) -> [Vec3; 6] {
    [Vec3::X * h, -Vec3::X * h, Vec3::Y * h, -Vec3::Y * h, Vec3::Z * h, -Vec3::Z * h]
}

/// One finger of one predicted grasp, for one field.
#[derive(Clone, Copy, Debug)]
pub struct Finger {
    /// The true contact is near an observed point.
    pub seen: bool,
    /// `|t_field − t_true|` (m); the line length when the field never crosses.
    pub contact_err: f32,
    /// Angle between the field's and the true normal (degrees), where both exist.
    pub normal_err: Option<f32>,
}

/// Medians and shares of a set of fingers.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Summary {
    /// Fingers.
    pub n: usize,
    /// Median contact error (mm).
    pub contact_mm_median: f32,
    /// Share of fingers with contact error ≤ [`WITHIN_M`].
    pub within_5mm: f32,
    /// Median normal error (degrees) over the fingers with both normals.
    pub normal_deg_median: f32,
    /// Share of those within [`WITHIN_DEG`].
    pub within_15deg: f32,
    /// Share of the fingers on whose closing line the field has a surface at all
    /// (the normal figures are over these).
    pub crossing: f32,
}

impl Summary {
    /// No solid to measure against: every figure NaN.
    pub fn nan() -> Self {
        Self {
            n: 0,
            contact_mm_median: f32::NAN,
            within_5mm: f32::NAN,
            normal_deg_median: f32::NAN,
            within_15deg: f32::NAN,
            crossing: f32::NAN,
        }
    }
}

fn median(mut v: Vec<f32>) -> f32 {
    if v.is_empty() {
        return f32::NAN;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The summary of the fingers with `seen == which`.
pub fn summarize(f: &[Finger], which: bool) -> Summary {
    let sel: Vec<&Finger> = f.iter().filter(|x| x.seen == which).collect();
    let ce: Vec<f32> = sel.iter().map(|x| x.contact_err).collect();
    let ne: Vec<f32> = sel.iter().filter_map(|x| x.normal_err).collect();
    let share = |v: &[f32], lim: f32| if v.is_empty() { f32::NAN } else { v.iter().filter(|&&e| e <= lim).count() as f32 / v.len() as f32 };
    Summary {
        n: sel.len(),
        contact_mm_median: median(ce.clone()) * 1000.0,
        within_5mm: share(&ce, WITHIN_M),
        normal_deg_median: median(ne.clone()),
        within_15deg: share(&ne, WITHIN_DEG),
        crossing: if sel.is_empty() { f32::NAN } else { ne.len() as f32 / sel.len() as f32 },
    }
}

/// The fingers of grasps `(rotation [b, a, b×a], palm origin)` on one field:
/// each finger closes along the baseline from `±max_width/2` at the grasp
/// centre (`depth` along the approach) over the whole opening; the true
/// contact is the first entry into `solid`, the field's the first logit > 0.
/// `field` maps (grasp index, world point) to logits, so a per-grasp field
/// (a local crop) can serve too. Lines that never meet the solid are left out.
pub fn measure_fingers(
    grasps: &[(Mat3, Vec3)],
    depth: f32,
    max_width: f32,
    solid: &Solid,
    near: &NearSet,
    field: &dyn Fn(&[(usize, Vec3)]) -> Vec<f32>,
) -> Vec<Finger> {
    let len = max_width;
    let steps = (len / STEP).round() as usize;
    // (grasp, start, direction, true t, true normal, seen)
    let mut lines = Vec::new();
    for (k, (r, t)) in grasps.iter().enumerate() {
        let centre = *t + depth * r.y_axis;
        let b = r.x_axis;
        for (start, dir) in [(centre + 0.5 * len * b, -b), (centre - 0.5 * len * b, b)] {
            if let Some((tt, n)) = solid.first_hit(start, dir, len) {
                lines.push((k, start, dir, tt, n, near.near(start + tt * dir)));
            }
        }
    }
    if lines.is_empty() {
        return Vec::new();
    }
    let samples: Vec<(usize, Vec3)> =
        lines.iter().flat_map(|&(k, s, d, ..)| (0..=steps).map(move |j| (k, s + (j as f32 * STEP) * d))).collect();
    let logits = field(&samples);
    let hits: Vec<Option<f32>> = logits.chunks_exact(steps + 1).map(|c| first_crossing(c, STEP)).collect();
    let grad_pts: Vec<(usize, Vec3)> = lines
        .iter()
        .zip(&hits)
        .filter_map(|(&(k, s, d, ..), h)| h.map(|t| (k, s + t * d)))
        .flat_map(|(k, p)| grad_offsets(GRAD_H).into_iter().map(move |o| (k, p + o)))
        .collect();
    let grads = if grad_pts.is_empty() { Vec::new() } else { field(&grad_pts) };
    let mut gi = 0;
    lines
        .iter()
        .zip(&hits)
        .map(|(&(_, _, _, t_true, n_true, seen), h)| {
            let (contact_err, normal_err) = match h {
                Some(t) => {
                    let nf = field_normal(&grads[6 * gi..6 * gi + 6]);
                    gi += 1;
                    ((t - t_true).abs(), nf.map(|nf| angle_deg(nf, n_true)))
                }
                None => (len, None),
            };
            Finger { seen, contact_err, normal_err }
        })
        .collect()
}

/// Angle between two unit vectors (degrees).
pub fn angle_deg(a: Vec3, b: Vec3) -> f32 {
    a.dot(b).clamp(-1.0, 1.0).acos().to_degrees()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_crossing_is_interpolated_and_none_without_one() {
        assert_eq!(first_crossing(&[-1.0, -1.0, -1.0], 0.001), None);
        assert_eq!(first_crossing(&[0.5, -1.0], 0.001), Some(0.0));
        // −1 at t = 2 mm, +3 at t = 3 mm: zero at 2.25 mm
        let t = first_crossing(&[-2.0, -1.5, -1.0, 3.0, -5.0], 0.001).unwrap();
        assert!((t - 0.00225).abs() < 1e-7, "{t}");
    }

    #[test]
    fn the_field_normal_points_out_of_the_occupied_side() {
        // logit = 0.1 − x (occupied at x < 0.1): outward is +x
        let l = |p: Vec3| 0.1 - p.x;
        let p = Vec3::new(0.1, 0.3, -0.2);
        let six: Vec<f32> = grad_offsets(GRAD_H).iter().map(|o| l(p + *o)).collect();
        let n = field_normal(&six).unwrap();
        assert!(angle_deg(n, Vec3::X) < 1e-3, "{n}");
        assert_eq!(field_normal(&[1.0; 6]), None);
    }

    #[test]
    fn summaries_split_seen_from_hidden_and_count_the_shares() {
        let f = |seen, c, n| Finger { seen, contact_err: c, normal_err: n };
        let fingers = [
            f(true, 0.001, Some(5.0)),
            f(true, 0.004, Some(20.0)),
            f(true, 0.085, None),
            f(false, 0.010, Some(40.0)),
            f(false, 0.020, Some(10.0)),
        ];
        let s = summarize(&fingers, true);
        assert_eq!(s.n, 3);
        assert!((s.contact_mm_median - 4.0).abs() < 1e-4, "{s:?}");
        assert!((s.within_5mm - 2.0 / 3.0).abs() < 1e-6);
        assert!((s.normal_deg_median - 12.5).abs() < 1e-6, "even count: the mean of the middle two");
        assert!((s.within_15deg - 0.5).abs() < 1e-6);
        assert!((s.crossing - 2.0 / 3.0).abs() < 1e-6, "two of the three seen fingers have a normal");
        let h = summarize(&fingers, false);
        assert_eq!(h.n, 2);
        assert!((h.contact_mm_median - 15.0).abs() < 1e-4);
        assert_eq!(h.within_5mm, 0.0);
        assert!(summarize(&[], true).contact_mm_median.is_nan());
    }

    #[test]
    fn fingers_on_an_exact_field_have_no_error_and_an_offset_field_its_offset() {
        // a 4 cm thick slab |x| ≤ 0.02 (a cuboid primitive), grasped across its thickness from above
        let spec =
            crate::solid::PrimSpec::Cuboid { center: [0.0, 0.0, 0.2], half_extents: [0.02, 0.2, 0.2], rotation: [0.0, 0.0, 0.0, 1.0] };
        let solid = Solid::from_prims(&[spec]).unwrap();
        // b = x, a = −z (down), palm 0.13 m above the centre at z = 0.3
        let r = Mat3::from_cols(Vec3::X, -Vec3::Z, Vec3::X.cross(-Vec3::Z));
        let grasps = [(r, Vec3::new(0.0, 0.0, 0.43))];
        let near = NearSet::new(&[Vec3::new(0.02, 0.0, 0.3)], SEEN_RADIUS);
        let exact = |pts: &[(usize, Vec3)]| pts.iter().map(|(_, p)| 0.02 - p.x.abs()).collect::<Vec<f32>>();
        let f = measure_fingers(&grasps, 0.13, 0.085, &solid, &near, &exact);
        assert_eq!(f.len(), 2, "both fingers meet the slab");
        assert_eq!(f.iter().filter(|x| x.seen).count(), 1, "the +x contact is near the observed point, the −x one is not");
        for x in &f {
            assert!(x.contact_err < 2e-4, "{x:?}");
            assert!(x.normal_err.unwrap() < 0.5, "{x:?}");
        }
        // a field 3 mm too thin on each side: 3 mm contact error
        let thin = |pts: &[(usize, Vec3)]| pts.iter().map(|(_, p)| 0.017 - p.x.abs()).collect::<Vec<f32>>();
        for x in measure_fingers(&grasps, 0.13, 0.085, &solid, &near, &thin) {
            assert!((x.contact_err - 0.003).abs() < 2e-4, "{x:?}");
        }
        // no occupied field at all: the whole opening
        let empty = |pts: &[(usize, Vec3)]| vec![-1.0; pts.len()];
        assert!(measure_fingers(&grasps, 0.13, 0.085, &solid, &near, &empty)
            .iter()
            .all(|x| x.contact_err == 0.085 && x.normal_err.is_none()));
    }

    #[test]
    fn the_near_set_finds_points_within_the_radius_only() {
        let s = NearSet::new(&[Vec3::ZERO, Vec3::new(0.5, 0.5, 0.5)], 0.01);
        assert!(s.near(Vec3::new(0.009, 0.0, 0.0)));
        assert!(s.near(Vec3::new(-0.006, 0.006, 0.0)), "across a cell border");
        assert!(!s.near(Vec3::new(0.011, 0.0, 0.0)));
        assert!(s.near(Vec3::new(0.5, 0.5, 0.509)));
    }
}
