//! The PartialBiGrasp network of SPEC §3 in burn, written independently of
//! the engine's forward (it is the engine's check): VN point encoder →
//! triplane splat → shared U-Net → occupancy decoder, for the `global` and
//! `local` families; grasp heads; dual-grasp critic; local residual.
//!
//! Inside the trainer, VN features are `[P, 3, C]` (axis-major); they are
//! flattened to SPEC's scalar index `3k + axis` before the splat. Index data
//! (plane cells, bilinear taps, pooling winners) is computed on the host by
//! [`crate::geom`]; gradients flow through the feature values.

use burn::module::Module;
use burn::tensor::activation::relu;
use burn::tensor::module::max_pool2d;
use burn::tensor::ops::MaxPoolOptions;
use burn::tensor::{Device, IndexingUpdateOp, Int, Tensor, TensorData};
use glam::Vec3;
use partialbigrasp::model::config::{Config, NetConfig};

use crate::geom::{self, Pose};
use crate::layers::{Conv, Linear, Mlp3, Named, UpConv, VnBlock, VnLinear};

/// VN point encoder (`E.encoder.*`).
#[derive(Module, Debug)]
pub struct VnEncoder {
    /// `fc_pos`: 1 → 2h.
    pub fc_pos: VnLinear,
    /// `blocks.i`: 2h → h.
    pub blocks: Vec<VnBlock>,
    /// `fc_c`: h → c_vec.
    pub fc_c: VnLinear,
}

/// One U-Net down level.
#[derive(Module, Debug)]
pub struct Down {
    /// conv1 3×3.
    pub conv1: Conv,
    /// conv2 3×3.
    pub conv2: Conv,
}

/// One U-Net up level.
#[derive(Module, Debug)]
pub struct Up {
    /// 2×2 stride-2 transposed conv.
    pub upconv: UpConv,
    /// conv1 3×3 on `[up, skip]`.
    pub conv1: Conv,
    /// conv2 3×3.
    pub conv2: Conv,
}

/// U-Net (`E.unet.*`).
#[derive(Module, Debug)]
pub struct UNet {
    /// `down.i`.
    pub down: Vec<Down>,
    /// `up.j`, j = 0 deepest.
    pub up: Vec<Up>,
    /// `final` 1×1.
    pub fin: Conv,
}

/// ResnetBlockFC.
#[derive(Module, Debug)]
pub struct ResFc {
    /// fc_0.
    pub fc_0: Linear,
    /// fc_1.
    pub fc_1: Linear,
}

/// Occupancy decoder (`E.decoder.*`).
#[derive(Module, Debug)]
pub struct Decoder {
    /// fc_p: 3 → H.
    pub fc_p: Linear,
    /// fc_c.i: c_dim → H.
    pub fc_c: Vec<Linear>,
    /// blocks.i.
    pub blocks: Vec<ResFc>,
    /// fc_out: H → 1.
    pub fc_out: Linear,
}

/// An encoder family: point encoder, U-Net, decoder.
#[derive(Module, Debug)]
pub struct Family {
    /// `E.encoder`.
    pub encoder: VnEncoder,
    /// `E.unet`.
    pub unet: UNet,
    /// `E.decoder`.
    pub decoder: Decoder,
}

/// Grasp generation module (`grasp.*`).
#[derive(Module, Debug)]
pub struct GraspModule {
    /// proj: c_dim → g_lat.
    pub proj: Linear,
    /// graspability head.
    pub graspability: Mlp3,
    /// approach head.
    pub approach: Mlp3,
    /// baseline head.
    pub baseline: Mlp3,
    /// offset head.
    pub offset: Mlp3,
}

/// Dual-grasp critic (`critic.*`).
#[derive(Module, Debug)]
pub struct Critic {
    /// proj: c_dim → f_lat.
    pub proj: Linear,
    /// pair MLP.
    pub mlp: Mlp3,
}

/// The whole network.
#[derive(Module, Debug)]
pub struct Model {
    /// `global.*`.
    pub global: Family,
    /// `local.*`.
    pub local: Family,
    /// `grasp.*`.
    pub grasp: GraspModule,
    /// `critic.*`.
    pub critic: Critic,
}

