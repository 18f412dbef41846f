//! Views, labels, files and mesh import, end to end on small cases.

use glam::{DVec3, Mat3, Vec3};
use partialbigrasp::geometry::camera::look_at;
use partialbigrasp::geometry::gripper::GripperConfig;
use partialbigrasp_data::dataset::{generate_object, GenConfig, Source};
use partialbigrasp_data::grasps::{sample_grasps, GraspConfig};
use partialbigrasp_data::labels::{label_view, LabelConfig};
use partialbigrasp_data::mesh_import::from_soup;
use partialbigrasp_data::objects::build;
use partialbigrasp_data::rng::Rng;
use partialbigrasp_data::solid::{PrimSpec, Solid};
use partialbigrasp_data::views::{render_from, ViewConfig};
use safetensors::{Dtype, SafeTensors};

fn cube() -> Solid {
    Solid::from_prims(&[PrimSpec::Cuboid { center: [0.0, 0.0, 0.2], half_extents: [0.2; 3], rotation: [0.0, 0.0, 0.0, 1.0] }]).unwrap()
}

fn clean_view() -> ViewConfig {
    ViewConfig { noise_k: 0.0, grazing_cos: 0.0, grazing_soft: 0.0, edge_drop: 0.0, random_drop: 0.0, ..ViewConfig::default() }
}

#[test]
fn noise_free_depth_matches_the_geometry() {
    let s = cube();
    let cam = look_at(Vec3::new(2.0, 0.0, 0.2), Vec3::new(0.0, 0.0, 0.2), Vec3::Z).unwrap();
    let v = render_from(&s, &clean_view(), cam, &mut Rng::new(0, 0));
    let (w, h) = (v.k.width as usize, v.k.height as usize);
    let centre = v.depth[(h / 2) * w + w / 2];
    assert!((centre - 1.8).abs() < 1e-4, "centre depth {centre}");
    assert_eq!(v.mask[(h / 2) * w + w / 2], 255);
    assert!(v.cloud.len() > 1000, "{} points", v.cloud.len());
    for p in &v.cloud {
        assert!((p.x - 0.2).abs() < 1e-4, "point {p} not on the +x face");
    }
    // the floor is seen but is not in the mask / cloud
    let floor_px = (0..w * h).filter(|&i| v.depth[i] > 0.0 && v.mask[i] == 0).count();
    assert!(floor_px > 0);
    // the object's silhouette is 0.4 m at 1.8 m: 0.4 / 1.8 * fx pixels wide
    let row: usize = (0..w).filter(|&i| v.mask[(h / 2) * w + i] == 255).count();
    let expect = 0.4 / 1.8 * v.k.fx;
    assert!((row as f32 - expect).abs() <= 2.0, "{row} vs {expect}");
}

#[test]
fn d455_noise_grows_with_distance() {
    let s = cube();
    let cfg = ViewConfig { grazing_cos: 0.0, grazing_soft: 0.0, edge_drop: 0.0, random_drop: 0.0, ..ViewConfig::default() };
    let mut sd = Vec::new();
    for d in [1.2f32, 2.4] {
        let cam = look_at(Vec3::new(0.2 + d, 0.0, 0.2), Vec3::new(0.0, 0.0, 0.2), Vec3::Z).unwrap();
        let v = render_from(&s, &cfg, cam, &mut Rng::new(1, 0));
        let e: Vec<f32> = v.cloud.iter().map(|p| p.x - 0.2).collect();
        let var = e.iter().map(|x| x * x).sum::<f32>() / e.len() as f32;
        sd.push(var.sqrt());
        let want = cfg.noise_k * d * d;
        assert!((var.sqrt() - want).abs() < 0.25 * want, "σ at {d} m: {} vs {want}", var.sqrt());
    }
    assert!(sd[1] > 3.0 * sd[0]);
}

