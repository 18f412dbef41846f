//! Per-view labels (SPEC §7): visibility of grasps and pairs, graspability,
//! global and local occupancy queries. All world frame unless stated.
//!
//! - Visibility: a contact is visible when an observed (noisy) cloud point
//!   lies within `visible_radius` (5 mm); a grasp is visible when either of
//!   its contacts is; a pair when both grasps are.
//! - Graspability map on the cloud: `g(p) = max_c exp(−|p − c|² / 2σ²)` over
//!   all grasp contacts `c`, σ = `gsp_sigma` (1 cm), truncated to 0 beyond 3σ.
//!   Label 1 (positive) when `g ≥ exp(−0.5 (r/σ)²)` with r = `visible_radius`
//!   (a valid contact within 5 mm), 0 (negative) when `g < gsp_negative`
//!   (0.01, i.e. no contact within ~3 cm), 255 (ignore) in between.
//! - Global occupancy: `n_occ` queries, half uniform in the cube of side
//!   `scene_size` around the cloud's AABB centre (SPEC §1 object frame), half
//!   at surface samples + N(0, σ²I), σ = `occ_sigma`; label = inside the solid.
//! - Local occupancy: up to `n_local` visible grasps (random); with
//!   probability `local_perturb` the pose is perturbed `G·exp(ξ)`,
//!   ξ ~ N(0, diag(σ_t², σ_r²)); `k_local` queries per crop (cube of side
//!   `crop_size` at `c_crop = t + d_crop·a`, d_crop = depth − 0.03), half
//!   uniform in the cube, half near the surface inside it; stored in the crop
//!   frame `p~ = Rᵀ(p − c_crop)` (metres).

use crate::grasps::Grasp;
use crate::rng::Rng;
use crate::solid::Solid;
use glam::{Mat3, Mat4, Vec3};
use partialbigrasp::geometry::se3::perturb;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// Label parameters.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default)]
pub struct LabelConfig {
    /// Contact-to-cloud distance for visibility (m).
    pub visible_radius: f32,
    /// σ of the graspability map (m).
    pub gsp_sigma: f32,
    /// Map value below which a cloud point is a negative.
    pub gsp_negative: f32,
    /// Global occupancy queries per view.
    pub n_occ: usize,
    /// Side of the global query cube (m), SPEC `scene_size`.
    pub scene_size: f32,
    /// Near-surface query noise σ (m).
    pub occ_sigma: f32,
    /// Local crops per view (at most).
    pub n_local: usize,
    /// Queries per local crop.
    pub k_local: usize,
    /// Crop cube side (m).
    pub crop_size: f32,
    /// Crop centre offset below the grasp centre: d_crop = depth − this (m).
    pub crop_back: f32,
    /// Probability that a local crop's grasp pose is perturbed.
    pub local_perturb: f32,
    /// Perturbation σ of the translation (grasp frame, m).
    pub sigma_t: [f32; 3],
    /// Perturbation σ of the rotation (rad).
    pub sigma_r: [f32; 3],
}

impl Default for LabelConfig {
    fn default() -> Self {
        Self {
            visible_radius: 0.005,
            gsp_sigma: 0.01,
            gsp_negative: 0.01,
            n_occ: 20000,
            scene_size: 1.6,
            occ_sigma: 0.01,
            n_local: 32,
            k_local: 512,
            crop_size: 0.24,
            crop_back: 0.03,
            local_perturb: 0.5,
            sigma_t: [0.02, 0.02, 0.01],
            sigma_r: [0.1, 0.1, 0.1],
        }
    }
}

/// Uniform hash grid over points for radius queries.
pub struct Grid {
    cell: f32,
    map: HashMap<(i32, i32, i32), Vec<u32>>,
    pts: Vec<Vec3>,
}

