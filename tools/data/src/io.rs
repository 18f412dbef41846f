//! File writers: safetensors bundles, 16-bit / 8-bit / RGB PNGs, OBJ meshes;
//! and the tensor readers the viewer and the evaluator share.

use anyhow::{Context, Result};
use glam::{Mat4, Vec3};
use partialbigrasp::geometry::se3::from_row_major;
use safetensors::tensor::{Dtype, TensorView};
use safetensors::SafeTensors;
use std::collections::{BTreeMap, HashMap};
use std::io::Write;
use std::path::Path;

/// Tensors collected for one safetensors file (little endian).
#[derive(Default)]
pub struct Tensors {
    items: Vec<(String, Dtype, Vec<usize>, Vec<u8>)>,
}

impl Tensors {
    /// Adds an f32 tensor.
    pub fn f32(&mut self, name: &str, shape: &[usize], data: &[f32]) {
        self.push(name, Dtype::F32, shape, data.iter().flat_map(|v| v.to_le_bytes()).collect(), data.len());
    }
    /// Adds a tensor of points `[N, 3]`.
    pub fn vec3(&mut self, name: &str, pts: &[Vec3]) {
        let flat: Vec<f32> = pts.iter().flat_map(|p| p.to_array()).collect();
        self.f32(name, &[pts.len(), 3], &flat);
    }
    /// Adds an i64 tensor.
    pub fn i64(&mut self, name: &str, shape: &[usize], data: &[i64]) {
        self.push(name, Dtype::I64, shape, data.iter().flat_map(|v| v.to_le_bytes()).collect(), data.len());
    }
    /// Adds a u8 tensor.
    pub fn u8(&mut self, name: &str, shape: &[usize], data: &[u8]) {
        self.push(name, Dtype::U8, shape, data.to_vec(), data.len());
    }
    /// Adds a u16 tensor.
    pub fn u16(&mut self, name: &str, shape: &[usize], data: &[u16]) {
        self.push(name, Dtype::U16, shape, data.iter().flat_map(|v| v.to_le_bytes()).collect(), data.len());
    }
    fn push(&mut self, name: &str, dt: Dtype, shape: &[usize], bytes: Vec<u8>, n: usize) {
        assert_eq!(shape.iter().product::<usize>(), n, "tensor {name}: shape {shape:?} vs {n} values");
        self.items.push((name.to_string(), dt, shape.to_vec(), bytes));
    }
    /// Writes the file. The metadata goes into one `__metadata__` entry,
    /// `info`, as a JSON object with sorted keys, so the bytes are
    /// reproducible (a multi-key header would follow HashMap order).
    pub fn write(&self, path: &Path, meta: BTreeMap<String, String>) -> Result<()> {
        let meta = HashMap::from([("info".to_string(), serde_json::to_string(&meta)?)]);
        let views: Vec<(String, TensorView)> = self
            .items
            .iter()
            .map(|(n, dt, s, b)| Ok((n.clone(), TensorView::new(*dt, s.clone(), b)?)))
            .collect::<Result<_, safetensors::SafeTensorError>>()?;
        safetensors::serialize_to_file(views, Some(meta), path).with_context(|| format!("writing {}", path.display()))
    }
}

/// Writes a 16-bit greyscale PNG (row-major `w × h`).
pub fn png16(path: &Path, w: u32, h: u32, data: &[u16]) -> Result<()> {
    let img = image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_raw(w, h, data.to_vec()).context("png16 size")?;
    img.save(path).with_context(|| format!("writing {}", path.display()))
}

/// Writes an 8-bit greyscale PNG.
pub fn png8(path: &Path, w: u32, h: u32, data: &[u8]) -> Result<()> {
    let img = image::GrayImage::from_raw(w, h, data.to_vec()).context("png8 size")?;
    img.save(path).with_context(|| format!("writing {}", path.display()))
}

/// Writes an RGB PNG.
pub fn png_rgb(path: &Path, w: u32, h: u32, data: &[u8]) -> Result<()> {
    let img = image::RgbImage::from_raw(w, h, data.to_vec()).context("rgb size")?;
    img.save(path).with_context(|| format!("writing {}", path.display()))
}

/// Writes a Wavefront OBJ (vertices in metres, 1-based faces).
pub fn write_obj(path: &Path, verts: &[Vec3], tris: &[[u32; 3]], header: &str) -> Result<()> {
    let f = std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let mut w = std::io::BufWriter::new(f);
    writeln!(w, "# {header}")?;
    for v in verts {
        writeln!(w, "v {:.6} {:.6} {:.6}", v.x, v.y, v.z)?;
    }
    for t in tris {
        writeln!(w, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1)?;
    }
    Ok(())
}

/// Reads an f32 tensor (little endian); names the tensor when it is missing.
pub fn f32s(st: &SafeTensors, name: &str) -> Result<Vec<f32>> {
    let t = st.tensor(name).with_context(|| format!("tensor {name} missing"))?;
    Ok(t.data().chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect())
}

/// Reads a u8 tensor.
pub fn u8s(st: &SafeTensors, name: &str) -> Result<Vec<u8>> {
    Ok(st.tensor(name).with_context(|| format!("tensor {name} missing"))?.data().to_vec())
}

/// Reads an i64 tensor (little endian).
pub fn i64s(st: &SafeTensors, name: &str) -> Result<Vec<i64>> {
    let t = st.tensor(name).with_context(|| format!("tensor {name} missing"))?;
    Ok(t.data().chunks_exact(8).map(|b| i64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]])).collect())
}

/// Row-major 4×4 blocks (16 floats each) → matrices.
pub fn mats(v: &[f32]) -> Vec<Mat4> {
    v.chunks_exact(16)
        .map(|c| {
            let mut r = [[0.0f32; 4]; 4];
            for i in 0..4 {
                r[i].copy_from_slice(&c[4 * i..4 * i + 4]);
            }
            from_row_major(r)
        })
        .collect()
}

/// Vertices and triangles (fans of polygons, 0-based) of an OBJ file such as
/// the generator's `mesh.obj`; `v` and `f` lines only.
pub fn read_obj(path: &Path) -> Result<(Vec<Vec3>, Vec<[u32; 3]>)> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let (mut v, mut f) = (Vec::new(), Vec::new());
    for line in text.lines() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let c: Vec<f32> = it.take(3).map(|s| s.parse().unwrap_or(0.0)).collect();
                if c.len() == 3 {
                    v.push(Vec3::new(c[0], c[1], c[2]));
                }
            }
            Some("f") => {
                let idx: Vec<u32> = it.filter_map(|s| s.split('/').next().and_then(|x| x.parse::<u32>().ok())).map(|i| i - 1).collect();
                for k in 1..idx.len().saturating_sub(1) {
                    f.push([idx[0], idx[k], idx[k + 1]]);
                }
            }
            _ => {}
        }
    }
    Ok((v, f))
}