fn family_load(w: &Named, e: &str, n: &NetConfig, dev: &Device) -> Family {
    let encoder = VnEncoder {
        fc_pos: VnLinear::load(w, &format!("{e}.encoder.fc_pos"), dev),
        blocks: (0..n.n_blocks).map(|i| VnBlock::load(w, &format!("{e}.encoder.blocks.{i}"), dev)).collect(),
        fc_c: VnLinear::load(w, &format!("{e}.encoder.fc_c"), dev),
    };
    let unet = UNet {
        down: (0..n.unet_depth)
            .map(|i| Down {
                conv1: Conv::load(w, &format!("{e}.unet.down.{i}.conv1"), 1, dev),
                conv2: Conv::load(w, &format!("{e}.unet.down.{i}.conv2"), 1, dev),
            })
            .collect(),
        up: (0..n.unet_depth - 1)
            .map(|j| Up {
                upconv: UpConv::load(w, &format!("{e}.unet.up.{j}.upconv"), dev),
                conv1: Conv::load(w, &format!("{e}.unet.up.{j}.conv1"), 1, dev),
                conv2: Conv::load(w, &format!("{e}.unet.up.{j}.conv2"), 1, dev),
            })
            .collect(),
        fin: Conv::load(w, &format!("{e}.unet.final"), 0, dev),
    };
    let decoder = Decoder {
        fc_p: Linear::load(w, &format!("{e}.decoder.fc_p"), dev),
        fc_c: (0..n.dec_blocks).map(|i| Linear::load(w, &format!("{e}.decoder.fc_c.{i}"), dev)).collect(),
        blocks: (0..n.dec_blocks)
            .map(|i| ResFc {
                fc_0: Linear::load(w, &format!("{e}.decoder.blocks.{i}.fc_0"), dev),
                fc_1: Linear::load(w, &format!("{e}.decoder.blocks.{i}.fc_1"), dev),
            })
            .collect(),
        fc_out: Linear::load(w, &format!("{e}.decoder.fc_out"), dev),
    };
    Family { encoder, unet, decoder }
}

fn family_save(f: &Family, out: &mut Named, e: &str) {
    f.encoder.fc_pos.save(out, &format!("{e}.encoder.fc_pos"));
    for (i, b) in f.encoder.blocks.iter().enumerate() {
        b.save(out, &format!("{e}.encoder.blocks.{i}"));
    }
    f.encoder.fc_c.save(out, &format!("{e}.encoder.fc_c"));
    for (i, d) in f.unet.down.iter().enumerate() {
        d.conv1.save(out, &format!("{e}.unet.down.{i}.conv1"));
        d.conv2.save(out, &format!("{e}.unet.down.{i}.conv2"));
    }
    for (j, u) in f.unet.up.iter().enumerate() {
        u.upconv.save(out, &format!("{e}.unet.up.{j}.upconv"));
        u.conv1.save(out, &format!("{e}.unet.up.{j}.conv1"));
        u.conv2.save(out, &format!("{e}.unet.up.{j}.conv2"));
    }
    f.unet.fin.save(out, &format!("{e}.unet.final"));
    f.decoder.fc_p.save(out, &format!("{e}.decoder.fc_p"));
    for i in 0..f.decoder.fc_c.len() {
        f.decoder.fc_c[i].save(out, &format!("{e}.decoder.fc_c.{i}"));
        f.decoder.blocks[i].fc_0.save(out, &format!("{e}.decoder.blocks.{i}.fc_0"));
        f.decoder.blocks[i].fc_1.save(out, &format!("{e}.decoder.blocks.{i}.fc_1"));
    }
    f.decoder.fc_out.save(out, &format!("{e}.decoder.fc_out"));
}

impl Model {
    /// Builds the model from named tensors (every name of `expected_tensors`).
    pub fn load(cfg: &Config, w: &Named, dev: &Device) -> Self {
        Self {
            global: family_load(w, "global", &cfg.net, dev),
            local: family_load(w, "local", &cfg.net, dev),
            grasp: GraspModule {
                proj: Linear::load(w, "grasp.proj", dev),
                graspability: Mlp3::load(w, "grasp.graspability", dev),
                approach: Mlp3::load(w, "grasp.approach", dev),
                baseline: Mlp3::load(w, "grasp.baseline", dev),
                offset: Mlp3::load(w, "grasp.offset", dev),
            },
            critic: Critic { proj: Linear::load(w, "critic.proj", dev), mlp: Mlp3::load(w, "critic.mlp", dev) },
        }
    }