impl Grid {
    /// Grid over `pts` with cell size `cell` (≥ the largest query radius).
    pub fn new(pts: &[Vec3], cell: f32) -> Self {
        let mut map: HashMap<(i32, i32, i32), Vec<u32>> = HashMap::new();
        for (i, p) in pts.iter().enumerate() {
            map.entry(Self::key(*p, cell)).or_default().push(i as u32);
        }
        Self { cell, map, pts: pts.to_vec() }
    }
    fn key(p: Vec3, cell: f32) -> (i32, i32, i32) {
        let q = (p / cell).floor();
        (q.x as i32, q.y as i32, q.z as i32)
    }
    /// Nearest point within `radius` (≤ cell): `(index, distance)`.
    pub fn nearest(&self, p: Vec3, radius: f32) -> Option<(usize, f32)> {
        let (x, y, z) = Self::key(p, self.cell);
        let mut best: Option<(usize, f32)> = None;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(v) = self.map.get(&(x + dx, y + dy, z + dz)) {
                        for &i in v {
                            let d = self.pts[i as usize].distance(p);
                            if d <= radius && best.is_none_or(|b| d < b.1) {
                                best = Some((i as usize, d));
                            }
                        }
                    }
                }
            }
        }
        best
    }
}

/// All labels of one view.
pub struct ViewLabels {
    /// `[G, 2]` contact visible.
    pub contact_visible: Vec<u8>,
    /// `[G]` grasp visible.
    pub grasp_visible: Vec<u8>,
    /// `[P]` pair visible.
    pub pair_visible: Vec<u8>,
    /// `[N]` graspability map on the cloud.
    pub gsp_map: Vec<f32>,
    /// `[N]` 1 positive, 0 negative, 255 ignore.
    pub gsp_labels: Vec<u8>,
    /// `[N]` grasp whose contact is nearest (−1: none within 3σ).
    pub gsp_grasp: Vec<i64>,
    /// `[N]` which contact (0/1) of `gsp_grasp`.
    pub gsp_contact: Vec<u8>,
    /// Global occupancy query points (world).
    pub occ_points: Vec<Vec3>,
    /// Global occupancy labels.
    pub occ_labels: Vec<u8>,
    /// Centre of the cloud's AABB (SPEC §1 object frame origin).
    pub center: Vec3,
    /// `[L]` grasp index of each local crop.
    pub local_grasp_index: Vec<i64>,
    /// `[L]` 1 when the crop pose is perturbed.
    pub local_perturbed: Vec<u8>,
    /// `[L]` crop poses (grasp pose, possibly perturbed, world).
    pub local_poses: Vec<Mat4>,
    /// `[L·K]` query points in the crop frame.
    pub local_points: Vec<Vec3>,
    /// `[L·K]` labels.
    pub local_labels: Vec<u8>,
}

