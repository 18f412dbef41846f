//! Import of real meshes (OBJ, STL).

use anyhow::{bail, Result};
use glam::Vec3;
use std::path::Path;

/// Loads a mesh, scaled to metres, checked watertight.
pub fn load(_path: &Path, _unit: &str) -> Result<(Vec<Vec3>, Vec<[u32; 3]>)> {
    bail!("mesh import: not implemented yet")
}
