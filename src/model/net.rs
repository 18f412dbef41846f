//! The network's forward passes (SPEC §3), composed from [`Backend`] ops:
//! VN point encoder → splat → U-Net → triplane occupancy decoder, for the global
//! encoder (one or more scenes) and for the local encoder over many crops at once,
//! including the global residual (SPEC §3.6).

use std::collections::HashMap;

use super::config::{Config, NetConfig};
use super::weights::Weights;
use crate::backend::Backend;
use crate::bufs;
use crate::error::Result;
use crate::kernels::{
    concat::ConcatParams,
    conv2d::Conv2dParams,
    conv_transpose::ConvTransposeParams,
    critic_pairs::CriticPairsParams,
    grasp_pose::GraspPoseParams,
    linear,
    linear::LinearParams,
    local_residual::LocalResidualParams,
    max_pool::MaxPoolParams,
    plane_index::PlaneIndexParams,
    pose_points::{PosePointsParams, MODE_POSE, MODE_TRANSLATE},
    triplane_query::TriplaneQueryParams,
    vn_linear::VnLinearParams,
};

/// Weights resident on a backend, plus the config.
pub struct Net<B: Backend> {
    /// The backend the weights live on.
    pub backend: B,
    /// The config.
    pub cfg: Config,
    w: HashMap<String, B::T>,
    ranker_hidden: Option<usize>,
}

/// Which encoder family (tensor prefix).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Family {
    /// `global.*`
    Global,
    /// `local.*`
    Local,
}

impl Family {
    fn prefix(self) -> &'static str {
        match self {
            Family::Global => "global",
            Family::Local => "local",
        }
    }
}

impl<B: Backend> Net<B> {
    /// Upload every weight to `backend`.
    pub fn new(backend: B, cfg: &Config, weights: &Weights) -> Result<Self> {
        let mut w = HashMap::new();
        for (name, t) in &weights.tensors {
            w.insert(name.clone(), backend.upload(&t.data)?);
        }
        // The critic's first layer split per grasp: W1 = [W_A | W_B] (exact).
        let w1 = weights.get("critic.mlp.0.weight");
        let (hid, two_d) = (w1.shape[0], w1.shape[1]);
        let d = two_d / 2;
        let (mut wa, mut wb) = (Vec::with_capacity(hid * d), Vec::with_capacity(hid * d));
        for r in 0..hid {
            wa.extend_from_slice(&w1.data[r * two_d..r * two_d + d]);
            wb.extend_from_slice(&w1.data[r * two_d + d..(r + 1) * two_d]);
        }
        w.insert("critic.mlp.0.weight_a".into(), backend.upload(&wa)?);
        w.insert("critic.mlp.0.weight_b".into(), backend.upload(&wb)?);
        w.insert("zeros".into(), backend.upload(&vec![0.0; hid.max(cfg.grasp.head_hidden).max(8)])?);
        Ok(Self { backend, cfg: cfg.clone(), w, ranker_hidden: weights.ranker_hidden() })
    }

    /// The learned pair ranker's flat weights and hidden width, when loaded.
    pub fn ranker(&self) -> Option<(&B::T, usize)> {
        let h = self.ranker_hidden?;
        Some((self.w.get(super::weights::RANKER)?, h))
    }

    fn t(&self, name: &str) -> &B::T {
        self.w.get(name).unwrap_or_else(|| panic!("weight {name} missing after validation"))
    }

    fn plane_res(&self, fam: Family) -> usize {
        match fam {
            Family::Global => self.cfg.plane_res,
            Family::Local => self.cfg.local.plane_res,
        }
    }

    fn vn_act(&self, name: &str, x: &B::T, n: usize, c: usize) -> Result<B::T> {
        let b = &self.backend;
        let p = VnLinearParams { n: n as u32, cin: c as u32, cout: c as u32, add: 0 };
        let d = b.vn_linear(&p, x, self.t(&format!("{name}.weight")), None)?;
        b.vn_leaky_relu(n * c, x, &d)
    }

    fn vn_lin(&self, name: &str, x: &B::T, n: usize, cin: usize, cout: usize, add: Option<&B::T>) -> Result<B::T> {
        let p = VnLinearParams { n: n as u32, cin: cin as u32, cout: cout as u32, add: add.is_some() as u32 };
        self.backend.vn_linear(&p, x, self.t(&format!("{name}.weight")), add)
    }