#[test]
fn labels_agree_with_brute_force_checks() {
    let gripper = GripperConfig::default();
    let mut rng = Rng::new(5, 1);
    let solid = Solid::from_prims(&build("crate", &mut rng).unwrap()).unwrap();
    let grasps = sample_grasps(&solid, &gripper, &GraspConfig::default(), &mut rng);
    assert!(grasps.len() > 20);
    let pairs: Vec<[usize; 2]> = (0..grasps.len() - 1).map(|i| [i, i + 1]).collect();
    let cam = look_at(Vec3::new(1.2, 0.8, 1.3), Vec3::new(0.0, 0.0, 0.15), Vec3::Z).unwrap();
    let view = render_from(&solid, &ViewConfig::default(), cam, &mut rng);
    let surface: Vec<Vec3> = solid.sample_surface(&mut rng, 5000).into_iter().map(|s| s.0).collect();
    let cfg = LabelConfig { n_occ: 4000, n_local: 8, k_local: 256, ..LabelConfig::default() };
    let lab = label_view(&solid, &grasps, &pairs, &view.cloud, &surface, gripper.depth, &cfg, &mut rng);
    let near = |c: Vec3| view.cloud.iter().map(|p| p.distance(c)).fold(f32::INFINITY, f32::min);
    for (g, gr) in grasps.iter().enumerate() {
        let vis = (near(gr.contacts[0]) <= 0.005) || (near(gr.contacts[1]) <= 0.005);
        assert_eq!(lab.grasp_visible[g] == 1, vis, "grasp {g}");
    }
    for (p, [a, b]) in pairs.iter().enumerate() {
        assert_eq!(lab.pair_visible[p], lab.grasp_visible[*a] & lab.grasp_visible[*b]);
    }
    let contacts: Vec<Vec3> = grasps.iter().flat_map(|g| g.contacts).collect();
    let (mut npos, mut nneg) = (0, 0);
    for (i, p) in view.cloud.iter().enumerate() {
        let d = contacts.iter().map(|c| c.distance(*p)).fold(f32::INFINITY, f32::min);
        match lab.gsp_labels[i] {
            1 => {
                npos += 1;
                assert!(d <= 0.005 + 1e-6, "positive {d} m from a contact");
            }
            0 => {
                nneg += 1;
                assert!(d > 0.029, "negative only {d} m from a contact");
            }
            _ => assert!(d > 0.005 - 1e-6 && d <= 0.0305),
        }
    }
    assert!(npos > 0 && nneg > 0, "{npos} positives, {nneg} negatives");
    // occupancy: half uniform in the 1.6 m cube around the cloud centre, the rest near the surface
    let half = 0.5 * cfg.scene_size;
    let inside = lab.occ_labels.iter().filter(|&&l| l == 1).count();
    assert!(inside > 200 && inside < 3000, "{inside} occupied of {}", lab.occ_labels.len());
    for p in lab.occ_points.iter().step_by(2) {
        assert!((*p - lab.center).abs().max_element() <= half + 1e-5);
    }
    // local queries are in the crop cube; the crop's occupied points are really inside the object
    let hc = 0.5 * cfg.crop_size;
    assert!(!lab.local_poses.is_empty());
    let k = cfg.k_local;
    for (l, pose) in lab.local_poses.iter().enumerate() {
        let r = Mat3::from_mat4(*pose);
        let c = pose.w_axis.truncate() + (gripper.depth - cfg.crop_back) * r.y_axis;
        let mut occ = 0;
        for q in 0..k {
            let pl = lab.local_points[l * k + q];
            assert!(pl.abs().max_element() <= hc + 1e-6);
            let world = c + r * pl;
            if lab.local_labels[l * k + q] == 1 {
                occ += 1;
                assert!(solid.distance_to_surface(world) < 0.05 || solid.contains(world));
            }
        }
        assert!(occ > 0, "crop {l} around a visible grasp has no occupied query");
    }
}

fn shape(st: &SafeTensors, name: &str, dt: Dtype) -> Vec<usize> {
    let t = st.tensor(name).unwrap_or_else(|_| panic!("missing {name}"));
    assert_eq!(t.dtype(), dt, "{name}");
    t.shape().to_vec()
}

fn f32s(st: &SafeTensors, name: &str) -> Vec<f32> {
    st.tensor(name).unwrap().data().chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect()
}

