//! Simulated RGB-D views (SPEC §7): a pinhole depth camera on a sphere around
//! the object looking at its centre, ray-cast depth of the object and of a
//! floor disc (`z = 0`), D455-like noise and drop-outs, segmentation mask,
//! partial cloud in the world frame.
//!
//! Noise model (defaults): depth σ(z) = `noise_k · z²` with `noise_k` = 0.0022
//! m⁻¹ (stereo: σ = z² · subpixel / (f · baseline) with subpixel 0.08,
//! f = 390 px at 640 × 480, baseline 95 mm); a return is dropped when the
//! incidence cosine is below `grazing_cos` (0.1), with probability rising
//! linearly to `grazing_drop_max` (0.5) as the cosine falls from
//! `grazing_soft` (0.35); at silhouette / depth-discontinuity pixels (a
//! 4-neighbour with another label or a jump > 3 % of z) with probability
//! `edge_drop` (0.5); anywhere with `random_drop` (0.005).

use crate::rng::Rng;
use crate::solid::Solid;
use glam::{Mat3, Mat4, Vec3};
use partialbigrasp::geometry::camera::{look_at, Intrinsics};
use serde::{Deserialize, Serialize};

/// View sampling and sensor parameters.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default)]
pub struct ViewConfig {
    /// Intrinsics (default: D455-like 640 × 480 downscaled by 2 → 320 × 240).
    pub intrinsics: Intrinsics,
    /// Camera elevation range above the horizon (degrees).
    pub elevation_deg: [f32; 2],
    /// Camera distance range to the object centre (m).
    pub distance: [f32; 2],
    /// σ(z) = noise_k · z² (m).
    pub noise_k: f32,
    /// Below this incidence cosine a return is always dropped.
    pub grazing_cos: f32,
    /// Below this incidence cosine drop-outs start.
    pub grazing_soft: f32,
    /// Drop probability just above `grazing_cos`.
    pub grazing_drop_max: f32,
    /// Drop probability at silhouette / discontinuity pixels.
    pub edge_drop: f32,
    /// Drop probability anywhere.
    pub random_drop: f32,
    /// Render a floor disc of this radius (m) at z = 0 (0: none).
    pub floor_radius: f32,
}

impl Default for ViewConfig {
    fn default() -> Self {
        Self {
            intrinsics: Intrinsics::d455(2),
            elevation_deg: [15.0, 70.0],
            distance: [1.2, 2.5],
            noise_k: 0.0022,
            grazing_cos: 0.1,
            grazing_soft: 0.35,
            grazing_drop_max: 0.5,
            edge_drop: 0.5,
            random_drop: 0.005,
            floor_radius: 2.0,
        }
    }
}

/// One rendered view.
pub struct View {
    /// Intrinsics.
    pub k: Intrinsics,
    /// Camera-to-world transform (OpenCV camera axes).
    pub cam_to_world: Mat4,
    /// Noisy depth (m, z along the optical axis), 0 = no return; row-major H × W.
    pub depth: Vec<f32>,
    /// Segmentation: 255 object, 0 elsewhere (true silhouette, before drop-outs).
    pub mask: Vec<u8>,
    /// Lambert-shaded grey rendering (RGB, 8 bit), synthetic — no texture.
    pub rgb: Vec<u8>,
    /// Partial cloud: back-projected noisy object pixels (world).
    pub cloud: Vec<Vec3>,
    /// True outward surface normals of the cloud points (world).
    pub cloud_normals: Vec<Vec3>,
    /// Row-major pixel index of each cloud point.
    pub cloud_pixels: Vec<u32>,
}

/// Renders a view of `solid` from a random camera.
pub fn render(solid: &Solid, cfg: &ViewConfig, rng: &mut Rng) -> View {
    let bb = solid.aabb();
    let target = 0.5 * (bb.mins + bb.maxs) + Vec3::new(rng.normal(), rng.normal(), rng.normal()) * 0.02;
    let az = rng.range(0.0, std::f32::consts::TAU);
    let el = rng.range(cfg.elevation_deg[0], cfg.elevation_deg[1]).to_radians();
    let dist = rng.range(cfg.distance[0], cfg.distance[1]);
    let eye = target + dist * Vec3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
    let cam_to_world = look_at(eye, target, Vec3::Z).expect("elevation < 90° keeps the view off the up axis");
    render_from(solid, cfg, cam_to_world, rng)
}

