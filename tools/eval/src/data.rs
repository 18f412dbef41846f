//! Reading the generator's files (tools/data/README.md): the manifest, an
//! object's exact geometry and physics, its graspable surface points, and a
//! view's partial cloud and camera.

use anyhow::{bail, Context, Result};
use glam::{Mat4, Vec3};
use partialbigrasp::geometry::gripper::GripperConfig;
use partialbigrasp_data::force::ForceConfig;
use partialbigrasp_data::solid::{PrimSpec, Solid};
use safetensors::SafeTensors;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The generator's tensor readers (`partialbigrasp_data::io`), re-exported for this crate.
pub use partialbigrasp_data::io::{f32s, mats, read_obj, u8s};

fn vec3s(v: &[f32]) -> Vec<Vec3> {
    v.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect()
}

/// The dataset manifest (`dataset.json`).
pub struct Dataset {
    /// Dataset root.
    pub root: PathBuf,
    /// Parsed manifest.
    pub manifest: Value,
    /// Force-test parameters the labels were made with.
    pub force: ForceConfig,
    /// Graspability-positive radius (m) of the labels (`label.visible_radius`).
    pub positive_radius: f32,
}

impl Dataset {
    /// Opens `root/dataset.json`.
    pub fn open(root: &Path) -> Result<Self> {
        let p = root.join("dataset.json");
        let manifest: Value = serde_json::from_str(&std::fs::read_to_string(&p).with_context(|| format!("reading {}", p.display()))?)?;
        let force: ForceConfig = serde_json::from_value(manifest["config"]["force"].clone()).unwrap_or_default();
        let positive_radius = manifest["config"]["label"]["visible_radius"].as_f64().unwrap_or(0.005) as f32;
        Ok(Self { root: root.to_path_buf(), manifest, force, positive_radius })
    }

    /// Object ids of a split (`train` / `val` / `test`).
    pub fn split(&self, name: &str) -> Result<Vec<String>> {
        let Some(v) = self.manifest["splits"][name].as_array() else {
            bail!("dataset.json has no split {name:?}");
        };
        Ok(v.iter().filter_map(|x| x.as_str().map(String::from)).collect())
    }

    /// Views per object.
    pub fn views_per_object(&self) -> usize {
        self.manifest["views_per_object"].as_u64().unwrap_or(4) as usize
    }

    /// Loads one object.
    pub fn object(&self, id: &str) -> Result<Object> {
        Object::load(&self.root.join("objects").join(id), &self.force, self.positive_radius)
    }
}

/// An object's ground truth: exact geometry, physics, graspable points.
pub struct Object {
    /// Object id.
    pub id: String,
    /// Category.
    pub category: String,
    /// Exact geometry (primitives union or watertight mesh).
    pub solid: Solid,
    /// The primitives (for the physics simulation), `None` for meshes.
    pub prims: Option<Vec<PrimSpec>>,
    /// Surface triangles (world), for meshes' convex decomposition and drawing.
    pub mesh: (Vec<Vec3>, Vec<[u32; 3]>),
    /// Centre of mass (world).
    pub com: Vec3,
    /// Mass (kg).
    pub mass: f32,
    /// Friction coefficient μ.
    pub friction: f32,
    /// Gripper model.
    pub gripper: GripperConfig,
    /// Force test parameters (μ from the object).
    pub force: ForceConfig,
    /// Area-weighted surface samples of the whole object.
    pub surface: Vec<Vec3>,
    /// `surface[i]` is graspability-positive: a grasp contact of the
    /// dataset within the label radius (5 mm), as the per-view labels.
    pub positive: Vec<bool>,
}

