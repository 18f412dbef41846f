//! The three training stages of SPEC §8 / paper §4.1 and Appendix B:
//!
//! 1. `global` encoder + decoder + grasp heads: occupancy BCE, balanced
//!    graspability BCE, control-point L1 (min over the GT grasps at that
//!    contact) and offset L1, pose terms only at positive contacts;
//! 2. dual-grasp critic on visible pairs, pos/neg balanced, order swapped
//!    with p = 0.5, global frozen;
//! 3. `local` encoder + decoder on local occupancy around true and perturbed
//!    grasps, global frozen (with or without the residual).
//!
//! Adam; every step draws its batch from an RNG seeded by (seed, stage,
//! step), so a run resumed from a checkpoint continues the same sequence.
//!
//! - [`config`]: the recipe ([`config::TrainConfig`]: steps, batch, learning rates, augmentation, shards).
//! - [`loss`]: BCE with logits (plain, per item, weighted) and the tensor read-backs of the losses.
//! - [`stage1`], [`stage2`], [`stage3`]: each stage's batch loss (stage 1 with its
//!   occupancy-query mix and yaw / mirror augmentation).
//! - [`batch`]: one shard's batch of a step, drawn from its seeded RNG, and where
//!   stages 2–3 get their frozen planes ([`batch::Frozen`]).
//! - [`shards`]: a step's gradients, the batch split into data-parallel shards on threads.
//! - [`epochs`]: stage 2 by epochs with early stopping on val AP.
//! - [`checkpoint`]: the run's [`checkpoint::State`], checkpoints with the optimizer
//!   state (exact resume), and the [`checkpoint::Interrupted`] stop.
//! - [`stages`]: the loop over the stages (logs, plots, periodic checkpoints,
//!   the hook) and the throughput bench.

pub mod batch;
pub mod checkpoint;
pub mod config;
pub mod epochs;
pub mod loss;
pub mod shards;
pub mod stage1;
pub mod stage2;
pub mod stage3;
pub mod stages;

#[cfg(test)]
pub(crate) mod tests;
