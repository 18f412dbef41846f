//! Pinhole depth camera: intrinsics, camera-to-world extrinsics, back-projection.
//!
//! Camera frame is OpenCV's: x right, y down, z forward (optical axis).
//! A pixel `(u, v)` (column, row; centre of pixel `(i, j)` is `(i + 0.5, j + 0.5)`)
//! at depth `z` is `p_cam = ((u − cx)/fx · z, (v − cy)/fy · z, z)`, and
//! `p_world = T_cam_to_world · p_cam`. Depth is the z coordinate, not the ray length.

use glam::{Mat3, Mat4, Vec3};
use serde::{Deserialize, Serialize};

/// Pinhole intrinsics (pixels).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Intrinsics {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Focal length along x (pixels).
    pub fx: f32,
    /// Focal length along y (pixels).
    pub fy: f32,
    /// Principal point x (pixels).
    pub cx: f32,
    /// Principal point y (pixels).
    pub cy: f32,
}

impl Intrinsics {
    /// RealSense-D455-like depth intrinsics at 640×480 (fx = fy = 390, centred),
    /// uniformly downscaled by `factor` (1, 2, 4…).
    pub fn d455(factor: u32) -> Self {
        let f = factor.max(1) as f32;
        Self { width: 640 / factor.max(1), height: 480 / factor.max(1), fx: 390.0 / f, fy: 390.0 / f, cx: 320.0 / f, cy: 240.0 / f }
    }

    /// Unit-z ray direction (camera frame, `z = 1`) through pixel coordinate `(u, v)`.
    pub fn ray_dir(&self, u: f32, v: f32) -> Vec3 {
        Vec3::new((u - self.cx) / self.fx, (v - self.cy) / self.fy, 1.0)
    }

    /// Projects a camera-frame point to pixel coordinates `(u, v)`; `None` behind the camera.
    pub fn project(&self, p: Vec3) -> Option<(f32, f32)> {
        (p.z > 1e-6).then(|| (self.fx * p.x / p.z + self.cx, self.fy * p.y / p.z + self.cy))
    }

    /// Row-major 3×3 camera matrix K.
    pub fn k_matrix(&self) -> [[f32; 3]; 3] {
        [[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]]
    }
}

/// Camera-to-world transform of a camera at `eye` looking at `target`, with the
/// image "up" (−y of the camera) as close to `up` as possible.
/// Returns `None` when `eye == target` or the view direction is parallel to `up`.
pub fn look_at(eye: Vec3, target: Vec3, up: Vec3) -> Option<Mat4> {
    let z = (target - eye).try_normalize()?;
    let x = z.cross(up).try_normalize()?;
    let y = z.cross(x);
    Some(crate::geometry::se3::from_rt(Mat3::from_cols(x, y, z), eye))
}

/// Back-projects a row-major depth image (metres, `0` or non-finite = no
/// return) to world-frame points; returns the points and their pixel indices.
pub fn backproject(depth: &[f32], k: &Intrinsics, cam_to_world: Mat4) -> (Vec<Vec3>, Vec<u32>) {
    let mut pts = Vec::new();
    let mut idx = Vec::new();
    for (i, &z) in depth.iter().enumerate() {
        if !(z.is_finite() && z > 0.0) {
            continue;
        }
        let (u, v) = ((i as u32 % k.width) as f32 + 0.5, (i as u32 / k.width) as f32 + 0.5);
        pts.push(cam_to_world.transform_point3(k.ray_dir(u, v) * z));
        idx.push(i as u32);
    }
    (pts, idx)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn project_backproject_roundtrip() {
        let k = Intrinsics::d455(4);
        assert_eq!((k.width, k.height), (160, 120));
        let t = look_at(Vec3::new(2.0, 0.0, 1.0), Vec3::ZERO, Vec3::Z).unwrap();
        let p_world = Vec3::new(0.1, -0.05, 0.2);
        let p_cam = crate::geometry::se3::rigid_inverse(t).transform_point3(p_world);
        let (u, v) = k.project(p_cam).unwrap();
        let back = t.transform_point3(k.ray_dir(u, v) * p_cam.z);
        assert!((back - p_world).length() < 1e-5);
        // image up is world up: a point above the target projects above the centre
        let above = crate::geometry::se3::rigid_inverse(t).transform_point3(Vec3::new(0.0, 0.0, 0.3));
        assert!(k.project(above).unwrap().1 < k.cy);
    }
}
