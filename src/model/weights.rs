//! The weights-file contract (SPEC §3): the list of every tensor a config
//! implies ([`expected_tensors`]), loading with validation of name, shape and
//! dtype ([`Weights::load`]), and a writer of random-but-valid weights for any
//! config ([`random_weights`]) used by tests until trained weights exist.

use crate::kernels::pair_rank::{PairRankParams, FEATURES, MAX_HIDDEN};
use std::collections::BTreeMap;
use std::path::Path;

use glam::Vec3;
use safetensors::{Dtype, SafeTensors};

use super::config::{Config, NetConfig};
use crate::error::ModelError;

/// How a tensor's shape is checked.
#[derive(Clone, Debug, PartialEq)]
pub enum ShapeRule {
    /// Exactly this shape.
    Exact(Vec<usize>),
    /// `[any ≥ 1, 3]` (gripper point sets whose size the gripper model chooses).
    Points,
}

/// Name and shape rule of every tensor the config requires, in a stable order.
pub fn expected_tensors(cfg: &Config) -> Vec<(String, ShapeRule)> {
    let mut v: Vec<(String, Vec<usize>)> = Vec::new();
    for e in ["global", "local"] {
        encoder_tensors(&mut v, e, &cfg.net);
    }
    let c = cfg.net.c_dim();
    let g = &cfg.grasp;
    lin(&mut v, "grasp.proj", c, g.g_lat);
    for (head, out) in [("graspability", 1), ("approach", 3), ("baseline", 3), ("offset", 1)] {
        let p = format!("grasp.{head}");
        lin(&mut v, &format!("{p}.0"), g.n_queries * g.g_lat, g.head_hidden);
        lin(&mut v, &format!("{p}.1"), g.head_hidden, g.head_hidden);
        lin(&mut v, &format!("{p}.2"), g.head_hidden, out);
    }
    let k = &cfg.critic;
    lin(&mut v, "critic.proj", c, k.f_lat);
    lin(&mut v, "critic.mlp.0", 2 * k.n_queries * k.f_lat, k.hidden[0]);
    lin(&mut v, "critic.mlp.1", k.hidden[0], k.hidden[1]);
    lin(&mut v, "critic.mlp.2", k.hidden[1], 1);
    let mut out: Vec<(String, ShapeRule)> = v.into_iter().map(|(n, s)| (n, ShapeRule::Exact(s))).collect();
    out.push(("grasp.query_offsets".into(), ShapeRule::Exact(vec![g.n_queries, 3])));
    out.push(("critic.query_points".into(), ShapeRule::Exact(vec![k.n_queries, 3])));
    for s in ["control_points", "outer_points", "inner_points"] {
        out.push((format!("gripper.{s}"), ShapeRule::Points));
    }
    out
}

fn lin(v: &mut Vec<(String, Vec<usize>)>, p: &str, fin: usize, fout: usize) {
    v.push((format!("{p}.weight"), vec![fout, fin]));
    v.push((format!("{p}.bias"), vec![fout]));
}

fn conv(v: &mut Vec<(String, Vec<usize>)>, p: &str, cin: usize, cout: usize, k: usize) {
    v.push((format!("{p}.weight"), vec![cout, cin, k, k]));
    v.push((format!("{p}.bias"), vec![cout]));
}

