//! Host-side geometry of the triplane (SPEC §2) and of grasp poses (SPEC §1):
//! plane coordinates, splat cells, bilinear taps, crop frames. These produce
//! index and weight data; the differentiable part lives in the `model` module.

use glam::{Mat3, Vec3};

/// `1 + padding + 1e-5`, padding 0.1 (SPEC §2).
pub const PLANE_PAD: f32 = 1.0 + 0.1 + 1e-5;

/// Plane coordinate of a normalized coordinate: `w = c/(1.1+1e-5) + 0.5`, clamped.
pub fn plane_w(c: f32) -> f32 {
    let w = c / PLANE_PAD + 0.5;
    if w >= 1.0 {
        1.0 - 1e-5
    } else if w < 0.0 {
        0.0
    } else {
        w
    }
}

/// `(u, v)` of a normalized point on plane `pl` (0 = xz, 1 = xy, 2 = yz).
pub fn plane_uv(p: [f32; 3], pl: usize) -> (f32, f32) {
    let (a, b) = match pl {
        0 => (p[0], p[2]),
        1 => (p[0], p[1]),
        _ => (p[1], p[2]),
    };
    (plane_w(a), plane_w(b))
}

/// Splat cell `floor(u·R) + R·floor(v·R)` of a normalized point on plane `pl`.
pub fn cell(p: [f32; 3], pl: usize, r: usize) -> usize {
    let (u, v) = plane_uv(p, pl);
    let cu = ((u * r as f32).floor() as usize).min(r - 1);
    let cv = ((v * r as f32).floor() as usize).min(r - 1);
    cu + r * cv
}

/// Bilinear taps (align corners, border clamp) on an `R×R` plane: 4 cell
/// indices `y·R + x` and weights.
pub fn taps(u: f32, v: f32, r: usize) -> ([usize; 4], [f32; 4]) {
    let s = (r - 1) as f32;
    let (x, y) = (u * s, v * s);
    let x0 = x.floor().clamp(0.0, s);
    let y0 = y.floor().clamp(0.0, s);
    let (fx, fy) = (x - x0, y - y0);
    let (x0, y0) = (x0 as usize, y0 as usize);
    let (x1, y1) = ((x0 + 1).min(r - 1), (y0 + 1).min(r - 1));
    ([y0 * r + x0, y0 * r + x1, y1 * r + x0, y1 * r + x1], [(1.0 - fx) * (1.0 - fy), fx * (1.0 - fy), (1.0 - fx) * fy, fx * fy])
}

/// Inverse of the plane mapping at a local cell centre (SPEC §3.6): the
/// normalized point of cell `(i = u column, j = v row)` of plane `pl`, with
/// the missing coordinate 0.
pub fn cell_centre(pl: usize, i: usize, j: usize, r: usize) -> [f32; 3] {
    let cu = ((i as f32 + 0.5) / r as f32 - 0.5) * PLANE_PAD;
    let cv = ((j as f32 + 0.5) / r as f32 - 0.5) * PLANE_PAD;
    match pl {
        0 => [cu, 0.0, cv],
        1 => [cu, cv, 0.0],
        _ => [0.0, cu, cv],
    }
}

/// A rigid pose (R columns = [b, a, b×a], t = palm origin), world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Rotation.
    pub r: Mat3,
    /// Translation.
    pub t: Vec3,
}

impl Pose {
    /// From a row-major 4×4 matrix.
    pub fn from_row_major(m: &[f32]) -> Self {
        let r = Mat3::from_cols(Vec3::new(m[0], m[4], m[8]), Vec3::new(m[1], m[5], m[9]), Vec3::new(m[2], m[6], m[10]));
        Self { r, t: Vec3::new(m[3], m[7], m[11]) }
    }
    /// To a row-major 4×4 matrix.
    pub fn to_row_major(&self) -> [f32; 16] {
        let (c0, c1, c2) = (self.r.x_axis, self.r.y_axis, self.r.z_axis);
        [c0.x, c1.x, c2.x, self.t.x, c0.y, c1.y, c2.y, self.t.y, c0.z, c1.z, c2.z, self.t.z, 0.0, 0.0, 0.0, 1.0]
    }
    /// A point of the gripper frame in the world.
    pub fn apply(&self, p: Vec3) -> Vec3 {
        self.r * p + self.t
    }
    /// The same parallel-jaw grasp with the jaws swapped: `R·diag(−1, 1, −1)`
    /// (b → −b, b×a → −b×a), same palm origin.
    pub fn jaw_flipped(&self) -> Self {
        Self { r: Mat3::from_cols(-self.r.x_axis, self.r.y_axis, -self.r.z_axis), t: self.t }
    }
    /// Crop centre `t + d_crop·a` (SPEC §1).
    pub fn crop_centre(&self, d_crop: f32) -> Vec3 {
        self.t + d_crop * self.r.y_axis
    }
}