    /// VNResnetBlock(2h → h): `fc_0(act_0(x))`, `fc_1(act_1(·))`, plus `shortcut(x)`.
    fn vn_block(&self, name: &str, x: &B::T, n: usize, h: usize) -> Result<B::T> {
        let a0 = self.vn_act(&format!("{name}.act_0"), x, n, 2 * h)?;
        let net = self.vn_lin(&format!("{name}.fc_0"), &a0, n, 2 * h, h, None)?;
        let a1 = self.vn_act(&format!("{name}.act_1"), &net, n, h)?;
        let sc = self.vn_lin(&format!("{name}.shortcut"), x, n, 2 * h, h, None)?;
        self.vn_lin(&format!("{name}.fc_1"), &a1, n, h, h, Some(&sc))
    }

    /// VN point encoder + splat: `pts [batch][n][3]` (normalized) → planes
    /// `[batch][3][c_dim][R][R]` before the U-Net.
    pub fn encode_points(&self, fam: Family, pts: &B::T, batch: usize, n: usize) -> Result<B::T> {
        let nc: &NetConfig = &self.cfg.net;
        let pre = format!("{}.encoder", fam.prefix());
        let h = nc.vn_hidden;
        let res = self.plane_res(fam);
        let b = &self.backend;
        let np = batch * n;
        let cells = b.cells(&PlaneIndexParams { n: n as u32, batch: batch as u32, res: res as u32, _pad: 0 }, pts)?;
        let mut net = self.vn_lin(&format!("{pre}.fc_pos"), pts, np, 1, 2 * h, None)?;
        net = self.vn_block(&format!("{pre}.blocks.0"), &net, np, h)?;
        for i in 1..nc.n_blocks {
            let pooled = b.scatter_max(&cells, 3 * h, &net)?;
            let cat = b.concat(&ConcatParams { outer: np as u32, na: 3 * h as u32, nb: 3 * h as u32, _pad: 0 }, &net, &pooled)?;
            net = self.vn_block(&format!("{pre}.blocks.{i}"), &cat, np, h)?;
        }
        let c = self.vn_lin(&format!("{pre}.fc_c"), &net, np, h, nc.c_vec, None)?;
        b.scatter_mean(&cells, nc.c_dim(), &c)
    }

    fn conv(&self, name: &str, x: &B::T, imgs: usize, cin: usize, cout: usize, hw: usize, k: usize, relu: bool) -> Result<B::T> {
        let p = Conv2dParams {
            batch: imgs as u32,
            cin: cin as u32,
            cout: cout as u32,
            h: hw as u32,
            w: hw as u32,
            ksize: k as u32,
            relu: relu as u32,
            _pad: 0,
        };
        self.backend.conv2d(&p, x, self.t(&format!("{name}.weight")), self.t(&format!("{name}.bias")))
    }

    /// The shared U-Net over `imgs` planes `[imgs][c_dim][R][R]` → same shape.
    pub fn unet(&self, fam: Family, x: &B::T, imgs: usize) -> Result<B::T> {
        let nc = &self.cfg.net;
        let pre = format!("{}.unet", fam.prefix());
        let (d, f, c) = (nc.unet_depth, nc.unet_filters, nc.c_dim());
        let b = &self.backend;
        let mut res = self.plane_res(fam);
        let mut skips = Vec::new();
        let mut cur: Option<B::T> = None;
        let mut cin = c;
        for i in 0..d {
            let inp = cur.as_ref().unwrap_or(x);
            let y = self.conv(&format!("{pre}.down.{i}.conv1"), inp, imgs, cin, f << i, res, 3, true)?;
            let y = self.conv(&format!("{pre}.down.{i}.conv2"), &y, imgs, f << i, f << i, res, 3, true)?;
            cin = f << i;
            if i + 1 < d {
                let pooled = b.max_pool(&MaxPoolParams { planes: (imgs * cin) as u32, h: res as u32, w: res as u32, _pad: 0 }, &y)?;
                skips.push((y, res));
                res /= 2;
                cur = Some(pooled);
            } else {
                cur = Some(y);
            }
        }
        for j in 0..d.saturating_sub(1) {
            let (ci, co) = (f << (d - 1 - j), f << (d - 2 - j));
            let name = format!("{pre}.up.{j}");
            let p = ConvTransposeParams { batch: imgs as u32, cin: ci as u32, cout: co as u32, h: res as u32, w: res as u32, _p: [0; 3] };
            let up = b.conv_transpose(
                &p,
                cur.as_ref().unwrap(),
                self.t(&format!("{name}.upconv.weight")),
                self.t(&format!("{name}.upconv.bias")),
            )?;
            res *= 2;
            let (skip, sres) = skips.pop().expect("one skip per level");
            debug_assert_eq!(sres, res);
            let hw = (res * res) as u32;
            let cat = b.concat(&ConcatParams { outer: imgs as u32, na: co as u32 * hw, nb: co as u32 * hw, _pad: 0 }, &up, &skip)?;
            let y = self.conv(&format!("{name}.conv1"), &cat, imgs, 2 * co, co, res, 3, true)?;
            cur = Some(self.conv(&format!("{name}.conv2"), &y, imgs, co, co, res, 3, true)?);
        }
        self.conv(&format!("{pre}.final"), cur.as_ref().unwrap(), imgs, f, c, res, 1, false)
    }

