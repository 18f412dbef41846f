//! Stage 2 by steps: the dual-grasp critic's BCE on visible pairs, pos/neg
//! balanced, order swapped with p = 0.5 (stage 2 by epochs: [`super::epochs`]).

use burn::tensor::Tensor;
use glam::Vec3;
use partialbigrasp::model::config::Config;

use super::config::TrainConfig;
use super::loss::{bce_logits, to_vec};
use crate::data::{Dataset, View};
use crate::model::Model;
use crate::rng::Rng;
use crate::weights_io::Canon;

/// Stage 2 loss (critic BCE) on a batch with its frozen `planes`; returns (loss, accuracy).
#[allow(clippy::too_many_arguments)]
pub fn stage2_loss(
    model: &Model,
    planes: Tensor<4>,
    cfg: &Config,
    tc: &TrainConfig,
    canon: &Canon,
    ds: &Dataset,
    views: &[&View],
    rng: &mut Rng,
) -> Option<(Tensor<1>, f32)> {
    let mut poses = Vec::new();
    let mut pb = Vec::new();
    let (mut a, mut b, mut y) = (Vec::new(), Vec::new(), Vec::new());
    for (bi, v) in views.iter().enumerate() {
        if v.pairs_pos.is_empty() || v.pairs_neg.is_empty() {
            continue;
        }
        let obj = &ds.objects[v.object];
        for (list, label) in [(&v.pairs_pos, 1.0f32), (&v.pairs_neg, 0.0)] {
            for _ in 0..tc.n_pairs {
                let pr = obj.pairs[list[rng.below(list.len())]];
                let (i, j) = (poses.len(), poses.len() + 1);
                poses.push(obj.grasps[pr[0]]);
                poses.push(obj.grasps[pr[1]]);
                pb.push(bi);
                pb.push(bi);
                if rng.chance(0.5) {
                    a.push(j);
                    b.push(i);
                } else {
                    a.push(i);
                    b.push(j);
                }
                y.push(label);
            }
        }
    }
    if y.is_empty() {
        return None;
    }
    let centers: Vec<Vec3> = views.iter().map(|v| v.center).collect();
    let desc = model.critic.descriptors(&planes, &poses, &pb, &centers, &canon.critic_points, cfg.scene_size);
    let logits = model.critic.pair_logits(&desc, &a, &b);
    let lv = to_vec(logits.clone());
    let acc = lv.iter().zip(&y).filter(|(l, t)| (**l >= 0.0) == (**t == 1.0)).count() as f32 / y.len() as f32;
    Some((bce_logits(logits, &y), acc))
}
