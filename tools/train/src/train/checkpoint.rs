//! Where a run is ([`State`]) and its checkpoint: the model, the optimizer
//! state keyed by the model's parameter ids (an exact resume) and
//! `state.json`; the [`Interrupted`] error of a requested stop.

use std::path::Path;

use anyhow::Result;
use burn::module::Module;
use burn::optim::{AdamConfig, ModuleOptimizer};
use burn::tensor::Tensor;
use partialbigrasp::model::config::Config;
use serde::{Deserialize, Serialize};

use crate::model::Model;
use crate::weights_io::save_dir;

/// Where a run writes: `out/` gets the model dir, `out/logs/stage{k}.csv|png`,
/// `out/checkpoint/` (model + `state.json`).
#[derive(Serialize, Deserialize, Debug, Clone, Default, PartialEq)]
pub struct State {
    /// Stage being trained (1..=3).
    pub stage: usize,
    /// Steps done in that stage.
    pub step: usize,
    /// Wall time per stage so far (s).
    pub seconds: [f64; 3],
    /// Last running losses per stage.
    pub final_loss: [f32; 3],
    /// Process CPU time per stage so far (s; user + system, every thread, evals included).
    #[serde(default)]
    pub cpu_seconds: [f64; 3],
    /// The model's parameter ids in visiting order when the checkpoint was
    /// written: the keys of the saved optimizer state (`checkpoint/optim.bpk`),
    /// given back to the reloaded model on resume ([`with_param_ids`]).
    #[serde(default)]
    pub param_ids: Vec<u64>,
}

impl State {
    /// The start of stage `stage`.
    pub fn at_stage(stage: usize) -> Self {
        Self { stage, ..Self::default() }
    }
}

struct IdList(Vec<u64>);

impl burn::module::ModuleVisitor for IdList {
    fn visit_float<const D: usize>(&mut self, p: &burn::module::Param<Tensor<D>>) {
        self.0.push(p.id.val());
    }
}

struct SetIds<'a>(&'a [u64], usize);

impl burn::module::ModuleMapper for SetIds<'_> {
    fn map_float<const D: usize>(&mut self, mut p: burn::module::Param<Tensor<D>>) -> burn::module::Param<Tensor<D>> {
        if let Some(&id) = self.0.get(self.1) {
            p.id = burn::module::ParamId::from(id);
        }
        self.1 += 1;
        p
    }
}

/// The parameter ids of `model` in visiting order.
pub fn param_ids(model: &Model) -> Vec<u64> {
    let mut v = IdList(Vec::new());
    model.visit(&mut v);
    v.0
}

/// `model` with the ids of its parameters set to `ids` (visiting order), so
/// that an optimizer state saved for the model that had them applies to it.
pub fn with_param_ids(model: Model, ids: &[u64]) -> Result<Model> {
    let n = param_ids(&model).len();
    anyhow::ensure!(n == ids.len(), "the checkpoint's state names {} parameters, the model has {n}", ids.len());
    let mut m = SetIds(ids, 0);
    Ok(model.map(&mut m))
}

/// A stop was requested (SIGINT / SIGTERM): the run wrote its checkpoint at
/// the end of the step it was in and returned this error. `--resume` goes on
/// from `step` of `stage` (stage 2 by epochs restarts its epochs; the stage-1
/// checkpoint before it is kept).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Interrupted {
    /// Stage the run was in.
    pub stage: usize,
    /// Steps of that stage done and checkpointed.
    pub step: usize,
}

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "stopped on request in stage {} after step {} (checkpointed; --resume goes on from there)", self.stage, self.step)
    }
}

impl std::error::Error for Interrupted {}

/// Writes `dir/checkpoint`: the model, the optimizer state of the stage in
/// progress (`optim.bpk`; none at a stage boundary, where the next stage
/// starts a fresh Adam) and `state.json` (written last) with the model's
/// parameter ids that key the optimizer state.
pub fn write_ckpt(dir: &Path, cfg: &Config, model: &Model, st: &State, optim: Option<&ModuleOptimizer>) -> Result<()> {
    let ck = dir.join("checkpoint");
    save_dir(&ck, cfg, model)?;
    let op = ck.join("optim.bpk");
    let mut st = st.clone();
    match optim {
        Some(o) => {
            o.save(&op).map_err(|e| anyhow::anyhow!("writing {}: {e:?}", op.display()))?;
            st.param_ids = param_ids(model);
        }
        None => {
            if op.exists() {
                std::fs::remove_file(&op)?;
            }
            st.param_ids.clear();
        }
    }
    std::fs::write(ck.join("state.json"), serde_json::to_string_pretty(&st)?)?;
    Ok(())
}

/// Adam for `stage`; when `st` is inside that stage and the checkpoint in
/// `out` holds its optimizer state, that state, with `model`'s parameter ids
/// set to the ones it is keyed by (an exact resume). A resume without the
/// state says so: Adam's moments then restart.
pub(super) fn stage_optimizer(out: &Path, stage: usize, st: &State, model: Model) -> Result<(Model, ModuleOptimizer)> {
    let optim = AdamConfig::new().init();
    if st.stage != stage || st.step == 0 {
        return Ok((model, optim));
    }
    let op = out.join("checkpoint").join("optim.bpk");
    if !op.exists() || st.param_ids.is_empty() {
        eprintln!(
            "warning: resuming stage {stage} at step {} without an optimizer state ({} missing): Adam's moments restart, the resume is not exact",
            st.step,
            op.display()
        );
        return Ok((model, optim));
    }
    let model = with_param_ids(model, &st.param_ids)?;
    let optim = optim.load(&op).map_err(|e| anyhow::anyhow!("reading {}: {e:?}", op.display()))?;
    Ok((model, optim))
}