#[test]
fn generated_files_hold_the_documented_tensors() {
    let dir = std::env::temp_dir().join(format!("pbg-data-test-{}", std::process::id()));
    let mut rng = Rng::new(9, 9);
    let prims = build("stool", &mut rng).unwrap();
    let mut cfg = GenConfig::default();
    cfg.grasp.n_pairs = 150;
    cfg.label.n_occ = 2000;
    let sum = generate_object("obj_t", &dir, Source::Prims { category: "stool".into(), prims }, 1, 9, 0, &cfg).unwrap();
    assert!(sum.n_grasps > 10 && sum.n_pairs > 10);
    let b = std::fs::read(dir.join("grasps.safetensors")).unwrap();
    let st = SafeTensors::deserialize(&b).unwrap();
    let g = sum.n_grasps;
    let p = sum.n_pairs;
    assert_eq!(shape(&st, "grasps", Dtype::F32), [g, 4, 4]);
    assert_eq!(shape(&st, "contacts", Dtype::F32), [g, 2, 3]);
    assert_eq!(shape(&st, "normals", Dtype::F32), [g, 2, 3]);
    assert_eq!(shape(&st, "widths", Dtype::F32), [g]);
    assert_eq!(shape(&st, "pairs", Dtype::I64), [p, 2]);
    assert_eq!(shape(&st, "pair_fc", Dtype::U8), [p]);
    assert_eq!(shape(&st, "pair_residual", Dtype::F32), [p]);
    assert_eq!(shape(&st, "pair_forces", Dtype::F32), [p, 4, 3]);
    assert_eq!(shape(&st, "pair_hull_fc", Dtype::U8), [p]);
    assert_eq!(shape(&st, "pair_epsilon", Dtype::F32), [p]);
    // poses are rows-major rigid transforms putting contact 0 at t + R(-w/2, d, 0)
    let poses = f32s(&st, "grasps");
    let contacts = f32s(&st, "contacts");
    let widths = f32s(&st, "widths");
    let depth = cfg.gripper.depth;
    for i in 0..g {
        let m = &poses[16 * i..16 * i + 16];
        let r = |a: usize, b: usize| m[4 * a + b];
        let local = Vec3::new(-0.5 * widths[i], depth, 0.0);
        let world = Vec3::new(
            r(0, 0) * local.x + r(0, 1) * local.y + r(0, 2) * local.z + r(0, 3),
            r(1, 0) * local.x + r(1, 1) * local.y + r(1, 2) * local.z + r(1, 3),
            r(2, 0) * local.x + r(2, 1) * local.y + r(2, 2) * local.z + r(2, 3),
        );
        let c0 = Vec3::new(contacts[6 * i], contacts[6 * i + 1], contacts[6 * i + 2]);
        assert!(world.distance(c0) < 1e-4, "grasp {i}: {world} vs {c0}");
        assert_eq!(m[12..16], [0.0, 0.0, 0.0, 1.0]);
    }
    let fc = st.tensor("pair_fc").unwrap().data().to_vec();
    let res = f32s(&st, "pair_residual");
    for k in 0..p {
        assert_eq!(fc[k] == 1, res[k] < 1e-5, "pair {k}: fc {} residual {}", fc[k], res[k]);
    }
    let vb = std::fs::read(dir.join("views/view_000.safetensors")).unwrap();
    let vs = SafeTensors::deserialize(&vb).unwrap();
    let n = shape(&vs, "cloud", Dtype::F32)[0];
    assert!(n > 100);
    assert_eq!(shape(&vs, "cloud_normals", Dtype::F32), [n, 3]);
    assert_eq!(shape(&vs, "depth_mm", Dtype::U16), [240, 320]);
    assert_eq!(shape(&vs, "mask", Dtype::U8), [240, 320]);
    assert_eq!(shape(&vs, "camera_k", Dtype::F32), [3, 3]);
    assert_eq!(shape(&vs, "camera_pose", Dtype::F32), [4, 4]);
    assert_eq!(shape(&vs, "grasp_visible", Dtype::U8), [g]);
    assert_eq!(shape(&vs, "contact_visible", Dtype::U8), [g, 2]);
    assert_eq!(shape(&vs, "pair_visible", Dtype::U8), [p]);
    assert_eq!(shape(&vs, "gsp_labels", Dtype::U8), [n]);
    assert_eq!(shape(&vs, "gsp_map", Dtype::F32), [n]);
    assert_eq!(shape(&vs, "occ_points", Dtype::F32), [2000, 3]);
    assert_eq!(shape(&vs, "occ_labels", Dtype::U8), [2000]);
    let l = shape(&vs, "local_grasp_index", Dtype::I64)[0];
    assert_eq!(shape(&vs, "local_poses", Dtype::F32), [l, 4, 4]);
    assert_eq!(shape(&vs, "local_points", Dtype::F32), [l, 512, 3]);
    assert_eq!(shape(&vs, "local_labels", Dtype::U8), [l, 512]);
    let obj: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("object.json")).unwrap()).unwrap();
    assert_eq!(obj["category"], "stool");
    assert_eq!(obj["mass"], 6.0);
    assert_eq!(obj["center_of_mass"].as_array().unwrap().len(), 3);
    assert!(obj["friction"].as_f64().unwrap() > 0.39);
    for f in ["mesh.obj", "views/view_000_depth.png", "views/view_000_mask.png", "views/view_000_rgb.png", "views/view_000_camera.json"] {
        assert!(dir.join(f).exists(), "{f} missing");
    }
    let depth = image::open(dir.join("views/view_000_depth.png")).unwrap();
    assert_eq!(depth.color(), image::ColorType::L16);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn imported_mesh_plate_gives_grasps_across_its_thickness() {
    // closed 0.4 × 0.3 × 0.02 plate as a triangle soup in mm
    let (x, y, z) = (400.0, 300.0, 20.0);
    let v: Vec<DVec3> = (0..8)
        .map(|i| DVec3::new(if i & 1 == 0 { 0.0 } else { x }, if i & 2 == 0 { 0.0 } else { y }, if i & 4 == 0 { 0.0 } else { z }))
        .collect();
    let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    let f: Vec<[u32; 3]> = quads.iter().flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]).collect();
    let (mv, mf) = from_soup(v, f, "mm", false).unwrap();
    let solid = Solid::from_mesh(mv, mf).unwrap();
    assert!(solid.contains(Vec3::new(0.0, 0.0, 0.01)));
    assert!(!solid.contains(Vec3::new(0.0, 0.0, 0.03)));
    let sp = solid.spans(Vec3::new(0.0, 0.0, 1.0), -Vec3::Z, 5.0);
    assert_eq!(sp.len(), 1);
    assert!((sp[0].t_in - 0.98).abs() < 1e-4 && (sp[0].t_out - 1.0).abs() < 1e-4);
    assert!((sp[0].n_in - Vec3::Z).length() < 1e-4 && (sp[0].n_out + Vec3::Z).length() < 1e-4);
    let gripper = GripperConfig::default();
    let cfg = GraspConfig { floor: false, ..GraspConfig::default() };
    let grasps = sample_grasps(&solid, &gripper, &cfg, &mut Rng::new(2, 2));
    assert!(grasps.len() > 20, "{} grasps", grasps.len());
    for g in &grasps {
        assert!((g.width - 0.02).abs() < 1e-3, "width {}", g.width);
    }
}

#[test]
fn same_seed_same_files() {
    let base = std::env::temp_dir().join(format!("pbg-data-det-{}", std::process::id()));
    let mut cfg = GenConfig::default();
    cfg.grasp.n_pairs = 100;
    cfg.grasp.n_surface = 1500;
    cfg.label.n_occ = 1000;
    let mut out = Vec::new();
    for run in 0..2 {
        let dir = base.join(format!("run{run}"));
        let prims = build("toolbox", &mut Rng::new(4, 4)).unwrap();
        generate_object("obj", &dir, Source::Prims { category: "toolbox".into(), prims }, 1, 4, 4, &cfg).unwrap();
        out.push((std::fs::read(dir.join("grasps.safetensors")).unwrap(), std::fs::read(dir.join("views/view_000.safetensors")).unwrap()));
    }
    assert!(out[0].0 == out[1].0, "grasps.safetensors differs between runs");
    assert!(out[0].1 == out[1].1, "view_000.safetensors differs between runs");
    std::fs::remove_dir_all(&base).ok();
}