fn encoder_tensors(v: &mut Vec<(String, Vec<usize>)>, e: &str, n: &NetConfig) {
    let h = n.vn_hidden;
    v.push((format!("{e}.encoder.fc_pos.weight"), vec![2 * h, 1]));
    for i in 0..n.n_blocks {
        let p = format!("{e}.encoder.blocks.{i}");
        // Every block maps 2h -> h (block 0 from fc_pos, the rest from [net, pooled]).
        v.push((format!("{p}.act_0.weight"), vec![2 * h, 2 * h]));
        v.push((format!("{p}.fc_0.weight"), vec![h, 2 * h]));
        v.push((format!("{p}.act_1.weight"), vec![h, h]));
        v.push((format!("{p}.fc_1.weight"), vec![h, h]));
        v.push((format!("{p}.shortcut.weight"), vec![h, 2 * h]));
    }
    v.push((format!("{e}.encoder.fc_c.weight"), vec![n.c_vec, h]));
    let c = n.c_dim();
    let f = n.unet_filters;
    let d = n.unet_depth;
    for i in 0..d {
        let cin = if i == 0 { c } else { f << (i - 1) };
        conv(v, &format!("{e}.unet.down.{i}.conv1"), cin, f << i, 3);
        conv(v, &format!("{e}.unet.down.{i}.conv2"), f << i, f << i, 3);
    }
    for j in 0..d.saturating_sub(1) {
        let cin = f << (d - 1 - j);
        let cout = f << (d - 2 - j);
        v.push((format!("{e}.unet.up.{j}.upconv.weight"), vec![cin, cout, 2, 2]));
        v.push((format!("{e}.unet.up.{j}.upconv.bias"), vec![cout]));
        conv(v, &format!("{e}.unet.up.{j}.conv1"), 2 * cout, cout, 3);
        conv(v, &format!("{e}.unet.up.{j}.conv2"), cout, cout, 3);
    }
    conv(v, &format!("{e}.unet.final"), f, c, 1);
    let hd = n.dec_hidden;
    lin(v, &format!("{e}.decoder.fc_p"), 3, hd);
    for i in 0..n.dec_blocks {
        lin(v, &format!("{e}.decoder.fc_c.{i}"), c, hd);
        lin(v, &format!("{e}.decoder.blocks.{i}.fc_0"), hd, hd);
        lin(v, &format!("{e}.decoder.blocks.{i}.fc_1"), hd, hd);
    }
    lin(v, &format!("{e}.decoder.fc_out"), hd, 1);
}

/// Name of the learned pair ranker's flat weights (optional; `ranker.safetensors`).
pub const RANKER: &str = "ranker.weights";

/// The hidden width whose flat ranker weights have `len` floats, if any.
pub fn ranker_hidden(len: usize) -> Option<usize> {
    (1..=MAX_HIDDEN).find(|&h| PairRankParams::weights_len(h) == len)
}

/// One f32 tensor on the host.
#[derive(Clone, Debug, PartialEq)]
pub struct HostTensor {
    /// Shape.
    pub shape: Vec<usize>,
    /// Row-major data.
    pub data: Vec<f32>,
}

/// All tensors of a model, validated against a config.
#[derive(Clone, Debug)]
pub struct Weights {
    /// By name.
    pub tensors: BTreeMap<String, HostTensor>,
}

impl Weights {
    /// Parse and validate a safetensors buffer (`path` only names it in errors).
    pub fn from_bytes(cfg: &Config, bytes: &[u8], path: &str) -> Result<Self, ModelError> {
        let st = SafeTensors::deserialize(bytes).map_err(|e| ModelError::Format { path: path.into(), reason: e.to_string() })?;
        let mut tensors = BTreeMap::new();
        for (name, rule) in expected_tensors(cfg) {
            let view = match st.tensor(&name) {
                Ok(v) => v,
                Err(_) => {
                    let expected = match &rule {
                        ShapeRule::Exact(s) => s.clone(),
                        ShapeRule::Points => vec![0, 3],
                    };
                    return Err(ModelError::Missing { name, expected });
                }
            };
            if view.dtype() != Dtype::F32 {
                return Err(ModelError::Dtype { name, found: format!("{:?}", view.dtype()) });
            }
            let shape = view.shape().to_vec();
            let ok = match &rule {
                ShapeRule::Exact(s) => *s == shape,
                ShapeRule::Points => shape.len() == 2 && shape[1] == 3 && shape[0] >= 1,
            };
            if !ok {
                let expected = match rule {
                    ShapeRule::Exact(s) => s,
                    ShapeRule::Points => vec![0, 3],
                };
                return Err(ModelError::Shape { name, found: shape, expected });
            }
            let data: Vec<f32> = view.data().chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
            if data.iter().any(|x| !x.is_finite()) {
                return Err(ModelError::NonFinite { name });
            }
            tensors.insert(name, HostTensor { shape, data });
        }
        Ok(Self { tensors })
    }

