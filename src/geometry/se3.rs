//! SE(3) and SO(3) exponential / logarithm and grasp-pose helpers (f32, glam).
//!
//! Conventions (SPEC §1, §5):
//! - a twist is `ξ = [ρ; φ]`, translation first, `exp(ξ) = [[exp(φ^), V ρ], [0, 1]]`
//!   with the full left Jacobian `V`;
//! - a grasp pose is `R = [b, a, b×a]` (columns: baseline, approach, their
//!   cross product), origin at the palm, grasp centre at `t + d·a`.

use glam::{Mat3, Mat4, Vec3, Vec4};

/// Below this rotation angle (radians) the Taylor expansions are used.
const SMALL_ANGLE: f32 = 1e-4;

/// Skew-symmetric matrix `[v]×` with `[v]× w = v × w`.
pub fn skew(v: Vec3) -> Mat3 {
    Mat3::from_cols(Vec3::new(0.0, v.z, -v.y), Vec3::new(-v.z, 0.0, v.x), Vec3::new(v.y, -v.x, 0.0))
}

/// SO(3) exponential: rotation of angle `|φ|` about `φ/|φ|` (Rodrigues).
pub fn so3_exp(phi: Vec3) -> Mat3 {
    let theta2 = phi.length_squared();
    let theta = theta2.sqrt();
    let k = skew(phi);
    let (a, b) =
        if theta < SMALL_ANGLE { (1.0 - theta2 / 6.0, 0.5 - theta2 / 24.0) } else { (theta.sin() / theta, (1.0 - theta.cos()) / theta2) };
    Mat3::IDENTITY + k * a + k * k * b
}

/// SO(3) logarithm: the rotation vector `φ` with `so3_exp(φ) = r`, `|φ| ≤ π`.
///
/// `r` must be a rotation matrix (orthonormal, det +1).
pub fn so3_log(r: Mat3) -> Vec3 {
    let tr = r.x_axis.x + r.y_axis.y + r.z_axis.z;
    let cos = ((tr - 1.0) * 0.5).clamp(-1.0, 1.0);
    let theta = cos.acos();
    // vee(R - R^T) = 2 sin(theta) * axis
    let w = Vec3::new(r.y_axis.z - r.z_axis.y, r.z_axis.x - r.x_axis.z, r.x_axis.y - r.y_axis.x);
    if theta < SMALL_ANGLE {
        return w * (0.5 + theta * theta / 12.0);
    }
    if std::f32::consts::PI - theta < 1e-3 {
        // Near π: axis from the largest diagonal of (R + I)/2 = a a^T.
        let m = (r + Mat3::IDENTITY) * 0.5;
        let d = Vec3::new(m.x_axis.x, m.y_axis.y, m.z_axis.z);
        let col = if d.x >= d.y && d.x >= d.z {
            m.x_axis
        } else if d.y >= d.z {
            m.y_axis
        } else {
            m.z_axis
        };
        let mut axis = col.normalize_or_zero();
        // Fix the sign with the (small) antisymmetric part when it is informative.
        if axis.dot(w) < 0.0 {
            axis = -axis;
        }
        return axis * theta;
    }
    w * (theta / (2.0 * theta.sin()))
}

/// Left Jacobian `V` of SO(3), so that `exp([ρ; φ])` has translation `V ρ`.
pub fn so3_left_jacobian(phi: Vec3) -> Mat3 {
    let theta2 = phi.length_squared();
    let theta = theta2.sqrt();
    let k = skew(phi);
    let (b, c) = if theta < SMALL_ANGLE {
        (0.5 - theta2 / 24.0, 1.0 / 6.0 - theta2 / 120.0)
    } else {
        ((1.0 - theta.cos()) / theta2, (theta - theta.sin()) / (theta2 * theta))
    };
    Mat3::IDENTITY + k * b + k * k * c
}

/// SE(3) exponential of the twist `xi = [ρx, ρy, ρz, φx, φy, φz]`.
pub fn se3_exp(xi: [f32; 6]) -> Mat4 {
    let rho = Vec3::new(xi[0], xi[1], xi[2]);
    let phi = Vec3::new(xi[3], xi[4], xi[5]);
    let r = so3_exp(phi);
    let t = so3_left_jacobian(phi) * rho;
    from_rt(r, t)
}

/// SE(3) logarithm: the twist `[ρ; φ]` with `se3_exp(ξ) = m` (rigid `m` only).
pub fn se3_log(m: Mat4) -> [f32; 6] {
    let (r, t) = to_rt(m);
    let phi = so3_log(r);
    let rho = so3_left_jacobian(phi).inverse() * t;
    [rho.x, rho.y, rho.z, phi.x, phi.y, phi.z]
}

/// Rigid transform from a rotation and a translation.
pub fn from_rt(r: Mat3, t: Vec3) -> Mat4 {
    Mat4::from_cols(r.x_axis.extend(0.0), r.y_axis.extend(0.0), r.z_axis.extend(0.0), Vec4::new(t.x, t.y, t.z, 1.0))
}

