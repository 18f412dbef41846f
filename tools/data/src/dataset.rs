//! One object's pipeline and its files (layout documented in the crate README):
//! solid → centre of mass → surface samples → grasps → pairs + force labels →
//! `object.json`, `mesh.obj`, `grasps.safetensors` → views with labels.

use crate::force::{force_test, wrench_hull, Contact, ForceConfig};
use crate::grasps::{sample_grasps, sample_pairs, Grasp, GraspConfig};
use crate::io::{png16, png8, png_rgb, write_obj, Tensors};
use crate::labels::{label_view, LabelConfig};
use crate::rng::Rng;
use crate::solid::{PrimSpec, Solid};
use crate::views::{render, ViewConfig};
use anyhow::{Context, Result};
use glam::{Mat4, Vec3};
use partialbigrasp::geometry::gripper::GripperConfig;
use partialbigrasp::geometry::se3::{rigid_inverse, to_row_major};
use serde::{Deserialize, Serialize};
use serde_json::json;
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

/// Every generation parameter (written into the manifest).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct GenConfig {
    /// Gripper model (SPEC §6).
    pub gripper: GripperConfig,
    /// Grasp and pair sampling.
    pub grasp: GraspConfig,
    /// Force test.
    pub force: ForceConfig,
    /// Views.
    pub view: ViewConfig,
    /// Per-view labels.
    pub label: LabelConfig,
    /// Object parameters.
    pub object: ObjectConfig,
}

/// Physical object parameters.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default)]
pub struct ObjectConfig {
    /// Mass of every object (kg), DG16M's default 6 kg.
    pub mass: f32,
    /// Surface samples kept for near-surface queries (and saved, see README).
    pub n_surface: usize,
    /// Monte-Carlo samples for the centre of mass (uniform density).
    pub n_com: usize,
    /// Also run the wrench-hull second opinion on every pair.
    pub wrench_hull: bool,
}

impl Default for ObjectConfig {
    fn default() -> Self {
        Self { mass: 6.0, n_surface: 10000, n_com: 40000, wrench_hull: true }
    }
}

/// Where an object's geometry comes from.
pub enum Source {
    /// Procedural primitives of a category.
    Prims {
        /// Category name.
        category: String,
        /// The primitives (world frame).
        prims: Vec<PrimSpec>,
    },
    /// Imported mesh (already checked and scaled).
    Mesh {
        /// Category name.
        category: String,
        /// File the mesh came from.
        path: String,
        /// Vertices (world frame, metres).
        verts: Vec<Vec3>,
        /// Triangles (outward, counter-clockwise).
        tris: Vec<[u32; 3]>,
    },
}

/// Per-object counts for the manifest and the closing statistics.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ObjectSummary {
    /// Object id (directory name).
    pub id: String,
    /// Category.
    pub category: String,
    /// Single grasps.
    pub n_grasps: usize,
    /// Candidate pairs.
    pub n_pairs: usize,
    /// Pairs passing the force test.
    pub n_pairs_fc: usize,
    /// Pairs in wrench-hull force closure.
    pub n_pairs_hull: usize,
    /// Cloud points of each view.
    pub points_per_view: Vec<usize>,
    /// Visible pairs of each view.
    pub visible_pairs_per_view: Vec<usize>,
    /// Wall time (s).
    pub seconds: f32,
}

/// The ids of `ids` whose category, in the manifest's `objects` ([`ObjectSummary`]
/// records of `dataset.json`), is one of `wanted`, each with its index in `ids`
/// (every id when `wanted` is empty). An error names a wanted category that no
/// object of the manifest has.
pub fn select_categories(manifest: &serde_json::Value, ids: Vec<String>, wanted: &[String]) -> Result<Vec<(usize, String)>> {
    let mut out: Vec<(usize, String)> = ids.into_iter().enumerate().collect();
    if wanted.is_empty() {
        return Ok(out);
    }
    let objs = manifest["objects"].as_array().map(Vec::as_slice).unwrap_or_default();
    let cat: std::collections::HashMap<&str, &str> =
        objs.iter().filter_map(|o| Some((o["id"].as_str()?, o["category"].as_str()?))).collect();
    if let Some(c) = wanted.iter().find(|c| !cat.values().any(|v| v == c)) {
        anyhow::bail!("no object of category {c:?}");
    }
    out.retain(|(_, id)| cat.get(id.as_str()).is_some_and(|c| wanted.iter().any(|w| w == c)));
    Ok(out)
}

fn m4(m: Mat4) -> [[f32; 4]; 4] {
    to_row_major(m)
}

fn flat_m4(ms: &[Mat4]) -> Vec<f32> {
    ms.iter().flat_map(|m| m4(*m).into_iter().flatten()).collect()
}