    /// Read and validate the learned pair ranker (`ranker.safetensors`, one
    /// tensor `ranker.weights`, 1-D, of [`PairRankParams::weights_len`] for a
    /// hidden width in 1..=64) and add it as [`RANKER`].
    pub fn load_ranker(&mut self, path: &Path) -> Result<(), ModelError> {
        let p = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|cause| ModelError::Io { path: p.clone(), cause })?;
        self.ranker_from_bytes(&bytes, &p)
    }

    /// As [`Weights::load_ranker`] from the file's bytes (`path` only names it in errors).
    pub fn ranker_from_bytes(&mut self, bytes: &[u8], path: &str) -> Result<(), ModelError> {
        let st = SafeTensors::deserialize(bytes).map_err(|e| ModelError::Format { path: path.into(), reason: e.to_string() })?;
        let name = RANKER.to_string();
        // any hidden width in 1..=MAX_HIDDEN is accepted, so the errors state the rule, not one length
        let rule = || {
            format!(
                "{RANKER} (1-D, PairRankParams::weights_len(h) floats for a hidden width h in 1..={MAX_HIDDEN}: {} … {})",
                PairRankParams::weights_len(1),
                PairRankParams::weights_len(MAX_HIDDEN)
            )
        };
        let view = st.tensor(RANKER).map_err(|_| ModelError::Missing { name: rule(), expected: vec![] })?;
        if view.dtype() != Dtype::F32 {
            return Err(ModelError::Dtype { name, found: format!("{:?}", view.dtype()) });
        }
        let shape = view.shape().to_vec();
        if shape.len() != 1 || ranker_hidden(shape[0]).is_none() {
            // the length of the hidden width nearest to what was found
            let near = |h: &usize| PairRankParams::weights_len(*h).abs_diff(shape.iter().product());
            let h = (1..=MAX_HIDDEN).min_by_key(near).unwrap_or(MAX_HIDDEN);
            return Err(ModelError::Shape { name: rule(), found: shape, expected: vec![PairRankParams::weights_len(h)] });
        }
        let data: Vec<f32> = view.data().chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
        if data.iter().any(|x| !x.is_finite()) {
            return Err(ModelError::NonFinite { name });
        }
        if data[FEATURES..2 * FEATURES].iter().any(|s| *s <= 0.0) {
            return Err(ModelError::Shape { name: format!("{RANKER} (input std must be > 0)"), found: shape, expected: vec![] });
        }
        self.tensors.insert(name, HostTensor { shape, data });
        Ok(())
    }

    /// The ranker's hidden width, when its weights are loaded.
    pub fn ranker_hidden(&self) -> Option<usize> {
        self.tensors.get(RANKER).and_then(|t| ranker_hidden(t.data.len()))
    }

    /// Read and validate `model.safetensors` against `cfg`.
    pub fn load(cfg: &Config, path: &Path) -> Result<Self, ModelError> {
        let bytes = std::fs::read(path).map_err(|cause| ModelError::Io { path: path.display().to_string(), cause })?;
        Self::from_bytes(cfg, &bytes, &path.display().to_string())
    }

    /// A tensor by name (names come from [`expected_tensors`], so it exists).
    pub fn get(&self, name: &str) -> &HostTensor {
        self.tensors.get(name).unwrap_or_else(|| panic!("tensor {name} not loaded"))
    }

    /// Serialize to safetensors bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        let views: Vec<(String, safetensors::tensor::TensorView<'_>)> = self
            .tensors
            .iter()
            .map(|(n, t)| {
                let bytes: &[u8] = bytemuck::cast_slice(&t.data);
                (n.clone(), safetensors::tensor::TensorView::new(Dtype::F32, t.shape.clone(), bytes).expect("valid view"))
            })
            .collect();
        safetensors::serialize(views, None).expect("serialize weights")
    }
}