    /// Every learned tensor, by its SPEC name.
    pub fn save(&self) -> Named {
        let mut out = Named::new();
        family_save(&self.global, &mut out, "global");
        family_save(&self.local, &mut out, "local");
        self.grasp.proj.save(&mut out, "grasp.proj");
        self.grasp.graspability.save(&mut out, "grasp.graspability");
        self.grasp.approach.save(&mut out, "grasp.approach");
        self.grasp.baseline.save(&mut out, "grasp.baseline");
        self.grasp.offset.save(&mut out, "grasp.offset");
        self.critic.proj.save(&mut out, "critic.proj");
        self.critic.mlp.save(&mut out, "critic.mlp");
        out
    }
}

/// Host index data of a batch of point clouds on one plane resolution.
pub struct Splat {
    /// Clouds.
    pub b: usize,
    /// Points per cloud.
    pub n: usize,
    /// Plane resolution.
    pub r: usize,
    /// `[3·b·n]`, plane-major: row `(bi·3 + pl)·R² + cell` of point `(bi, i)` on plane `pl`.
    pub rows: Vec<i64>,
    /// `[b·3·R²]` number of (counted) points per row.
    pub counts: Vec<f32>,
    /// Per cloud: does it count (false = empty crop → zero features).
    pub valid: Vec<bool>,
}

impl Splat {
    /// Cells of normalized points `pts [b·n]`.
    pub fn new(pts: &[[f32; 3]], b: usize, n: usize, r: usize, valid: &[bool]) -> Self {
        let rr = r * r;
        let mut rows = vec![0i64; 3 * b * n];
        let mut counts = vec![0f32; b * 3 * rr];
        for bi in 0..b {
            for i in 0..n {
                let p = pts[bi * n + i];
                for pl in 0..3 {
                    let row = (bi * 3 + pl) * rr + geom::cell(p, pl, r);
                    rows[pl * b * n + bi * n + i] = row as i64;
                    if valid[bi] {
                        counts[row] += 1.0;
                    }
                }
            }
        }
        Self { b, n, r, rows, counts, valid: valid.to_vec() }
    }
}

fn int1(v: Vec<i64>, dev: &Device) -> Tensor<1, Int> {
    let n = v.len();
    Tensor::from_data(TensorData::new(v, [n]), dev)
}

fn float2(v: Vec<f32>, rows: usize, cols: usize, dev: &Device) -> Tensor<2> {
    Tensor::from_data(TensorData::new(v, [rows, cols]), dev)
}

/// Scatter-max local pooling (SPEC §2) of `net [P, 3, C]`: per plane, per
/// scalar component, the max over the points of the cell, gathered back to
/// the points and summed over the three planes. The winners are found on the
/// host; the gradient goes to the winner.
pub fn local_pool(net: Tensor<3>, s: &Splat) -> Tensor<3> {
    let [p, a, c] = net.dims();
    let k = a * c;
    let dev = net.device();
    let flat = net.reshape([p, k]);
    let vals = flat.clone().into_data().convert::<f32>().try_to_vec::<f32>().expect("f32");
    let nrows = s.b * 3 * s.r * s.r;
    let mut out: Option<Tensor<2>> = None;
    for pl in 0..3 {
        let mut best = vec![-1i64; nrows * k];
        for i in 0..p {
            let row = s.rows[pl * p + i] as usize;
            for j in 0..k {
                let w = &mut best[row * k + j];
                if *w < 0 || vals[i * k + j] > vals[*w as usize * k + j] {
                    *w = i as i64;
                }
            }
        }
        let mut idx = vec![0i64; p * k];
        for i in 0..p {
            let row = s.rows[pl * p + i] as usize;
            idx[i * k..(i + 1) * k].copy_from_slice(&best[row * k..(row + 1) * k]);
        }
        let g = flat.clone().gather(0, Tensor::<2, Int>::from_data(TensorData::new(idx, [p, k]), &dev));
        out = Some(match out {
            None => g,
            Some(o) => o + g,
        });
    }
    out.expect("three planes").reshape([p, a, c])
}

/// Bilinear taps of normalized query points on `b` batches of 3 planes.
pub struct Taps {
    /// `[12·Q]` rows into the flattened planes `[b·3·R², C]`.
    pub rows: Vec<i64>,
    /// `[12·Q]` weights.
    pub w: Vec<f32>,
    /// Total queries.
    pub q: usize,
}

