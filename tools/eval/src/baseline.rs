//! The analytic baseline: it sees only the partial cloud (no learning, no
//! object model). Normals by PCA over the 16 nearest cloud points, oriented
//! towards the camera; antipodal sampling on the cloud: for a random seed
//! point, the opposite contact is the cloud point within the opening whose
//! baseline makes the smallest angle with both (unsigned) normals, kept when
//! both lie inside the μ = 0.4 friction cone (a single view sees every
//! surface from one side, so oriented normals would never be antipodal; the
//! force test then takes each normal pointing away from the other contact); 8 approach directions about each baseline, kept when the
//! open gripper, swept 5 cm back, contains no cloud point and stays above
//! the lowest cloud point (the support plane); farthest-point sampling of the
//! grasp centres to `n_candidates`; every pair with centres ≥ 0.1 m apart
//! whose grippers do not intersect goes through the force test on the
//! cloud's own contacts (centre of mass guessed as the cloud centroid, mass
//! as the dataset's). Ranking: force-test pass first, then residual, then
//! separation of the grasp centres; top `n_pairs_out` (100).

use glam::{DVec3, Mat4, Vec3};
use partialbigrasp::geometry::gripper::{mat4_to_pose, GripperConfig};
use partialbigrasp::geometry::se3::{grasp_centre, grasp_pose};
use partialbigrasp_data::force::{force_test, Contact, ForceConfig};
use partialbigrasp_data::grasps::{grippers_intersect, swept_boxes};
use partialbigrasp_data::rng::Rng;
use std::collections::HashMap;

/// Baseline parameters.
#[derive(Clone, Debug)]
pub struct BaselineConfig {
    /// Cloud points kept (seeded subsample).
    pub max_points: usize,
    /// Neighbours for the normals.
    pub k_normals: usize,
    /// Antipodal seeds tried.
    pub n_samples: usize,
    /// Perpendicular tolerance of the opposite contact (m).
    pub ray_tolerance: f32,
    /// Approach directions per baseline.
    pub n_rolls: usize,
    /// Grasps kept for pairing (farthest-point sampling of centres).
    pub n_candidates: usize,
    /// Minimum distance between the grasp centres of a pair (m).
    pub min_pair_distance: f32,
    /// Pairs returned.
    pub n_pairs_out: usize,
    /// Friction μ of the cone test and the force test.
    pub friction: f32,
    /// Object mass assumed by the force test (kg).
    pub mass: f32,
    /// Seed.
    pub seed: u64,
}

impl Default for BaselineConfig {
    fn default() -> Self {
        Self {
            max_points: 4000,
            k_normals: 16,
            n_samples: 3000,
            ray_tolerance: 0.003,
            n_rolls: 8,
            n_candidates: 80,
            min_pair_distance: 0.1,
            n_pairs_out: 100,
            friction: 0.4,
            mass: 6.0,
            seed: 0,
        }
    }
}

/// A baseline pair: poses (SPEC §1 frame, world) and its rank score.
#[derive(Clone, Debug)]
pub struct BaselinePair {
    /// Higher is better (1 + separation for force-test passes, −log10 residual otherwise).
    pub score: f32,
    /// Gripper poses.
    pub poses: [Mat4; 2],
    /// Force test on the cloud's contacts passed.
    pub cloud_fc: bool,
}

struct Grid {
    cell: f32,
    map: HashMap<(i32, i32, i32), Vec<u32>>,
}

impl Grid {
    fn new(pts: &[Vec3], cell: f32) -> Self {
        let mut map: HashMap<(i32, i32, i32), Vec<u32>> = HashMap::new();
        for (i, p) in pts.iter().enumerate() {
            map.entry(Self::key(*p, cell)).or_default().push(i as u32);
        }
        Self { cell, map }
    }
    fn key(p: Vec3, cell: f32) -> (i32, i32, i32) {
        ((p.x / cell).floor() as i32, (p.y / cell).floor() as i32, (p.z / cell).floor() as i32)
    }
    /// Indices of points in cells overlapping the ball (p, r).
    fn near(&self, p: Vec3, r: f32, out: &mut Vec<u32>) {
        out.clear();
        let lo = Self::key(p - Vec3::splat(r), self.cell);
        let hi = Self::key(p + Vec3::splat(r), self.cell);
        for x in lo.0..=hi.0 {
            for y in lo.1..=hi.1 {
                for z in lo.2..=hi.2 {
                    if let Some(v) = self.map.get(&(x, y, z)) {
                        out.extend_from_slice(v);
                    }
                }
            }
        }
    }
}