/// Computes a view's labels.
#[allow(clippy::too_many_arguments)]
pub fn label_view(
    solid: &Solid,
    grasps: &[Grasp],
    pairs: &[[usize; 2]],
    cloud: &[Vec3],
    surface: &[Vec3],
    depth: f32,
    cfg: &LabelConfig,
    rng: &mut Rng,
) -> ViewLabels {
    let grid = Grid::new(cloud, cfg.visible_radius.max(1e-3));
    let mut contact_visible = vec![0u8; 2 * grasps.len()];
    let mut grasp_visible = vec![0u8; grasps.len()];
    for (g, gr) in grasps.iter().enumerate() {
        for k in 0..2 {
            if grid.nearest(gr.contacts[k], cfg.visible_radius).is_some() {
                contact_visible[2 * g + k] = 1;
                grasp_visible[g] = 1;
            }
        }
    }
    let pair_visible = pairs.iter().map(|&[a, b]| grasp_visible[a] & grasp_visible[b]).collect();

    // graspability
    let reach = 3.0 * cfg.gsp_sigma;
    let contacts: Vec<Vec3> = grasps.iter().flat_map(|g| g.contacts).collect();
    let cgrid = Grid::new(&contacts, reach);
    let pos_thr = (-0.5 * (cfg.visible_radius / cfg.gsp_sigma).powi(2)).exp();
    let mut gsp_map = Vec::with_capacity(cloud.len());
    let mut gsp_labels = Vec::with_capacity(cloud.len());
    let mut gsp_grasp = Vec::with_capacity(cloud.len());
    let mut gsp_contact = Vec::with_capacity(cloud.len());
    for p in cloud {
        let (g, who) = match cgrid.nearest(*p, reach) {
            Some((i, d)) => ((-0.5 * (d / cfg.gsp_sigma).powi(2)).exp(), i as i64),
            None => (0.0, -1),
        };
        gsp_map.push(g);
        gsp_labels.push(if g >= pos_thr {
            1
        } else if g < cfg.gsp_negative {
            0
        } else {
            255
        });
        gsp_grasp.push(if who >= 0 { who / 2 } else { -1 });
        gsp_contact.push(if who >= 0 { (who % 2) as u8 } else { 0 });
    }

    // global occupancy
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for p in cloud {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let center = if cloud.is_empty() {
        let bb = solid.aabb();
        0.5 * (bb.mins + bb.maxs)
    } else {
        0.5 * (lo + hi)
    };
    let half = 0.5 * cfg.scene_size;
    let mut occ_points = Vec::with_capacity(cfg.n_occ);
    for q in 0..cfg.n_occ {
        let p = if q % 2 == 0 || surface.is_empty() {
            center + Vec3::new(rng.range(-half, half), rng.range(-half, half), rng.range(-half, half))
        } else {
            surface[rng.below(surface.len())] + Vec3::new(rng.normal(), rng.normal(), rng.normal()) * cfg.occ_sigma
        };
        occ_points.push(p);
    }
    let occ_labels = occ_points.iter().map(|p| solid.contains(*p) as u8).collect();

    // local occupancy
    let mut vis: Vec<usize> = (0..grasps.len()).filter(|&g| grasp_visible[g] == 1).collect();
    rng.shuffle(&mut vis);
    vis.truncate(cfg.n_local);
    vis.sort_unstable();
    let d_crop = depth - cfg.crop_back;
    let hc = 0.5 * cfg.crop_size;
    let (mut local_grasp_index, mut local_perturbed, mut local_poses) = (Vec::new(), Vec::new(), Vec::new());
    let (mut local_points, mut local_labels) = (Vec::new(), Vec::new());
    for g in vis {
        let mut pose = grasps[g].pose;
        let pert = rng.chance(cfg.local_perturb);
        if pert {
            let mut xi = [0.0f32; 6];
            for k in 0..3 {
                xi[k] = rng.normal() * cfg.sigma_t[k];
                xi[3 + k] = rng.normal() * cfg.sigma_r[k];
            }
            pose = perturb(pose, xi);
        }
        let r = Mat3::from_mat4(pose);
        let c_crop = pose.w_axis.truncate() + d_crop * r.y_axis;
        let near: Vec<Vec3> = surface.iter().map(|p| r.transpose() * (*p - c_crop)).filter(|q| q.abs().max_element() <= hc).collect();
        for q in 0..cfg.k_local {
            let pl = if q % 2 == 0 || near.is_empty() {
                Vec3::new(rng.range(-hc, hc), rng.range(-hc, hc), rng.range(-hc, hc))
            } else {
                (near[rng.below(near.len())] + Vec3::new(rng.normal(), rng.normal(), rng.normal()) * cfg.occ_sigma)
                    .clamp(Vec3::splat(-hc), Vec3::splat(hc))
            };
            local_points.push(pl);
            local_labels.push(solid.contains(c_crop + r * pl) as u8);
        }
        local_grasp_index.push(g as i64);
        local_perturbed.push(pert as u8);
        local_poses.push(pose);
    }
    ViewLabels {
        contact_visible,
        grasp_visible,
        pair_visible,
        gsp_map,
        gsp_labels,
        gsp_grasp,
        gsp_contact,
        occ_points,
        occ_labels,
        center,
        local_grasp_index,
        local_perturbed,
        local_poses,
        local_points,
        local_labels,
    }
}