/// Runs the whole pipeline for one object into `dir`.
pub fn generate_object(
    id: &str,
    dir: &Path,
    source: Source,
    n_views: usize,
    seed: u64,
    stream: u64,
    cfg: &GenConfig,
) -> Result<ObjectSummary> {
    let t0 = Instant::now();
    std::fs::create_dir_all(dir.join("views")).with_context(|| format!("creating {}", dir.display()))?;
    let mut rng = Rng::new(seed, stream);
    let (category, solid, prims, source_name) = match source {
        Source::Prims { category, prims } => {
            let s = Solid::from_prims(&prims).map_err(anyhow::Error::msg)?;
            (category, s, Some(prims), "procedural".to_string())
        }
        Source::Mesh { category, path, verts, tris } => (category, Solid::from_mesh(verts, tris).map_err(anyhow::Error::msg)?, None, path),
    };
    let (volume, com) = solid.volume_and_centroid(&mut rng, cfg.object.n_com);
    let surface: Vec<(Vec3, Vec3)> = solid.sample_surface(&mut rng, cfg.object.n_surface);
    let surface_pts: Vec<Vec3> = surface.iter().map(|s| s.0).collect();
    let grasps = sample_grasps(&solid, &cfg.gripper, &cfg.grasp, &mut rng);
    let pairs = sample_pairs(&grasps, &cfg.gripper, &cfg.grasp, &mut rng);

    // force labels
    let bb = solid.aabb();
    let length = (0.5 * (bb.maxs - bb.mins).length()) as f64;
    let comd = com.as_dvec3();
    let mut pair_fc = Vec::with_capacity(pairs.len());
    let mut pair_res = Vec::with_capacity(pairs.len());
    let mut pair_forces = Vec::with_capacity(pairs.len() * 12);
    let mut pair_hull = Vec::with_capacity(pairs.len());
    let mut pair_eps = Vec::with_capacity(pairs.len());
    let cts = |g: &Grasp, k: usize| Contact { p: g.contacts[k].as_dvec3(), n: g.normals[k].as_dvec3() };
    for &[i, j] in &pairs {
        let c = [cts(&grasps[i], 0), cts(&grasps[i], 1), cts(&grasps[j], 0), cts(&grasps[j], 1)];
        let r = force_test(&c, comd, cfg.object.mass as f64, &cfg.force);
        pair_fc.push(r.pass as u8);
        pair_res.push(r.residual.min(f32::MAX as f64) as f32);
        for f in r.forces {
            pair_forces.extend([f.x as f32, f.y as f32, f.z as f32]);
        }
        if cfg.object.wrench_hull {
            let h = wrench_hull(&c, comd, cfg.force.friction, length);
            pair_hull.push(h.force_closure as u8);
            pair_eps.push(h.epsilon as f32);
        }
    }

    // object files
    let (verts, tris) = solid.trimesh();
    write_obj(&dir.join("mesh.obj"), &verts, &tris, &format!("partialbigrasp-data {id} ({category}), world frame, metres"))?;
    let mut t = Tensors::default();
    let g = grasps.len();
    t.f32("grasps", &[g, 4, 4], &flat_m4(&grasps.iter().map(|x| x.pose).collect::<Vec<_>>()));
    t.f32("contacts", &[g, 2, 3], &grasps.iter().flat_map(|x| x.contacts).flat_map(|v| v.to_array()).collect::<Vec<_>>());
    t.f32("normals", &[g, 2, 3], &grasps.iter().flat_map(|x| x.normals).flat_map(|v| v.to_array()).collect::<Vec<_>>());
    t.f32("widths", &[g], &grasps.iter().map(|x| x.width).collect::<Vec<_>>());
    let p = pairs.len();
    t.i64("pairs", &[p, 2], &pairs.iter().flat_map(|x| [x[0] as i64, x[1] as i64]).collect::<Vec<_>>());
    t.u8("pair_fc", &[p], &pair_fc);
    t.f32("pair_residual", &[p], &pair_res);
    t.f32("pair_forces", &[p, 4, 3], &pair_forces);
    if cfg.object.wrench_hull {
        t.u8("pair_hull_fc", &[p], &pair_hull);
        t.f32("pair_epsilon", &[p], &pair_eps);
    }
    t.vec3("surface_points", &surface_pts);
    t.vec3("surface_normals", &surface.iter().map(|s| s.1).collect::<Vec<_>>());
    let meta = BTreeMap::from([("object".to_string(), id.to_string()), ("frame".to_string(), "world, z up, metres".to_string())]);
    t.write(&dir.join("grasps.safetensors"), meta.clone())?;

    // views
    let mut points_per_view = Vec::new();
    let mut vis_pairs = Vec::new();
    let mut view_names = Vec::new();
    for v in 0..n_views {
        let mut vr = Rng::new(seed ^ 0x5EED_0000_0000, stream * 1000 + v as u64);
        let view = render(&solid, &cfg.view, &mut vr);
        let lab = label_view(&solid, &grasps, &pairs, &view.cloud, &surface_pts, cfg.gripper.depth, &cfg.label, &mut vr);
        let name = format!("view_{v:03}");
        let (w, h) = (view.k.width as usize, view.k.height as usize);
        let depth_mm: Vec<u16> = view.depth.iter().map(|z| (z * 1000.0).round().clamp(0.0, 65535.0) as u16).collect();
        let mut t = Tensors::default();
        t.vec3("cloud", &view.cloud);
        t.vec3("cloud_normals", &view.cloud_normals);
        t.i64("cloud_pixels", &[view.cloud_pixels.len()], &view.cloud_pixels.iter().map(|&x| x as i64).collect::<Vec<_>>());
        t.f32("camera_k", &[3, 3], &view.k.k_matrix().concat());
        t.f32("camera_pose", &[4, 4], &flat_m4(&[view.cam_to_world]));
        t.f32("center", &[3], &lab.center.to_array());
        t.u16("depth_mm", &[h, w], &depth_mm);
        t.u8("mask", &[h, w], &view.mask);
        t.u8("contact_visible", &[g, 2], &lab.contact_visible);
        t.u8("grasp_visible", &[g], &lab.grasp_visible);
        t.u8("pair_visible", &[p], &lab.pair_visible);
        t.f32("gsp_map", &[view.cloud.len()], &lab.gsp_map);
        t.u8("gsp_labels", &[view.cloud.len()], &lab.gsp_labels);
        t.i64("gsp_grasp", &[view.cloud.len()], &lab.gsp_grasp);
        t.u8("gsp_contact", &[view.cloud.len()], &lab.gsp_contact);
        t.vec3("occ_points", &lab.occ_points);
        t.u8("occ_labels", &[lab.occ_labels.len()], &lab.occ_labels);
        let l = lab.local_grasp_index.len();
        let k = cfg.label.k_local;
        t.i64("local_grasp_index", &[l], &lab.local_grasp_index);
        t.u8("local_perturbed", &[l], &lab.local_perturbed);
        t.f32("local_poses", &[l, 4, 4], &flat_m4(&lab.local_poses));
        t.f32("local_points", &[l, k, 3], &lab.local_points.iter().flat_map(|v| v.to_array()).collect::<Vec<_>>());
        t.u8("local_labels", &[l, k], &lab.local_labels);
        let mut vmeta = meta.clone();
        vmeta.insert("view".into(), name.clone());
        t.write(&dir.join("views").join(format!("{name}.safetensors")), vmeta)?;
        png16(&dir.join("views").join(format!("{name}_depth.png")), w as u32, h as u32, &depth_mm)?;
        png8(&dir.join("views").join(format!("{name}_mask.png")), w as u32, h as u32, &view.mask)?;
        png_rgb(&dir.join("views").join(format!("{name}_rgb.png")), w as u32, h as u32, &view.rgb)?;
        let cam = json!({
            "width": view.k.width, "height": view.k.height,
            "fx": view.k.fx, "fy": view.k.fy, "cx": view.k.cx, "cy": view.k.cy,
            "K": view.k.k_matrix(),
            "cam_to_world": m4(view.cam_to_world),
            "world_to_cam": m4(rigid_inverse(view.cam_to_world)),
            "convention": "OpenCV camera axes (x right, y down, z forward); world z up; matrices row-major",
            "depth_png": format!("{name}_depth.png"), "depth_unit_m": 0.001,
            "mask_png": format!("{name}_mask.png"), "rgb_png": format!("{name}_rgb.png"),
        });
        std::fs::write(dir.join("views").join(format!("{name}_camera.json")), serde_json::to_string_pretty(&cam)?)?;
        points_per_view.push(view.cloud.len());
        vis_pairs.push(lab.pair_visible.iter().filter(|&&x| x == 1).count());
        view_names.push(name);
    }

    let n_fc = pair_fc.iter().filter(|&&x| x == 1).count();
    let n_hull = pair_hull.iter().filter(|&&x| x == 1).count();
    let obj = json!({
        "id": id,
        "category": category,
        "source": source_name,
        "mass": cfg.object.mass,
        "center_of_mass": com.to_array(),
        "friction": cfg.grasp.friction,
        "volume": volume,
        "aabb": {"min": bb.mins.to_array(), "max": bb.maxs.to_array()},
        "primitives": prims,
        "mesh": "mesh.obj",
        "mesh_note": if prims.is_some() { "union of the primitives' triangle meshes (overlapping, not boolean-merged); exact geometry is `primitives`" } else { "imported mesh, watertight" },
        "gripper": cfg.gripper,
        "n_grasps": g, "n_pairs": p, "n_pairs_fc": n_fc, "n_pairs_hull": n_hull,
        "views": view_names,
    });
    std::fs::write(dir.join("object.json"), serde_json::to_string_pretty(&obj)?)?;
    Ok(ObjectSummary {
        id: id.to_string(),
        category,
        n_grasps: g,
        n_pairs: p,
        n_pairs_fc: n_fc,
        n_pairs_hull: n_hull,
        points_per_view,
        visible_pairs_per_view: vis_pairs,
        seconds: t0.elapsed().as_secs_f32(),
    })
}