/// PCA normals over the `k` nearest points, oriented towards `eye`.
pub fn estimate_normals(pts: &[Vec3], k: usize, eye: Vec3) -> Vec<Vec3> {
    let grid = Grid::new(pts, 0.02);
    let mut buf = Vec::new();
    pts.iter()
        .map(|&p| {
            let mut r = 0.02;
            let mut nb: Vec<(f32, u32)>;
            loop {
                grid.near(p, r, &mut buf);
                nb = buf.iter().map(|&i| (pts[i as usize].distance_squared(p), i)).collect();
                if nb.len() >= k || r > 0.16 {
                    break;
                }
                r *= 2.0;
            }
            nb.sort_by(|a, b| a.0.total_cmp(&b.0));
            nb.truncate(k);
            let n = pca_normal(nb.iter().map(|&(_, i)| pts[i as usize]));
            if n.dot(eye - p) < 0.0 {
                -n
            } else {
                n
            }
        })
        .collect()
}

fn pca_normal(it: impl Iterator<Item = Vec3>) -> Vec3 {
    let v: Vec<Vec3> = it.collect();
    if v.len() < 3 {
        return Vec3::Z;
    }
    let m = v.iter().copied().sum::<Vec3>() / v.len() as f32;
    let mut c = glam::Mat3::ZERO;
    for p in &v {
        let d = *p - m;
        c += glam::Mat3::from_cols(d * d.x, d * d.y, d * d.z);
    }
    // smallest eigenvector: inverse power iteration on (C + εI)
    let ci = (c + glam::Mat3::IDENTITY * 1e-9).inverse();
    let mut x = Vec3::new(0.577, 0.577, 0.577);
    for _ in 0..30 {
        let y = ci * x;
        let l = y.length();
        if !(l.is_finite() && l > 0.0) {
            break;
        }
        x = y / l;
    }
    if x.is_finite() {
        x
    } else {
        Vec3::Z
    }
}

/// True when a cloud point lies inside any of the gripper boxes at `pose`.
fn hits_cloud(grid: &Grid, pts: &[Vec3], boxes: &[(parry3d::math::Pose, parry3d::shape::Cuboid)], pose: Mat4, buf: &mut Vec<u32>) -> bool {
    let g = mat4_to_pose(pose);
    for (bp, c) in boxes {
        let wp = g * *bp;
        let h = c.half_extents;
        grid.near(wp.translation, h.length(), buf);
        for &i in buf.iter() {
            let l = wp.inverse_transform_point(pts[i as usize]);
            if l.x.abs() < h.x && l.y.abs() < h.y && l.z.abs() < h.z {
                return true;
            }
        }
    }
    false
}