    fn lin(&self, name: &str, x: &B::T, rows: usize, fin: usize, fout: usize, flags: u32, add: Option<&B::T>) -> Result<B::T> {
        let p = LinearParams { rows: rows as u32, fin: fin as u32, fout: fout as u32, flags };
        self.backend.linear(&p, x, self.t(&format!("{name}.weight")), self.t(&format!("{name}.bias")), add)
    }

    /// Occupancy logits of `q` normalized query points per batch element
    /// (`pts [batch][q][3]`) from post-U-Net planes `[batch][3][c_dim][R][R]`.
    pub fn decode(&self, fam: Family, planes: &B::T, pts: &B::T, batch: usize, q: usize) -> Result<B::T> {
        let nc = &self.cfg.net;
        let pre = format!("{}.decoder", fam.prefix());
        let (c, hd) = (nc.c_dim(), nc.dec_hidden);
        let rows = batch * q;
        let tp = TriplaneQueryParams { q: q as u32, batch: batch as u32, res: self.plane_res(fam) as u32, c: c as u32 };
        let feat = self.backend.triplane_query(&tp, planes, pts)?;
        let mut net = self.lin(&format!("{pre}.fc_p"), pts, rows, 3, hd, 0, None)?;
        for i in 0..nc.dec_blocks {
            net = self.lin(&format!("{pre}.fc_c.{i}"), &feat, rows, c, hd, 0, Some(&net))?;
            let h = self.lin(&format!("{pre}.blocks.{i}.fc_0"), &net, rows, hd, hd, linear::RELU_IN, None)?;
            net = self.lin(&format!("{pre}.blocks.{i}.fc_1"), &h, rows, hd, hd, linear::RELU_IN, Some(&net))?;
        }
        self.lin(&format!("{pre}.fc_out"), &net, rows, hd, 1, linear::RELU_IN, None)
    }

    /// Global encoder: `pts [scenes][n][3]` in each scene's global normalized frame
    /// → `T_global_post [scenes][3][c_dim][R][R]`.
    pub fn global_encode(&self, pts: &B::T, scenes: usize, n: usize) -> Result<B::T> {
        let pre = self.encode_points(Family::Global, pts, scenes, n)?;
        self.unet(Family::Global, &pre, scenes * 3)
    }

    /// Local encoder over `crops` crops at once: `pts [crops][n_local][3]` in local
    /// normalized coords; `crop_rec [crops][16]` (R row-major, crop centre, crop
    /// size, scene index, pad); `scenes [S][4]` (centre, scene size); `global`
    /// the scenes' `T_global_post`; `counts [crops]` points in each crop before
    /// resampling, when known: crops with 0 get zero point features (SPEC §3.6).
    /// Returns `T_local_post [crops][3][c_dim][Rl][Rl]`. With
    /// `cfg.local.residual == false` the global field is not added.
    pub fn local_encode(
        &self,
        pts: &B::T,
        crops: usize,
        crop_rec: &B::T,
        scenes: &B::T,
        global: &B::T,
        counts: Option<&B::T>,
    ) -> Result<B::T> {
        let n = self.cfg.local.n_local;
        let pre = self.encode_points(Family::Local, pts, crops, n)?;
        if let Some(c) = counts {
            let rl = self.cfg.local.plane_res;
            let per = (3 * self.cfg.net.c_dim() * rl * rl) as u32;
            let p = crate::kernels::crop_mask::CropMaskParams { crops: crops as u32, per, ..Default::default() };
            self.backend.run(&p, bufs!(counts: c => planes: &pre))?;
        }
        if self.cfg.local.residual {
            let p = LocalResidualParams {
                crops: crops as u32,
                res_l: self.cfg.local.plane_res as u32,
                c: self.cfg.net.c_dim() as u32,
                res_g: self.cfg.plane_res as u32,
            };
            self.backend.local_residual(&p, crop_rec, scenes, global, &pre)?;
        }
        self.unet(Family::Local, &pre, crops * 3)
    }
}

