//! Pinhole depth camera: intrinsics, camera-to-world extrinsics, back-projection.
//!
//! Camera frame is OpenCV's: x right, y down, z forward (optical axis).
//! A pixel `(u, v)` (column, row; centre of pixel `(i, j)` is `(i + 0.5, j + 0.5)`)
//! at depth `z` is `p_cam = ((u − cx)/fx · z, (v − cy)/fy · z, z)`, and
//! `p_world = T_cam_to_world · p_cam`. Depth is the z coordinate, not the ray length.
//!
//! Entry points: [`Intrinsics`], [`look_at`], [`backproject`], [`backproject_mm`]
//! (16-bit millimetre depth + mask), [`Camera::from_json`] (the dataset's camera JSON).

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

/// Back-projects a 16-bit depth image in millimetres (the dataset's and a
/// RealSense's PNG format; 0 = no return), keeping only pixels whose `mask`
/// value is non-zero when a mask is given. Returns world points and pixel indices.
pub fn backproject_mm(depth_mm: &[u16], mask: Option<&[u8]>, k: &Intrinsics, cam_to_world: Mat4) -> (Vec<Vec3>, Vec<u32>) {
    let depth: Vec<f32> = depth_mm
        .iter()
        .enumerate()
        .map(|(i, &d)| if mask.is_none_or(|m| m.get(i).copied().unwrap_or(0) > 0) { d as f32 * 1e-3 } else { 0.0 })
        .collect();
    backproject(&depth, k, cam_to_world)
}

/// A camera as written in the dataset's `view_VVV_camera.json`: the intrinsics
/// fields plus `cam_to_world` (row-major 4×4, OpenCV camera axes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Intrinsics.
    pub k: Intrinsics,
    /// Camera-to-world transform.
    pub cam_to_world: Mat4,
}

impl Camera {
    /// Parses the camera JSON (`width`, `height`, `fx`, `fy`, `cx`, `cy`,
    /// `cam_to_world`); other fields are ignored.
    pub fn from_json(text: &str) -> Result<Self, String> {
        #[derive(Deserialize)]
        struct Raw {
            #[serde(flatten)]
            k: Intrinsics,
            cam_to_world: [[f32; 4]; 4],
        }
        let raw: Raw = serde_json::from_str(text).map_err(|e| format!("camera JSON: {e}"))?;
        let m = crate::geometry::se3::from_row_major(raw.cam_to_world);
        let r = Mat3::from_mat4(m);
        if !m.is_finite() || (r.determinant() - 1.0).abs() > 1e-3 || !(r.transpose() * r - Mat3::IDENTITY).abs_diff_eq(Mat3::ZERO, 1e-3) {
            return Err("camera JSON: cam_to_world is not a rigid transform (rotation must be orthonormal, det +1)".into());
        }
        Ok(Self { k: raw.k, cam_to_world: m })
    }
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

    #[test]
    fn camera_json_and_mm_depth() {
        let k = Intrinsics::d455(4);
        let t = look_at(Vec3::new(0.0, -2.0, 0.5), Vec3::ZERO, Vec3::Z).unwrap();
        let rows = crate::geometry::se3::to_row_major(t);
        let text = serde_json::json!({"width": k.width, "height": k.height, "fx": k.fx, "fy": k.fy,
            "cx": k.cx, "cy": k.cy, "cam_to_world": rows, "depth_unit_m": 0.001})
        .to_string();
        let cam = Camera::from_json(&text).unwrap();
        assert_eq!(cam.k, k);
        assert!((cam.cam_to_world - t).abs_diff_eq(Mat4::ZERO, 1e-6));
        let mut depth = vec![0u16; (k.width * k.height) as usize];
        let centre = (k.height / 2 * k.width + k.width / 2) as usize;
        depth[centre] = 2000;
        depth[0] = 1500;
        let mut mask = vec![0u8; depth.len()];
        mask[centre] = 255;
        let (pts, idx) = backproject_mm(&depth, Some(&mask), &k, t);
        assert_eq!(idx, vec![centre as u32]);
        assert!(((pts[0] - Vec3::new(0.0, -2.0, 0.5)).length() - 2.0).abs() < 0.01);
        assert_eq!(backproject_mm(&depth, None, &k, t).0.len(), 2);
        let bad = text.replace("\"fx\"", "\"fz\"");
        assert!(Camera::from_json(&bad).is_err());
    }
}
