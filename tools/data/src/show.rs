//! `show`: draws a view with its partial cloud (coloured by graspability
//! label) and a few force-test positive (green) / negative (red) visible
//! pairs as gripper wireframes, for a person to check the labels.

use anyhow::Result;
use std::path::Path;

/// Draws view `view` of the object in `dir` into `out` (PNG).
pub fn show(_dir: &Path, _view: usize, _out: &Path, _pairs: usize) -> Result<()> {
    anyhow::bail!("show: not implemented yet")
}
