//! Evaluator for PartialBiGrasp (SPEC §9, issue 6): runs the engine (or the
//! analytic baseline) on every view of a split and scores each predicted pair
//! on the true object — FC%, PC%, coverage and simulated grasp success — then
//! aggregates runs into the paper's Table 1 / Table 2 layout.
//!
//! Modules: [`data`] reads the generator's files; [`score`] FC / PC /
//! coverage; [`sim`] the rapier3d lift-and-hold trial (GS%); [`baseline`]
//! antipodal sampling on the partial cloud; [`run`] the per-view records
//! (JSONL); [`ceiling`] every candidate pair on the true object against the
//! critic's ranking; [`report`] the tables; [`sweep`] offline re-validation over a threshold grid;
//! [`draw`] the pictures.
#![warn(missing_docs)]

pub mod baseline;
pub mod ceiling;
pub mod data;
pub mod draw;
pub mod report;
pub mod run;
pub mod score;
pub mod sim;
pub mod sweep;
