//! The network's forward passes (SPEC §3), composed from [`Backend`] ops:
//! VN point encoder → splat → U-Net → triplane occupancy decoder, for the global
//! encoder (one or more scenes) and for the local encoder over many crops at once,
//! including the global residual (SPEC §3.6).

use std::collections::HashMap;

use super::backend::Backend;
use super::config::{Config, NetConfig};
use super::weights::Weights;
use crate::error::Result;
use crate::kernels::{
    concat::ConcatParams, conv2d::Conv2dParams, conv_transpose::ConvTransposeParams, linear, linear::LinearParams,
    local_residual::LocalResidualParams, max_pool::MaxPoolParams, plane_index::PlaneIndexParams,
    triplane_query::TriplaneQueryParams, vn_linear::VnLinearParams,
};

/// Weights resident on a backend, plus the config.
pub struct Net<B: Backend> {
    /// The backend the weights live on.
    pub backend: B,
    /// The config.
    pub cfg: Config,
    w: HashMap<String, B::T>,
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
        Ok(Self { backend, cfg: cfg.clone(), w })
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
            let up = b.conv_transpose(&p, cur.as_ref().unwrap(), self.t(&format!("{name}.upconv.weight")), self.t(&format!("{name}.upconv.bias")))?;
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
    /// the scenes' `T_global_post`. Returns `T_local_post [crops][3][c_dim][Rl][Rl]`.
    /// With `cfg.local.residual == false` the global field is not added.
    pub fn local_encode(&self, pts: &B::T, crops: usize, crop_rec: &B::T, scenes: &B::T, global: &B::T) -> Result<B::T> {
        let n = self.cfg.local.n_local;
        let pre = self.encode_points(Family::Local, pts, crops, n)?;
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