/// A stage-1 augmentation of the world: `p ↦ m·p + t` with `m` orthogonal, a
/// yaw about gravity, optionally after a mirror (`det m = −1`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aug {
    /// Linear part (orthogonal).
    pub m: Mat3,
    /// Translation.
    pub t: Vec3,
}

impl Aug {
    /// No augmentation.
    pub const IDENTITY: Self = Self { m: Mat3::IDENTITY, t: Vec3::ZERO };
    /// Mirror `x → −x` through `c` (when `mirror`), then a yaw by `angle`
    /// about the vertical through `c`. Both keep gravity (−z), so occupancy,
    /// graspability and the force-closure labels are unchanged: the mirror
    /// image of a force-closed grasp set is force-closed (the wrench test is
    /// invariant under a reflection that fixes gravity).
    pub fn yaw_mirror_about(c: Vec3, angle: f32, mirror: bool) -> Self {
        let f = if mirror { Mat3::from_diagonal(Vec3::new(-1.0, 1.0, 1.0)) } else { Mat3::IDENTITY };
        let m = Mat3::from_rotation_z(angle) * f;
        Self { m, t: c - m * c }
    }
    /// A point moved.
    pub fn apply(&self, p: Vec3) -> Vec3 {
        self.m * p + self.t
    }
    /// A parallel-jaw grasp moved. Under a mirror `m·R = [m b, m a, m(b×a)]` is
    /// left-handed (`m b × m a = −m(b×a)`), so the baseline is reversed after
    /// it: `R' = m·R·diag(−1, 1, 1)`, a rotation. The gripper is symmetric
    /// under `b → −b`, so `R'` at the moved palm origin is the mirror image of
    /// the gripper's body, fingers and closing region.
    pub fn grasp(&self, g: &Pose) -> Pose {
        let r = self.m * g.r;
        let r = if self.m.determinant() < 0.0 { Mat3::from_cols(-r.x_axis, r.y_axis, r.z_axis) } else { r };
        Pose { r, t: self.m * g.t + self.t }
    }
}

/// The pose of SPEC §3.4 from raw head outputs: `b = norm(b^)`,
/// `a = norm(a^ − (a^·b)b)`, `R = [b, a, b×a]`, `t = c − o·b − d·a`.
pub fn pose_from_heads(c: Vec3, a_raw: Vec3, b_raw: Vec3, o: f32, depth: f32) -> Pose {
    let b = b_raw / b_raw.length().max(1e-12);
    let a0 = a_raw - a_raw.dot(b) * b;
    let a = a0 / a0.length().max(1e-12);
    Pose { r: Mat3::from_cols(b, a, b.cross(a)), t: c - o * b - depth * a }
}

/// Midpoint of the axis-aligned bounding box.
pub fn aabb_center(pts: &[Vec3]) -> Vec3 {
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for p in pts {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    if pts.is_empty() {
        Vec3::ZERO
    } else {
        0.5 * (lo + hi)
    }
}

/// Local normalized coordinates `Rᵀ(p − c_crop)/crop_size` of the points of
/// `cloud` inside the crop cube of grasp `g` (SPEC §3.6), in cloud order.
pub fn crop_points(cloud: &[Vec3], g: &Pose, d_crop: f32, crop_size: f32) -> Vec<Vec3> {
    let c = g.crop_centre(d_crop);
    let rt = g.r.transpose();
    let h = 0.5 * crop_size;
    cloud.iter().map(|p| rt * (*p - c)).filter(|q| q.abs().max_element() <= h).map(|q| q / crop_size).collect()
}
