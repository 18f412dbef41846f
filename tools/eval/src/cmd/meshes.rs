//! `meshes`: real OBJ / STL meshes, views rendered as the generator does, a
//! method run and scored.

use super::args::{apply_overrides, load_engine, Method, MethodArgs};
use super::view::{eval_view, log};
use anyhow::{bail, Result};
use partialbigrasp_data::force::ForceConfig;
use partialbigrasp_eval::data::Object;
use partialbigrasp_eval::run::{append, done_keys, sim_object};
use partialbigrasp_eval::sim::SimConfig;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// Mesh files.
    #[arg(long, num_args = 1.., required = true)]
    meshes: Vec<PathBuf>,
    /// Unit: m | cm | mm | auto | size=<metres> (scale the largest extent to it); append :yup for y-up files.
    #[arg(long, default_value = "auto")]
    mesh_unit: String,
    /// Views rendered per mesh.
    #[arg(long, default_value_t = 4)]
    views: usize,
    #[arg(long, default_value_t = 2026)]
    seed: u64,
    #[command(flatten)]
    m: MethodArgs,
    /// Inference overrides as for `run` (e.g. `pairing=physics`).
    #[arg(long = "set")]
    set: Vec<String>,
    #[arg(long)]
    out: PathBuf,
    /// Diagnostic: instead of scoring the method's pairs, write each view's
    /// pairing ceiling to `--out`, as `ceiling` does on a dataset: every pair of
    /// the model's candidates (refinement off, no filter) scored on the true
    /// mesh, against the model's own ranking of them; and once per mesh, in
    /// `OUT.truth.jsonl`, the ceiling of grasps sampled on the true mesh
    /// (`truth`: what a perfect candidate set could reach there).
    #[arg(long)]
    ceiling: bool,
}

pub fn run(a: Args) -> Result<()> {
    let Args { meshes, mesh_unit, views, seed, m: MethodArgs { method, model, refine, name, gs_pairs, device }, set, out, ceiling } = a;
    use partialbigrasp_data::{grasps, mesh_import, rng::Rng, solid::Solid, views as gen_views};
    if matches!(method, Method::Labels) {
        bail!("--method labels needs a dataset (use `run`)");
    }
    if ceiling && (!matches!(method, Method::Model) || refine != "none") {
        bail!("--ceiling scores the model's candidates before refinement: it needs --method model and --refine none");
    }
    let (engine, opts) = load_engine(method, &model, device, &refine)?;
    let opts = match opts {
        Some(o) if ceiling => Some(super::ceiling::ceiling_options(o, &set, false)?),
        Some(o) => Some(apply_overrides(o, &set)?),
        None => None,
    };
    let sim_cfg = SimConfig::default();
    let force = ForceConfig::default();
    let done = if ceiling { super::ceiling::ceiling_done(&out) } else { done_keys(&out)? };
    let t_all = Instant::now();
    let total = meshes.len() * views;
    let mut k = 0;
    for (mi, path) in meshes.iter().enumerate() {
        let (verts, tris) = mesh_import::load(path, &mesh_unit)?;
        let solid = Solid::from_mesh(verts, tris).map_err(anyhow::Error::msg)?;
        let mut rng = Rng::new(seed, mi as u64);
        let (_, com) = solid.volume_and_centroid(&mut rng, 40_000);
        let gripper = partialbigrasp::geometry::gripper::GripperConfig::default();
        let gs = grasps::sample_grasps(&solid, &gripper, &grasps::GraspConfig::default(), &mut rng);
        let contacts: Vec<glam::Vec3> = gs.iter().flat_map(|g| g.contacts).collect();
        let id = path.file_stem().and_then(|s| s.to_str()).unwrap_or("mesh").to_string();
        let obj = Object::from_solid(&id, "mesh", solid, None, com, 6.0, &contacts, 0.005);
        let sim = sim_object(&obj);
        if let (true, Some(o)) = (ceiling, opts.as_ref()) {
            // once per mesh, whichever of its views a resumed run still has to do (skipped when recorded)
            super::ceiling::truth_one(&obj, o.min_pair_distance, &out)?;
        }
        for v in 0..views {
            k += 1;
            let mut vr = Rng::new(seed ^ 0x5EED_0000_0000, mi as u64 * 1000 + v as u64);
            let view = gen_views::render(&obj.solid, &gen_views::ViewConfig::default(), &mut vr);
            if done.contains(&(id.clone(), v)) {
                continue;
            }
            let cloud: Vec<[f32; 3]> = view.cloud.iter().map(|p| p.to_array()).collect();
            if ceiling {
                let (Some(e), Some(o)) = (engine.as_ref(), opts.as_ref()) else { bail!("--ceiling needs a model") };
                super::ceiling::ceiling_one(e, o, &obj, &cloud, v, false, None, &out, t_all)?;
                continue;
            }
            let eye = view.cam_to_world.w_axis.truncate();
            let rec = eval_view(engine.as_ref(), None, opts.as_ref(), &obj, &sim, &force, &cloud, eye, v, &name, gs_pairs, &sim_cfg)?;
            log(k, total, &rec, t_all.elapsed().as_secs_f64());
            append(&out, &rec)?;
        }
    }
    if ceiling {
        super::ceiling::print_table([&out])?;
        super::ceiling::print_table([&super::ceiling::truth_path(&out)])?;
    }
    Ok(())
}