/// `n` offsets in a ball of radius `r`, the first at the origin (Fibonacci
/// spiral shells), as SPEC §3.4's `grasp.query_offsets`.
pub fn query_offsets(n: usize, r: f32) -> Vec<Vec3> {
    let mut v = vec![Vec3::ZERO];
    let golden = std::f32::consts::PI * (3.0 - 5f32.sqrt());
    for i in 1..n {
        let t = i as f32 / (n - 1).max(1) as f32;
        let rad = r * t.cbrt();
        let z = 1.0 - 2.0 * (i as f32 - 0.5) / (n - 1).max(1) as f32;
        let s = (1.0 - z * z).max(0.0).sqrt();
        let phi = golden * i as f32;
        v.push(Vec3::new(s * phi.cos(), s * phi.sin(), z) * rad);
    }
    v
}

/// `n` points in the closing region of the open gripper (gripper frame), for
/// the critic (SPEC §3.5): a grid over baseline × approach × z.
pub fn critic_points(cfg: &Config, n: usize) -> Vec<Vec3> {
    let g = &cfg.gripper;
    let (nx, ny) = (5usize, 3usize);
    let nz = n.div_ceil(nx * ny);
    let mut v = Vec::with_capacity(n);
    'outer: for iz in 0..nz {
        for iy in 0..ny {
            for ix in 0..nx {
                if v.len() == n {
                    break 'outer;
                }
                let fx = (ix as f32 + 0.5) / nx as f32 - 0.5;
                let fy = (iy as f32 + 0.5) / ny as f32 - 0.5;
                let fz = if nz > 1 { (iz as f32 + 0.5) / nz as f32 - 0.5 } else { 0.0 };
                v.push(Vec3::new(fx * g.max_width * 0.9, g.depth + fy * g.finger_length, fz * g.finger_width));
            }
        }
    }
    v
}

fn flat(p: &[Vec3]) -> HostTensor {
    HostTensor { shape: vec![p.len(), 3], data: p.iter().flat_map(|q| q.to_array()).collect() }
}

/// The canonical point sets (SPEC §3) for a config, by tensor name.
pub fn canonical_points(cfg: &Config) -> Vec<(String, HostTensor)> {
    vec![
        ("grasp.query_offsets".into(), flat(&query_offsets(cfg.grasp.n_queries, cfg.grasp.query_radius))),
        ("critic.query_points".into(), flat(&critic_points(cfg, cfg.critic.n_queries))),
        ("gripper.control_points".into(), flat(&cfg.gripper.control_points())),
        ("gripper.outer_points".into(), flat(&cfg.gripper.outer_points())),
        ("gripper.inner_points".into(), flat(&cfg.gripper.inner_points())),
    ]
}

/// Random-but-valid weights for `cfg` (PyTorch-like uniform ±1/√fan_in, seeded),
/// plus the canonical point sets.
pub fn random_weights(cfg: &Config, seed: u64) -> Weights {
    let mut rng = crate::kernels::rng::SplitMix64::new(seed);
    let points: BTreeMap<String, HostTensor> = canonical_points(cfg).into_iter().collect();
    let mut tensors = BTreeMap::new();
    for (name, rule) in expected_tensors(cfg) {
        if let Some(t) = points.get(&name) {
            tensors.insert(name, t.clone());
            continue;
        }
        let ShapeRule::Exact(shape) = rule else { unreachable!("only point sets are free-size") };
        let n: usize = shape.iter().product();
        let fan_in = if name.contains("upconv.weight") {
            shape[0] * 4
        } else if shape.len() > 1 {
            shape[1..].iter().product()
        } else {
            // bias: fan-in of the matching weight is unknown here; a small range.
            16
        };
        let bound = 1.0 / (fan_in as f32).sqrt();
        let data = (0..n).map(|_| (rng.next_f32() * 2.0 - 1.0) * bound).collect();
        tensors.insert(name, HostTensor { shape, data });
    }
    Weights { tensors }
}

/// Write `config.json` and `model.safetensors` into `dir`.
pub fn write_model_dir(dir: &Path, cfg: &Config, w: &Weights) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    std::fs::write(dir.join("config.json"), serde_json::to_string_pretty(cfg).expect("config serializes"))?;
    std::fs::write(dir.join("model.safetensors"), w.to_bytes())
}