/// The baseline's pairs for one cloud seen from `eye` (camera centre, world).
pub fn baseline_pairs(
    cloud: &[[f32; 3]],
    eye: Vec3,
    gripper: &GripperConfig,
    force: &ForceConfig,
    cfg: &BaselineConfig,
) -> Vec<BaselinePair> {
    let mut rng = Rng::new(cfg.seed, 0xBA5E);
    let mut pts: Vec<Vec3> = cloud.iter().map(|p| Vec3::from(*p)).collect();
    if pts.len() > cfg.max_points {
        rng.shuffle(&mut pts);
        pts.truncate(cfg.max_points);
    }
    if pts.len() < 8 {
        return Vec::new();
    }
    let normals = estimate_normals(&pts, cfg.k_normals, eye);
    let floor_z = pts.iter().map(|p| p.z).fold(f32::MAX, f32::min);
    let com = pts.iter().copied().sum::<Vec3>() / pts.len() as f32;
    let cos_cone = cfg.friction.atan().cos();
    let max_w = gripper.max_width - 0.005;
    let reach = Grid::new(&pts, gripper.max_width);
    let fine = Grid::new(&pts, 0.03);
    let boxes = swept_boxes(gripper, 0.05);
    let (mut buf, mut buf2) = (Vec::new(), Vec::new());
    struct G {
        pose: Mat4,
        c: [Vec3; 2],
        n: [Vec3; 2],
    }
    let mut grasps: Vec<G> = Vec::new();
    let mut stats = [0usize; 4];
    for _ in 0..cfg.n_samples {
        let i = rng.below(pts.len());
        let (p1, n1) = (pts[i], normals[i]);
        reach.near(p1, max_w, &mut buf);
        // the best opposite point: unsigned normals of both within the cone of the baseline
        let mut best: Option<(f32, usize)> = None;
        for &j in &buf {
            let q = pts[j as usize];
            let dv = q - p1;
            let w = dv.length();
            if !(0.005..=max_w).contains(&w) {
                continue;
            }
            let b = dv / w;
            let q1 = b.dot(n1).abs().min(b.dot(normals[j as usize]).abs());
            if q1 >= cos_cone && best.is_none_or(|x| q1 > x.0) {
                best = Some((q1, j as usize));
            }
        }
        let Some((_, j)) = best else { continue };
        stats[0] += 1;
        let p2 = pts[j];
        let b = (p2 - p1).normalize();
        // outward normals: contact 0 faces −b, contact 1 faces +b
        let n1 = if n1.dot(b) > 0.0 { -n1 } else { n1 };
        let n2 = if normals[j].dot(b) < 0.0 { -normals[j] } else { normals[j] };
        stats[1] += 1;
        let w = (p2 - p1).length();
        let u = if b.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
        let u = (u - u.dot(b) * b).normalize();
        let v = b.cross(u);
        let phase = rng.range(0.0, std::f32::consts::TAU);
        for k in 0..cfg.n_rolls {
            let th = phase + std::f32::consts::TAU * k as f32 / cfg.n_rolls as f32;
            let a = u * th.cos() + v * th.sin();
            let Some(pose) = grasp_pose(p1, b, a, -0.5 * w, gripper.depth) else { continue };
            // above the support plane
            let low = boxes.iter().any(|(bp, c)| {
                let h = c.half_extents;
                (0..8).any(|m| {
                    let l = Vec3::new(
                        if m & 1 == 0 { -h.x } else { h.x },
                        if m & 2 == 0 { -h.y } else { h.y },
                        if m & 4 == 0 { -h.z } else { h.z },
                    );
                    pose.transform_point3(bp.transform_point(l)).z < floor_z
                })
            });
            if low {
                stats[2] += 1;
                continue;
            }
            if hits_cloud(&fine, &pts, &boxes, pose, &mut buf2) {
                stats[3] += 1;
                continue;
            }
            grasps.push(G { pose, c: [p1, p2], n: [n1, n2] });
        }
    }
    if std::env::var_os("PBG_EVAL_DEBUG").is_some() {
        eprintln!(
            "baseline: {} points, opposite found {}, cone ok {}, below support {}, cloud collision {}, grasps {}",
            pts.len(),
            stats[0],
            stats[1],
            stats[2],
            stats[3],
            grasps.len()
        );
    }
    // farthest-point sampling of grasp centres
    let centres: Vec<Vec3> = grasps.iter().map(|g| grasp_centre(g.pose, gripper.depth)).collect();
    let mut chosen: Vec<usize> = Vec::new();
    if !grasps.is_empty() {
        let mut dist = vec![f32::MAX; grasps.len()];
        let mut cur = 0;
        while chosen.len() < cfg.n_candidates.min(grasps.len()) {
            chosen.push(cur);
            for (k, c) in centres.iter().enumerate() {
                dist[k] = dist[k].min(c.distance(centres[cur]));
            }
            cur = (0..grasps.len()).max_by(|&a, &b| dist[a].total_cmp(&dist[b])).unwrap();
            if dist[cur] <= 0.0 {
                break;
            }
        }
    }
    let open = gripper.collision_boxes(gripper.max_width);
    let ct = |p: Vec3, n: Vec3| Contact { p: p.as_dvec3(), n: n.as_dvec3() };
    let mut out = Vec::new();
    for (x, &i) in chosen.iter().enumerate() {
        for &j in &chosen[x + 1..] {
            let sep = centres[i].distance(centres[j]);
            if sep < cfg.min_pair_distance || grippers_intersect(&open, grasps[i].pose, grasps[j].pose) {
                continue;
            }
            let (gi, gj) = (&grasps[i], &grasps[j]);
            let c = [ct(gi.c[0], gi.n[0]), ct(gi.c[1], gi.n[1]), ct(gj.c[0], gj.n[0]), ct(gj.c[1], gj.n[1])];
            let mut f = force.clone();
            f.friction = cfg.friction as f64;
            let r = force_test(&c, DVec3::from(com.as_dvec3()), cfg.mass as f64, &f);
            let score = if r.pass { 1.0 + sep } else { -(r.residual.max(1e-12).log10() as f32) / 100.0 };
            out.push(BaselinePair { score, poses: [gi.pose, gj.pose], cloud_fc: r.pass });
        }
    }
    out.sort_by(|a, b| b.score.total_cmp(&a.score));
    out.truncate(cfg.n_pairs_out);
    out
}