impl<B: Backend> Net<B> {
    fn triplane_feats(&self, planes: &B::T, pts: &B::T, q: usize) -> Result<B::T> {
        let tp = TriplaneQueryParams { q: q as u32, batch: 1, res: self.cfg.plane_res as u32, c: self.cfg.net.c_dim() as u32 };
        self.backend.triplane_query(&tp, planes, pts)
    }

    /// Grasp generation module (SPEC §3.4) on `m` world-frame contacts
    /// `[m][3]` of one scene (`scene [4]` = centre, scene size; `planes` its
    /// `T_global_post`). Returns `[m][16]` records: R row-major (9), t (3) of
    /// the gripper frame (SPEC §1), p_g, offset (m), graspability logit, 0.
    pub fn grasp_heads(&self, planes: &B::T, contacts: &B::T, scene: &B::T, m: usize) -> Result<B::T> {
        let g = &self.cfg.grasp;
        let c = self.cfg.net.c_dim();
        let b = &self.backend;
        let pp = PosePointsParams { m: m as u32, nq: g.n_queries as u32, mode: MODE_TRANSLATE, stride: 3 };
        let q = b.pose_points(&pp, contacts, self.t("grasp.query_offsets"), scene)?;
        let f = self.triplane_feats(planes, &q, m * g.n_queries)?;
        let z = self.lin("grasp.proj", &f, m * g.n_queries, c, g.g_lat, linear::RELU_OUT, None)?;
        let din = g.n_queries * g.g_lat;
        let mut outs = Vec::new();
        for (head, nout) in [("graspability", 1usize), ("approach", 3), ("baseline", 3), ("offset", 1)] {
            let h0 = self.lin(&format!("grasp.{head}.0"), &z, m, din, g.head_hidden, linear::RELU_OUT, None)?;
            let h1 = self.lin(&format!("grasp.{head}.1"), &h0, m, g.head_hidden, g.head_hidden, linear::RELU_OUT, None)?;
            outs.push((self.lin(&format!("grasp.{head}.2"), &h1, m, g.head_hidden, nout, 0, None)?, nout));
        }
        let mut it = outs.into_iter();
        let (mut cat, mut width) = it.next().unwrap();
        for (t, n) in it {
            cat = b.concat(&ConcatParams { outer: m as u32, na: width as u32, nb: n as u32, _pad: 0 }, &cat, &t)?;
            width += n;
        }
        b.grasp_pose(&GraspPoseParams { m: m as u32, depth: self.cfg.gripper.depth, _p: [0; 2] }, contacts, &cat)
    }

    /// Critic descriptors (SPEC §3.5) of `m` grasps, `poses [m][stride]`
    /// starting with R row-major and t (stride 12 for poses, 16 for grasp
    /// records): `[m][Nq·f_lat]`.
    pub fn critic_descriptors(&self, planes: &B::T, poses: &B::T, stride: u32, scene: &B::T, m: usize) -> Result<B::T> {
        let k = &self.cfg.critic;
        let pp = PosePointsParams { m: m as u32, nq: k.n_queries as u32, mode: MODE_POSE, stride };
        let q = self.backend.pose_points(&pp, poses, self.t("critic.query_points"), scene)?;
        let f = self.triplane_feats(planes, &q, m * k.n_queries)?;
        self.lin("critic.proj", &f, m * k.n_queries, self.cfg.net.c_dim(), k.f_lat, linear::RELU_OUT, None)
    }

    /// Critic logits of ordered pairs `pairs [P][2]` (grasp indices as f32) from
    /// `m` descriptors: `[P]`. The first layer is split per grasp (SPEC §3.5).
    pub fn critic_logits(&self, desc: &B::T, m: usize, pairs: &B::T, np: usize) -> Result<B::T> {
        let k = &self.cfg.critic;
        let d = k.n_queries * k.f_lat;
        let b = &self.backend;
        let p = LinearParams { rows: m as u32, fin: d as u32, fout: k.hidden[0] as u32, flags: 0 };
        let u = b.linear(&p, desc, self.t("critic.mlp.0.weight_a"), self.t("critic.mlp.0.bias"), None)?;
        let v = b.linear(&p, desc, self.t("critic.mlp.0.weight_b"), self.t("zeros"), None)?;
        let h = b.critic_pairs(&CriticPairsParams { pairs: np as u32, hid: k.hidden[0] as u32, _p: [0; 2] }, pairs, &u, &v)?;
        let h2 = self.lin("critic.mlp.1", &h, np, k.hidden[0], k.hidden[1], linear::RELU_OUT, None)?;
        self.lin("critic.mlp.2", &h2, np, k.hidden[1], 1, 0, None)
    }
}
