//! The evaluator's subcommands, one file each (its arguments and its body),
//! with what several share: [`args`] (method, view selection, model views,
//! the engine they load) and [`view`] (one view evaluated and scored).

pub mod args;
pub mod ceiling;
pub mod draw;
pub mod meshes;
pub mod occupancy;
pub mod run;
pub mod settings;
pub mod sweep;
pub mod table;
pub mod view;
