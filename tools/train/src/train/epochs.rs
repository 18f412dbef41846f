//! Stage 2 by epochs (issue 10): every unique visible pair once per epoch,
//! class-weighted, planes cached, the critic with the best per-view val AP kept.

use std::io::Write;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::Result;
use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::Device;
use glam::Vec3;
use partialbigrasp::model::config::Config;

use super::checkpoint::Interrupted;
use super::config::TrainConfig;
use super::loss::{bce_logits_weighted, scalar, to_vec};
use crate::data::Dataset;
use crate::inputs::PlaneCache;
use crate::model::Model;
use crate::rng::Rng;
use crate::weights_io::Canon;

/// Stage 2 by epochs (`TrainConfig::critic_epochs`): every unique visible
/// pair of every training view once per epoch, class-weighted, planes from a
/// cache; after each epoch the per-view critic AP on `val` decides which
/// critic is kept and when to stop. Writes `logs/stage2.csv` (per step) and
/// `logs/stage2_epochs.csv`; returns the best model, wall seconds and the
/// final running loss. When `stop` becomes true it returns [`Interrupted`]
/// before the next step (the epochs are not checkpointed).
#[allow(clippy::too_many_arguments)]
pub fn train_critic_epochs(
    mut model: Model,
    cfg: &Config,
    tc: &TrainConfig,
    canon: &Canon,
    ds: &Dataset,
    val: &Dataset,
    logs: &Path,
    dev: &Device,
    stop: &AtomicBool,
) -> Result<(Model, f64, f32)> {
    let t0 = Instant::now();
    let frozen = model.global.valid();
    let cache = PlaneCache::build(&frozen, cfg, &ds.views, 8, dev);
    let vcache = PlaneCache::build(&frozen, cfg, &val.views, 8, dev);
    let mut items: Vec<(usize, usize, bool)> = Vec::new();
    for (vi, v) in ds.views.iter().enumerate() {
        items.extend(v.pairs_pos.iter().map(|&p| (vi, p, true)));
        items.extend(v.pairs_neg.iter().map(|&p| (vi, p, false)));
    }
    let npos = items.iter().filter(|x| x.2).count().max(1);
    let nneg = (items.len() - npos).max(1);
    let (w_pos, w_neg) = (items.len() as f32 / (2.0 * npos as f32), items.len() as f32 / (2.0 * nneg as f32));
    let per_epoch = items.len().div_ceil(tc.critic_batch.max(1));
    let sched = TrainConfig { steps: [0, per_epoch * tc.critic_epochs, 0], ..tc.clone() };
    eprintln!(
        "stage 2 by epochs: {} unique pairs ({npos} positive) over {} views, {per_epoch} steps per epoch, planes cached in {:.1} s",
        items.len(),
        ds.views.len(),
        t0.elapsed().as_secs_f64()
    );
    let mut csv = std::fs::File::create(logs.join("stage2.csv"))?;
    writeln!(csv, "step,loss,acc,seconds")?;
    let mut ecsv = std::fs::File::create(logs.join("stage2_epochs.csv"))?;
    writeln!(ecsv, "epoch,val_ap,val_ap_per_view,seconds")?;
    let (ap0, apv0) = crate::metrics::critic_ap(&model, cfg, canon, val, &vcache, dev);
    writeln!(ecsv, "0,{ap0},{apv0},{:.2}", t0.elapsed().as_secs_f64())?;
    let mut best = (apv0, model.clone());
    let mut optim = AdamConfig::new().init();
    let (mut step, mut since, mut run_loss) = (0usize, 0usize, None::<f32>);
    for epoch in 1..=tc.critic_epochs {
        Rng::new(tc.seed, 2 << 32 | epoch as u64).shuffle(&mut items);
        let mut rng = Rng::new(tc.seed, 3 << 32 | epoch as u64);
        for chunk in items.chunks(tc.critic_batch.max(1)) {
            if stop.load(Ordering::SeqCst) {
                return Err(Interrupted { stage: 2, step: 0 }.into());
            }
            let mut uniq: Vec<usize> = chunk.iter().map(|x| x.0).collect();
            uniq.sort_unstable();
            uniq.dedup();
            let planes = cache.planes(&uniq, dev);
            let centers: Vec<Vec3> = uniq.iter().map(|&i| ds.views[i].center).collect();
            let (mut poses, mut pb, mut a, mut b, mut y, mut w) = (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
            for &(vi, p, lab) in chunk {
                let bi = uniq.binary_search(&vi).expect("in uniq");
                let obj = &ds.objects[ds.views[vi].object];
                let pr = obj.pairs[p];
                let (i, j) = (poses.len(), poses.len() + 1);
                poses.extend([obj.grasps[pr[0]], obj.grasps[pr[1]]]);
                pb.extend([bi, bi]);
                let (x, z) = if rng.chance(0.5) { (j, i) } else { (i, j) };
                a.push(x);
                b.push(z);
                y.push(lab as u8 as f32);
                w.push(if lab { w_pos } else { w_neg });
            }
            let desc = model.critic.descriptors(&planes, &poses, &pb, &centers, &canon.critic_points, cfg.scene_size);
            let logits = model.critic.pair_logits(&desc, &a, &b);
            let lv = to_vec(logits.clone());
            let acc = lv.iter().zip(&y).filter(|(l, t)| (**l >= 0.0) == (**t == 1.0)).count() as f32 / y.len() as f32;
            let loss = bce_logits_weighted(logits, &y, &w);
            let v = scalar(&loss);
            run_loss = Some(run_loss.map_or(v, |r| 0.98 * r + 0.02 * v));
            let grads = GradientsParams::from_grads(loss.backward(), &model);
            model = optim.step(sched.lr_at(2, step), model, grads);
            writeln!(csv, "{step},{v},{acc},{:.2}", t0.elapsed().as_secs_f64())?;
            step += 1;
        }
        let (ap, apv) = crate::metrics::critic_ap(&model, cfg, canon, val, &vcache, dev);
        writeln!(ecsv, "{epoch},{ap},{apv},{:.2}", t0.elapsed().as_secs_f64())?;
        eprintln!("stage 2 epoch {epoch}: running loss {:.4}, val AP {ap:.3}, per-view AP {apv:.3}", run_loss.unwrap_or(f32::NAN));
        if apv > best.0 {
            best = (apv, model.clone());
            since = 0;
        } else {
            since += 1;
            if since >= tc.critic_patience {
                eprintln!("stage 2: no better per-view AP for {since} epochs, keeping epoch {}", epoch - since);
                break;
            }
        }
    }
    drop(csv);
    crate::plot::plot_csv(&logs.join("stage2.csv"), &logs.join("stage2.png"))?;
    Ok((best.1, t0.elapsed().as_secs_f64(), run_loss.unwrap_or(0.0)))
}