/// Rotation and translation of a rigid transform.
pub fn to_rt(m: Mat4) -> (Mat3, Vec3) {
    (Mat3::from_mat4(m), m.w_axis.truncate())
}

/// Inverse of a rigid transform (`[Rᵀ, −Rᵀt]`), exact for rotations.
pub fn rigid_inverse(m: Mat4) -> Mat4 {
    let (r, t) = to_rt(m);
    let rt = r.transpose();
    from_rt(rt, -(rt * t))
}

/// Row-major 4×4 array of a transform (the file layout, SPEC preamble).
pub fn to_row_major(m: Mat4) -> [[f32; 4]; 4] {
    m.transpose().to_cols_array_2d()
}

/// Transform from a row-major 4×4 array.
pub fn from_row_major(rows: [[f32; 4]; 4]) -> Mat4 {
    Mat4::from_cols_array_2d(&rows).transpose()
}

/// Rotation `R = [b, a, b×a]` of the SPEC §1 gripper frame.
///
/// `b` (baseline) is normalised, `a` (approach) is orthogonalised against it
/// (Gram–Schmidt, as the grasp heads do). Returns `None` when either is
/// degenerate or they are parallel.
pub fn grasp_rotation(b: Vec3, a: Vec3) -> Option<Mat3> {
    let b = b.try_normalize()?;
    let a = (a - a.dot(b) * b).try_normalize()?;
    Some(Mat3::from_cols(b, a, b.cross(a)))
}

/// SPEC §1 gripper pose from a contact `c` (world), baseline `b`, approach `a`,
/// offset `o` (signed distance of `c` from the centre line along `b`, metres)
/// and gripper depth `d`: `R = [b, a, b×a]`, `t = c − o·b − d·a`.
pub fn grasp_pose(c: Vec3, b: Vec3, a: Vec3, o: f32, d: f32) -> Option<Mat4> {
    let r = grasp_rotation(b, a)?;
    let t = c - o * r.x_axis - d * r.y_axis;
    Some(from_rt(r, t))
}

/// Grasp centre `t + d·a` of a gripper pose (world frame).
pub fn grasp_centre(pose: Mat4, d: f32) -> Vec3 {
    pose.w_axis.truncate() + d * pose.y_axis.truncate()
}

/// Body-frame perturbation `G · exp(ξ)` (SPEC §5).
pub fn perturb(pose: Mat4, xi: [f32; 6]) -> Mat4 {
    pose * se3_exp(xi)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Mat4, b: Mat4, tol: f32) -> bool {
        a.to_cols_array().iter().zip(b.to_cols_array().iter()).all(|(x, y)| (x - y).abs() < tol)
    }

    #[test]
    fn exp_log_roundtrip() {
        let cases = [
            [0.1, -0.2, 0.3, 0.4, -0.5, 0.6],
            [0.0, 0.0, 0.0, 1e-6, 0.0, 0.0],
            [1.0, 2.0, 3.0, 0.0, 3.1, 0.0],
            [0.3, 0.0, -0.1, -1.2, 0.2, 0.9],
        ];
        for xi in cases {
            let m = se3_exp(xi);
            let back = se3_log(m);
            for k in 0..6 {
                assert!((xi[k] - back[k]).abs() < 2e-3, "{xi:?} -> {back:?}");
            }
            assert!((Mat3::from_mat4(m).determinant() - 1.0).abs() < 1e-5);
        }
    }

    #[test]
    fn pure_translation_and_rotation() {
        let m = se3_exp([1.0, 2.0, 3.0, 0.0, 0.0, 0.0]);
        assert!(close(m, Mat4::from_translation(Vec3::new(1.0, 2.0, 3.0)), 1e-6));
        let r = so3_exp(Vec3::new(0.0, 0.0, std::f32::consts::FRAC_PI_2));
        assert!((r * Vec3::X - Vec3::Y).length() < 1e-6);
    }

    #[test]
    fn grasp_frame_is_right_handed_and_hits_contact() {
        let c = Vec3::new(0.5, 0.1, 0.2);
        let b = Vec3::new(1.0, 0.0, 0.0);
        let a = Vec3::new(0.0, 0.0, -1.0);
        let g = grasp_pose(c, b, a, -0.02, 0.13).unwrap();
        let r = Mat3::from_mat4(g);
        assert!((r.determinant() - 1.0).abs() < 1e-6);
        // contact = centre + o*b
        let centre = grasp_centre(g, 0.13);
        assert!((centre + -0.02 * b - c).length() < 1e-6);
        assert!(close(rigid_inverse(g) * g, Mat4::IDENTITY, 1e-6));
        let rows = to_row_major(g);
        assert_eq!(rows[0][3], g.w_axis.x);
        assert!(close(from_row_major(rows), g, 1e-7));
    }
}