impl Object {
    /// Loads `dir/object.json` + `dir/grasps.safetensors`.
    pub fn load(dir: &Path, force: &ForceConfig, radius: f32) -> Result<Self> {
        let oj: Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join("object.json")).with_context(|| format!("reading {}/object.json", dir.display()))?,
        )?;
        let prims: Option<Vec<PrimSpec>> = serde_json::from_value(oj["primitives"].clone()).ok().flatten();
        let solid = Solid::load_object(dir)?;
        let mesh = solid.trimesh();
        let com: [f32; 3] = serde_json::from_value(oj["center_of_mass"].clone()).context("center_of_mass")?;
        let mass = oj["mass"].as_f64().unwrap_or(6.0) as f32;
        let friction = oj["friction"].as_f64().unwrap_or(force.friction) as f32;
        let gripper: GripperConfig = serde_json::from_value(oj["gripper"].clone()).unwrap_or_default();
        let gb = std::fs::read(dir.join("grasps.safetensors")).with_context(|| format!("reading {}/grasps.safetensors", dir.display()))?;
        let gst = SafeTensors::deserialize(&gb)?;
        let surface = vec3s(&f32s(&gst, "surface_points")?);
        let contacts = vec3s(&f32s(&gst, "contacts")?);
        let positive = positives(&surface, &contacts, radius);
        let mut force = force.clone();
        force.friction = friction as f64;
        Ok(Self {
            id: oj["id"].as_str().unwrap_or("?").to_string(),
            category: oj["category"].as_str().unwrap_or("?").to_string(),
            solid,
            prims,
            mesh,
            com: Vec3::from(com),
            mass,
            friction,
            gripper,
            force,
            surface,
            positive,
        })
    }

    /// An in-memory object from primitives (tests, imported meshes use
    /// [`Object::from_solid`]): `n_surface` seeded surface samples, positive
    /// within `radius` of `contacts`.
    pub fn from_prims(prims: Vec<PrimSpec>, com: Vec3, mass: f32, contacts: &[Vec3], radius: f32) -> Result<Self> {
        let solid = Solid::from_prims(&prims).map_err(anyhow::Error::msg)?;
        Ok(Self::from_solid("synthetic", "synthetic", solid, Some(prims), com, mass, contacts, radius))
    }

    /// An in-memory object from a solid (10 000 seeded surface samples).
    #[allow(clippy::too_many_arguments)]
    pub fn from_solid(
        id: &str,
        category: &str,
        solid: Solid,
        prims: Option<Vec<PrimSpec>>,
        com: Vec3,
        mass: f32,
        contacts: &[Vec3],
        radius: f32,
    ) -> Self {
        let mut rng = partialbigrasp_data::rng::Rng::new(7, 7);
        let surface: Vec<Vec3> = solid.sample_surface(&mut rng, 10_000).into_iter().map(|s| s.0).collect();
        let positive = positives(&surface, contacts, radius);
        let force = ForceConfig::default();
        Self {
            id: id.into(),
            category: category.into(),
            mesh: solid.trimesh(),
            solid,
            prims,
            com,
            mass,
            friction: force.friction as f32,
            gripper: GripperConfig::default(),
            force,
            surface,
            positive,
        }
    }

    /// Number of graspability-positive surface points.
    pub fn n_positive(&self) -> usize {
        self.positive.iter().filter(|&&p| p).count()
    }
}

/// `points[i]` has a contact within `radius` (uniform grid, cell = radius).
pub fn positives(points: &[Vec3], contacts: &[Vec3], radius: f32) -> Vec<bool> {
    use std::collections::HashMap;
    let key = |p: Vec3| ((p.x / radius).floor() as i64, (p.y / radius).floor() as i64, (p.z / radius).floor() as i64);
    let mut grid: HashMap<(i64, i64, i64), Vec<Vec3>> = HashMap::new();
    for &c in contacts {
        grid.entry(key(c)).or_default().push(c);
    }
    let r2 = radius * radius;
    points
        .iter()
        .map(|&p| {
            let (x, y, z) = key(p);
            (-1..=1).any(|dx| {
                (-1..=1).any(|dy| {
                    (-1..=1).any(|dz| grid.get(&(x + dx, y + dy, z + dz)).is_some_and(|v| v.iter().any(|c| c.distance_squared(p) <= r2)))
                })
            })
        })
        .collect()
}

/// The dataset's own FC-positive pairs visible in a view (poses), for the
/// scorer check: scored like a method, they should pass FC almost always.
pub fn label_pairs(obj_dir: &Path, view: usize, max: usize) -> Result<Vec<(Mat4, Mat4)>> {
    let gb = std::fs::read(obj_dir.join("grasps.safetensors"))?;
    let gst = SafeTensors::deserialize(&gb)?;
    let poses = mats(&f32s(&gst, "grasps")?);
    let pt = gst.tensor("pairs").context("pairs")?;
    let pairs: Vec<i64> = pt.data().chunks_exact(8).map(|b| i64::from_le_bytes(b.try_into().unwrap())).collect();
    let fc = u8s(&gst, "pair_fc")?;
    let vb = std::fs::read(obj_dir.join("views").join(format!("view_{view:03}.safetensors")))?;
    let vst = SafeTensors::deserialize(&vb)?;
    let vis = u8s(&vst, "pair_visible")?;
    Ok(pairs
        .chunks_exact(2)
        .enumerate()
        .filter(|(k, _)| fc[*k] == 1 && vis[*k] == 1)
        .take(max)
        .map(|(_, p)| (poses[p[0] as usize], poses[p[1] as usize]))
        .collect())
}

/// One view's input: the partial cloud (world frame) and its camera.
pub struct View {
    /// View index.
    pub index: usize,
    /// Partial cloud (world, m).
    pub cloud: Vec<[f32; 3]>,
    /// Camera → world.
    pub cam_to_world: Mat4,
}

impl View {
    /// Loads `objects/<id>/views/view_VVV.safetensors`.
    pub fn load(obj_dir: &Path, index: usize) -> Result<Self> {
        let p = obj_dir.join("views").join(format!("view_{index:03}.safetensors"));
        let b = std::fs::read(&p).with_context(|| format!("reading {}", p.display()))?;
        let st = SafeTensors::deserialize(&b)?;
        let cloud = f32s(&st, "cloud")?.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        let cam_to_world = mats(&f32s(&st, "camera_pose")?)[0];
        Ok(Self { index, cloud, cam_to_world })
    }
}