impl Taps {
    /// `pts` are normalized; `batch[i]` is the plane batch of query `i`.
    pub fn new(pts: &[[f32; 3]], batch: &[usize], r: usize) -> Self {
        let rr = r * r;
        let mut rows = Vec::with_capacity(12 * pts.len());
        let mut w = Vec::with_capacity(12 * pts.len());
        for (p, &b) in pts.iter().zip(batch) {
            for pl in 0..3 {
                let (u, v) = geom::plane_uv(*p, pl);
                let (o, ww) = geom::taps(u, v, r);
                for t in 0..4 {
                    rows.push(((b * 3 + pl) * rr + o[t]) as i64);
                    w.push(ww[t]);
                }
            }
        }
        Self { rows, w, q: pts.len() }
    }
}

/// Features `[Q, C]` at the taps of `planes [b·3, C, R, R]` (sum of the three planes).
pub fn sample(planes: &Tensor<4>, t: &Taps) -> Tensor<2> {
    let [n3, c, r, _] = planes.dims();
    let dev = planes.device();
    let flat = planes.clone().permute([0, 2, 3, 1]).reshape([n3 * r * r, c]);
    let g = flat.select(0, int1(t.rows.clone(), &dev));
    let w = float2(t.w.clone(), 12 * t.q, 1, &dev);
    (g * w).reshape([t.q, 12, c]).sum_dim(1).reshape([t.q, c])
}

impl VnEncoder {
    /// Point features `[P, c_dim]` (scalar index `3k + axis`) of normalized points.
    pub fn forward(&self, pts: &[[f32; 3]], s: &Splat, dev: &Device) -> Tensor<2> {
        let p = pts.len();
        // input: one vector channel, layout [P, 3, 1]
        let x = Tensor::<3>::from_data(TensorData::new(pts.iter().flatten().copied().collect::<Vec<f32>>(), [p, 3, 1]), dev);
        let mut net = self.fc_pos.forward(x);
        for (i, blk) in self.blocks.iter().enumerate() {
            if i > 0 {
                let pooled = local_pool(net.clone(), s);
                net = Tensor::cat(vec![net, pooled], 2);
            }
            net = blk.forward(net);
        }
        let c = self.fc_c.forward(net); // [P, 3, c_vec]
        let cv = c.dims()[2];
        c.swap_dims(1, 2).reshape([p, 3 * cv])
    }
}

/// Scatter-mean of `feat [b·n, C]` onto `b·3` planes `[b·3, C, R, R]`.
pub fn splat(feat: Tensor<2>, s: &Splat) -> Tensor<4> {
    let [p, c] = feat.dims();
    let dev = feat.device();
    let rr = s.r * s.r;
    let mask: Vec<f32> = (0..p).map(|i| if s.valid[i / s.n] { 1.0 } else { 0.0 }).collect();
    let feat = feat * float2(mask, p, 1, &dev);
    let vals = Tensor::cat(vec![feat.clone(), feat.clone(), feat], 0);
    let sum = Tensor::<2>::zeros([s.b * 3 * rr, c], &dev).select_assign(0, int1(s.rows.clone(), &dev), vals, IndexingUpdateOp::Add);
    let inv: Vec<f32> = s.counts.iter().map(|&n| if n > 0.0 { 1.0 / n } else { 0.0 }).collect();
    let mean = sum * float2(inv, s.b * 3 * rr, 1, &dev);
    mean.reshape([s.b * 3, s.r, s.r, c]).permute([0, 3, 1, 2])
}

impl UNet {
    /// `[n, c_dim, R, R] → [n, c_dim, R, R]`.
    pub fn forward(&self, x: Tensor<4>) -> Tensor<4> {
        let mut skips = Vec::new();
        let mut x = x;
        let d = self.down.len();
        for (i, l) in self.down.iter().enumerate() {
            x = relu(l.conv2.forward(relu(l.conv1.forward(x))));
            if i + 1 < d {
                skips.push(x.clone());
                x = max_pool2d(x, MaxPoolOptions::new([2, 2]));
            }
        }
        for u in &self.up {
            let skip = skips.pop().expect("skip");
            let up = u.upconv.forward(x);
            x = Tensor::cat(vec![up, skip], 1);
            x = relu(u.conv2.forward(relu(u.conv1.forward(x))));
        }
        self.fin.forward(x)
    }
}