/// Renders a view of `solid` from a given camera pose.
pub fn render_from(solid: &Solid, cfg: &ViewConfig, cam_to_world: Mat4, rng: &mut Rng) -> View {
    let k = cfg.intrinsics;
    let (w, h) = (k.width as usize, k.height as usize);
    let r = Mat3::from_mat4(cam_to_world);
    let eye = cam_to_world.w_axis.truncate();
    let max_t = eye.length() + 10.0;
    let mut z_true = vec![0.0f32; w * h];
    let mut label = vec![0u8; w * h];
    let mut normal = vec![Vec3::ZERO; w * h];
    let mut cosi = vec![0.0f32; w * h];
    for j in 0..h {
        for i in 0..w {
            let dc = k.ray_dir(i as f32 + 0.5, j as f32 + 0.5);
            let len = dc.length();
            let dw = r * (dc / len);
            let idx = j * w + i;
            if let Some((t, n)) = solid.first_hit(eye, dw, max_t) {
                z_true[idx] = t / len;
                label[idx] = 1;
                normal[idx] = n;
                cosi[idx] = n.dot(-dw).abs();
            } else if cfg.floor_radius > 0.0 && dw.z < -1e-6 {
                let t = -eye.z / dw.z;
                let p = eye + dw * t;
                if p.truncate().length() <= cfg.floor_radius {
                    z_true[idx] = t / len;
                    label[idx] = 2;
                    normal[idx] = Vec3::Z;
                    cosi[idx] = (-dw.z).abs();
                }
            }
        }
    }
    let light = (r * Vec3::new(-0.3, -0.5, -1.0)).normalize();
    let mut depth = vec![0.0f32; w * h];
    let mut rgb = vec![0u8; 3 * w * h];
    let mut mask = vec![0u8; w * h];
    for j in 0..h {
        for i in 0..w {
            let idx = j * w + i;
            if label[idx] == 0 {
                continue;
            }
            let z = z_true[idx];
            let shade = if label[idx] == 1 { 40.0 + 200.0 * normal[idx].dot(light).max(0.0) } else { 90.0 };
            let col = if label[idx] == 1 { [shade, shade * 0.95, shade * 0.85] } else { [shade * 0.8, shade * 0.9, shade] };
            for c in 0..3 {
                rgb[3 * idx + c] = col[c].clamp(0.0, 255.0) as u8;
            }
            if label[idx] == 1 {
                mask[idx] = 255;
            }
            let mut edge = false;
            for (di, dj) in [(-1i32, 0i32), (1, 0), (0, -1), (0, 1)] {
                let (ni, nj) = (i as i32 + di, j as i32 + dj);
                if ni < 0 || nj < 0 || ni >= w as i32 || nj >= h as i32 {
                    continue;
                }
                let n = nj as usize * w + ni as usize;
                if label[n] != label[idx] || (z_true[n] - z).abs() > 0.03 * z {
                    edge = true;
                }
            }
            let c = cosi[idx];
            let p_drop = if c < cfg.grazing_cos {
                1.0
            } else if c < cfg.grazing_soft {
                cfg.grazing_drop_max * (cfg.grazing_soft - c) / (cfg.grazing_soft - cfg.grazing_cos)
            } else {
                0.0
            };
            let p_drop = 1.0 - (1.0 - p_drop) * (1.0 - cfg.random_drop) * if edge { 1.0 - cfg.edge_drop } else { 1.0 };
            if rng.f32() < p_drop {
                continue;
            }
            depth[idx] = (z + rng.normal() * cfg.noise_k * z * z).max(0.0);
        }
    }
    let mut cloud = Vec::new();
    let mut cloud_normals = Vec::new();
    let mut cloud_pixels = Vec::new();
    for idx in 0..w * h {
        if label[idx] == 1 && depth[idx] > 0.0 {
            let (i, j) = (idx % w, idx / w);
            let pc = k.ray_dir(i as f32 + 0.5, j as f32 + 0.5) * depth[idx];
            cloud.push(cam_to_world.transform_point3(pc));
            cloud_normals.push(normal[idx]);
            cloud_pixels.push(idx as u32);
        }
    }
    View { k, cam_to_world, depth, mask, rgb, cloud, cloud_normals, cloud_pixels }
}
