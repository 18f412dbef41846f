//! DG16M-style dual-arm grasp dataset generator for PartialBiGrasp (SPEC §6–7).
#![warn(missing_docs)]
//!
//! Modules in pipeline order: [`objects`] (procedural categories) and
//! [`mesh_import`] (OBJ/STL) give a [`solid::Solid`]; [`grasps`] samples
//! antipodal grasps and candidate pairs; [`force`] labels pairs with DG16M's
//! SOCP force test (and a wrench-hull second opinion); [`views`] renders
//! depth views; [`labels`] computes the per-view labels; [`dataset`] writes
//! the files; [`plan`] says which objects a dataset (or one shard of it)
//! holds; [`show`] draws a view with its labels; [`contact`] measures where
//! the fingers of predicted grasps land on a learned field against the solid
//! (the trainer's and the evaluator's contact-geometry metric); [`pair_dump`]
//! is the labelled candidate pairs the pair ranker learns from, and
//! [`ranking`] the ranking metrics (precision@k, average precision).

pub mod contact;
pub mod dataset;
pub mod force;
pub mod grasps;
pub mod io;
pub mod labels;
pub mod mesh_import;
pub mod objects;
pub mod pair_dump;
pub mod plan;
pub mod primitive;
pub mod ranking;
pub mod rng;
pub mod show;
pub mod solid;
pub mod views;