impl Decoder {
    /// Occupancy logits `[Q]` from normalized coords `x [Q, 3]` and features `f [Q, c_dim]`.
    pub fn forward(&self, x: Tensor<2>, f: Tensor<2>) -> Tensor<1> {
        let mut net = self.fc_p.forward(x);
        for (fc, blk) in self.fc_c.iter().zip(&self.blocks) {
            net = net + fc.forward(f.clone());
            net = net.clone() + blk.fc_1.forward(relu(blk.fc_0.forward(relu(net))));
        }
        let q = net.dims()[0];
        self.fc_out.forward(relu(net)).reshape([q])
    }
}

impl Family {
    /// Point encoder + splat: `T_pre [b·3, c_dim, R, R]`.
    pub fn encode_pre(&self, pts: &[[f32; 3]], s: &Splat, dev: &Device) -> Tensor<4> {
        splat(self.encoder.forward(pts, s, dev), s)
    }
    /// Full encode: `T_post = unet(T_pre)`.
    pub fn encode(&self, pts: &[[f32; 3]], s: &Splat, dev: &Device) -> Tensor<4> {
        self.unet.forward(self.encode_pre(pts, s, dev))
    }
    /// Occupancy logits of normalized queries (`batch[i]` = plane batch).
    pub fn decode(&self, planes: &Tensor<4>, pts: &[[f32; 3]], batch: &[usize]) -> Tensor<1> {
        let r = planes.dims()[2];
        let taps = Taps::new(pts, batch, r);
        let f = sample(planes, &taps);
        let x = float2(pts.iter().flatten().copied().collect(), pts.len(), 3, &planes.device());
        self.decoder.forward(x, f)
    }
}

/// Raw outputs of the grasp heads for `M` contacts.
pub struct HeadOut {
    /// `[M]` graspability logits.
    pub logit: Tensor<1>,
    /// `[M, 3]` approach â.
    pub approach: Tensor<2>,
    /// `[M, 3]` baseline b̂.
    pub baseline: Tensor<2>,
    /// `[M]` offset (m).
    pub offset: Tensor<1>,
}

impl GraspModule {
    /// Heads at world contacts; `center[b]`, `batch[i]` = plane batch of contact `i`.
    pub fn forward(
        &self,
        planes: &Tensor<4>,
        contacts: &[Vec3],
        batch: &[usize],
        centers: &[Vec3],
        offsets: &[Vec3],
        scene: f32,
    ) -> HeadOut {
        let nq = offsets.len();
        let m = contacts.len();
        let mut q = Vec::with_capacity(m * nq);
        let mut qb = Vec::with_capacity(m * nq);
        for (c, &b) in contacts.iter().zip(batch) {
            for o in offsets {
                q.push(((*c + *o - centers[b]) / scene).to_array());
                qb.push(b);
            }
        }
        let r = planes.dims()[2];
        let f = sample(planes, &Taps::new(&q, &qb, r));
        let g = relu(self.proj.forward(f));
        let gl = g.dims()[1];
        let d = g.reshape([m, nq * gl]);
        HeadOut {
            logit: self.graspability.forward(d.clone()).reshape([m]),
            approach: self.approach.forward(d.clone()),
            baseline: self.baseline.forward(d.clone()),
            offset: self.offset.forward(d).reshape([m]),
        }
    }
}

/// Differentiable pose maths of SPEC §3.4: rotation columns `[M, 3(col), 3]`
/// and translation `[M, 3]`.
pub fn pose_tensors(h: &HeadOut, contacts: &Tensor<2>, depth: f32) -> (Tensor<3>, Tensor<2>) {
    let [m, _] = h.baseline.dims();
    let bn = (h.baseline.clone() * h.baseline.clone()).sum_dim(1).sqrt().clamp_min(1e-12);
    let b = h.baseline.clone() / bn;
    let ab = (h.approach.clone() * b.clone()).sum_dim(1);
    let a0 = h.approach.clone() - b.clone() * ab;
    let an = (a0.clone() * a0.clone()).sum_dim(1).sqrt().clamp_min(1e-12);
    let a = a0 / an;
    let z = b.clone().cross(a.clone(), 1);
    let o = h.offset.clone().reshape([m, 1]);
    let t = contacts.clone() - b.clone() * o - a.clone() * depth;
    let cols = Tensor::stack::<3>(vec![b, a, z], 1);
    (cols, t)
}

/// Gripper-frame points `pts [K, 3]` through poses `(cols [M,3,3], t [M,3])` → `[M, K, 3]`.
pub fn transform_points(cols: &Tensor<3>, t: &Tensor<2>, pts: &[Vec3]) -> Tensor<3> {
    let [m, _, _] = cols.dims();
    let k = pts.len();
    let dev = cols.device();
    let p = Tensor::<3>::from_data(TensorData::new(pts.iter().flat_map(|v| v.to_array()).collect::<Vec<f32>>(), [1, k, 3]), &dev)
        .repeat_dim(0, m);
    p.matmul(cols.clone()) + t.clone().reshape([m, 1, 3])
}

impl Critic {
    /// Descriptors `[G, Nq·f_lat]` of grasps (world poses), `batch[i]` = plane batch.
    pub fn descriptors(
        &self,
        planes: &Tensor<4>,
        poses: &[Pose],
        batch: &[usize],
        centers: &[Vec3],
        qpts: &[Vec3],
        scene: f32,
    ) -> Tensor<2> {
        let g = poses.len();
        let nq = qpts.len();
        let mut q = Vec::with_capacity(g * nq);
        let mut qb = Vec::with_capacity(g * nq);
        for (p, &b) in poses.iter().zip(batch) {
            for x in qpts {
                q.push(((p.apply(*x) - centers[b]) / scene).to_array());
                qb.push(b);
            }
        }
        let r = planes.dims()[2];
        let f = relu(self.proj.forward(sample(planes, &Taps::new(&q, &qb, r))));
        let fl = f.dims()[1];
        f.reshape([g, nq * fl])
    }
    /// Pair logits `[n]` of `concat(desc[a_i], desc[b_i])`.
    pub fn pair_logits(&self, desc: &Tensor<2>, a: &[usize], b: &[usize]) -> Tensor<1> {
        let dev = desc.device();
        let da = desc.clone().select(0, int1(a.iter().map(|&x| x as i64).collect(), &dev));
        let db = desc.clone().select(0, int1(b.iter().map(|&x| x as i64).collect(), &dev));
        let n = a.len();
        self.mlp.forward(Tensor::cat(vec![da, db], 1)).reshape([n])
    }
}

/// One local crop to encode: its grasp, the plane batch of its scene and its
/// local normalized points (already resampled to `n_local`, or empty).
pub struct Crop {
    /// Grasp pose (world).
    pub pose: Pose,
    /// Plane batch of the scene in the global planes.
    pub batch: usize,
    /// Local normalized crop points (`n_local` of them, or none).
    pub pts: Vec<[f32; 3]>,
}

/// Local planes `T_local_post [k·3, c_dim, R_l, R_l]` of crops (SPEC §3.6),
/// with the global residual when `residual` (global planes `gplanes`,
/// `centers` per global batch).
pub fn local_encode(
    local: &Family,
    cfg: &Config,
    crops: &[Crop],
    gplanes: &Tensor<4>,
    centers: &[Vec3],
    residual: bool,
    dev: &Device,
) -> Tensor<4> {
    let k = crops.len();
    let nl = cfg.local.n_local;
    let rl = cfg.local.plane_res;
    let mut pts = Vec::with_capacity(k * nl);
    let mut valid = Vec::with_capacity(k);
    for c in crops {
        if c.pts.is_empty() {
            pts.extend(std::iter::repeat_n([0.0f32; 3], nl));
            valid.push(false);
        } else {
            assert_eq!(c.pts.len(), nl, "crop points must be resampled to n_local");
            pts.extend_from_slice(&c.pts);
            valid.push(true);
        }
    }
    let s = Splat::new(&pts, k, nl, rl, &valid);
    let mut pre = local.encode_pre(&pts, &s, dev);
    if residual {
        let mut q = Vec::with_capacity(k * 3 * rl * rl);
        let mut qb = Vec::with_capacity(k * 3 * rl * rl);
        for c in crops {
            let cc = c.pose.crop_centre(cfg.local.d_crop);
            for pl in 0..3 {
                for j in 0..rl {
                    for i in 0..rl {
                        let pn = geom::cell_centre(pl, i, j, rl);
                        let world = c.pose.r * (Vec3::from_array(pn) * cfg.local.crop_size) + cc;
                        q.push(((world - centers[c.batch]) / cfg.scene_size).to_array());
                        qb.push(c.batch);
                    }
                }
            }
        }
        let r = gplanes.dims()[2];
        let f = sample(gplanes, &Taps::new(&q, &qb, r)); // [k·3·Rl², C], row order (crop, pl, v, u)
        let c = f.dims()[1];
        pre = pre + f.reshape([k * 3, rl, rl, c]).permute([0, 3, 1, 2]);
    }
    local.unet.forward(pre)
}
