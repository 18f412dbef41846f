//! Function-preserving widening (issue 30's capacity branches): a trained
//! model becomes the init of a wider config and computes the same until
//! training moves it.
//!
//! ## The grasp heads ([`widen_grasp`])
//!
//! A model trained with `grasp.g_lat = g, grasp.head_hidden = h` becomes the
//! init of a config with `g' ≥ g, h' ≥ h` and otherwise the same shapes.
//!
//! - `grasp.proj` keeps its `g` output rows; the `g' − g` new rows are the
//!   seeded init (new latent features);
//! - each head's first layer reads query `q`'s latent `l` at column
//!   `q·g' + l`: the old weights move to their new columns, the columns of
//!   the new latents are 0 (so they are unused at first) and the `h' − h`
//!   new hidden units get the seeded init;
//! - the second layer keeps its old block, reads the new units with 0
//!   weights, and its new units get the seeded init;
//! - the output layer reads the new units with 0 weights.
//!
//! Every other tensor must have the same shape in both configs and is copied.
//!
//! ## The plane channels ([`widen_planes`])
//!
//! `net.c_vec = v` becomes `v' ≥ v` (the planes' `c_dim = 3v` becomes `3v'`;
//! a point feature's scalar index is `3k + axis`, so the new channels are the
//! last `3(v' − v)`), in both families, with every other shape the same:
//!
//! - `encoder.fc_c` keeps its `v` rows; the new rows are 0, so the new plane
//!   channels splat as 0;
//! - the U-Net's first convolution reads the new input channels with the
//!   seeded init where they are 0 (the global family; the local one without
//!   the residual), so that `fc_c`'s new rows get a gradient, and with 0 in
//!   the local family with the residual (there the global planes' new
//!   channels are added to them);
//! - `unet.final` keeps its `3v` output rows, and its new rows are the seeded
//!   init (new features);
//! - every reader of the planes (`decoder.fc_c.i`, `grasp.proj`,
//!   `critic.proj`) reads the new channels with 0 weights.

use anyhow::{bail, Result};
use partialbigrasp::model::config::Config;
use partialbigrasp::model::weights::HostTensor;

use crate::layers::Named;
use crate::weights_io::init_named;

/// The four grasp heads.
pub const HEADS: [&str; 4] = ["graspability", "approach", "baseline", "offset"];

/// `old` (trained with `old_cfg`) as named tensors of `new_cfg`; the new
/// units' weights are `init_named(new_cfg, seed)`'s.
pub fn widen_grasp(old: &Named, old_cfg: &Config, new_cfg: &Config, seed: u64) -> Result<Named> {
    let (go, gn) = (old_cfg.grasp.g_lat, new_cfg.grasp.g_lat);
    let (ho, hn) = (old_cfg.grasp.head_hidden, new_cfg.grasp.head_hidden);
    let nq = old_cfg.grasp.n_queries;
    if gn < go || hn < ho || new_cfg.grasp.n_queries != nq {
        bail!(
            "widening the grasp heads needs g_lat and head_hidden at least the init's ({go}, {ho}; asked {gn}, {hn}) and the same n_queries ({nq}; asked {})",
            new_cfg.grasp.n_queries
        );
    }
    let mut out = init_named(new_cfg, seed);
    let grasp_layer =
        |n: &str| n == "grasp.proj.weight" || n == "grasp.proj.bias" || HEADS.iter().any(|h| n.starts_with(&format!("grasp.{h}.")));
    let mut mismatched = Vec::new();
    for (name, t) in out.iter_mut() {
        let Some(o) = old.get(name) else {
            bail!("the init has no tensor {name}");
        };
        if grasp_layer(name) || name.starts_with("gripper.") || name.ends_with("query_offsets") || name.ends_with("query_points") {
            continue;
        }
        if o.shape != t.shape {
            mismatched.push(format!("{name} {:?} → {:?}", o.shape, t.shape));
            continue;
        }
        *t = o.clone();
    }
    if !mismatched.is_empty() {
        bail!("only the grasp heads can be widened; these tensors differ in shape: {}", mismatched.join(", "));
    }
    let get = |n: &str| -> Result<&HostTensor> { old.get(n).ok_or_else(|| anyhow::anyhow!("the init has no tensor {n}")) };
    // proj [g', c]: the old rows
    {
        let (w, b) = (get("grasp.proj.weight")?, get("grasp.proj.bias")?);
        let c = w.shape[1];
        let nw = out.get_mut("grasp.proj.weight").expect("expected tensor");
        nw.data[..go * c].copy_from_slice(&w.data);
        out.get_mut("grasp.proj.bias").expect("expected tensor").data[..go].copy_from_slice(&b.data);
    }
    for h in HEADS {
        let p = |l: &str| format!("grasp.{h}.{l}");
        // layer 0: [h', nq·g']
        let w0 = get(&p("0.weight"))?;
        let n0 = out.get_mut(&p("0.weight")).expect("expected tensor");
        let (ci, cn) = (nq * go, nq * gn);
        for j in 0..ho {
            let row = &mut n0.data[j * cn..(j + 1) * cn];
            row.fill(0.0);
            for q in 0..nq {
                row[q * gn..q * gn + go].copy_from_slice(&w0.data[j * ci + q * go..j * ci + (q + 1) * go]);
            }
        }
        out.get_mut(&p("0.bias")).expect("expected tensor").data[..ho].copy_from_slice(&get(&p("0.bias"))?.data);
        // layer 1: [h', h']
        let w1 = get(&p("1.weight"))?;
        let n1 = out.get_mut(&p("1.weight")).expect("expected tensor");
        for i in 0..ho {
            let row = &mut n1.data[i * hn..(i + 1) * hn];
            row[..ho].copy_from_slice(&w1.data[i * ho..(i + 1) * ho]);
            row[ho..].fill(0.0);
        }
        out.get_mut(&p("1.bias")).expect("expected tensor").data[..ho].copy_from_slice(&get(&p("1.bias"))?.data);
        // layer 2: [out, h']
        let w2 = get(&p("2.weight"))?;
        let n2 = out.get_mut(&p("2.weight")).expect("expected tensor");
        let k = w2.shape[0];
        for i in 0..k {
            let row = &mut n2.data[i * hn..(i + 1) * hn];
            row[..ho].copy_from_slice(&w2.data[i * ho..(i + 1) * ho]);
            row[ho..].fill(0.0);
        }
        out.get_mut(&p("2.bias")).expect("expected tensor").data.copy_from_slice(&get(&p("2.bias"))?.data);
    }
    Ok(out)
}

/// Does `init_cfg` differ from `cfg` in the grasp heads' widths only?
pub fn heads_wider(init_cfg: &Config, cfg: &Config) -> bool {
    let (a, b) = (&init_cfg.grasp, &cfg.grasp);
    (a.g_lat, a.head_hidden) != (b.g_lat, b.head_hidden) && a.n_queries == b.n_queries && a.query_radius == b.query_radius
}

/// What the widened part of a tensor starts as.
#[derive(Clone, Copy, PartialEq)]
enum New {
    /// 0: the new channels are unused at first.
    Zero,
    /// `init_named`'s values.
    Init,
}

/// `old` (trained with `old_cfg`) as named tensors of `new_cfg`, whose
/// `net.c_vec` is at least `old_cfg`'s and whose shapes are otherwise the
/// same; new weights are `init_named(new_cfg, seed)`'s or 0 (module docs).
pub fn widen_planes(old: &Named, old_cfg: &Config, new_cfg: &Config, seed: u64) -> Result<Named> {
    let (vo, vn) = (old_cfg.net.c_vec, new_cfg.net.c_vec);
    if vn < vo {
        bail!("widening the planes needs net.c_vec at least the init's ({vo}; asked {vn})");
    }
    let (co, cn) = (3 * vo, 3 * vn);
    let mut out = init_named(new_cfg, seed);
    let get = |n: &str| -> Result<&HostTensor> { old.get(n).ok_or_else(|| anyhow::anyhow!("the init has no tensor {n}")) };
    let mut mismatched = Vec::new();
    for (name, t) in out.iter_mut() {
        let o = get(name)?;
        // how the tensor carries the plane channels: (the axis, its new size, the rule for the new part)
        let kind = if name.ends_with("encoder.fc_c.weight") {
            Some((0, vn, New::Zero))
        } else if name.ends_with("unet.final.weight") || name.ends_with("unet.final.bias") {
            Some((0, cn, New::Init))
        } else if name.ends_with("unet.down.0.conv1.weight") {
            // the init where its new input channels are 0 (module docs)
            let residual_in = name.starts_with("local.") && new_cfg.local.residual;
            Some((1, cn, if residual_in { New::Zero } else { New::Init }))
        } else if name.ends_with(".weight")
            && (name.contains("decoder.fc_c.") || name == "grasp.proj.weight" || name == "critic.proj.weight")
        {
            Some((1, cn, New::Zero))
        } else {
            None
        };
        let mut expect = o.shape.clone();
        if let Some((axis, n, _)) = kind {
            if axis < expect.len() {
                expect[axis] = n;
            }
        }
        if t.shape != expect {
            mismatched.push(format!("{name} {:?} → {:?}", o.shape, t.shape));
            continue;
        }
        match kind {
            None => *t = o.clone(),
            // [v', h] / [c', …]: the old rows first, the new rows after them
            Some((0, _, rule)) => {
                if rule == New::Zero {
                    t.data.fill(0.0);
                }
                t.data[..o.data.len()].copy_from_slice(&o.data);
            }
            // [out, c', …]: the old input channels at their place in every row
            Some((_, _, rule)) => {
                let per = o.shape[2..].iter().product::<usize>();
                for j in 0..o.shape[0] {
                    let row = &mut t.data[j * cn * per..(j + 1) * cn * per];
                    row[..co * per].copy_from_slice(&o.data[j * co * per..(j + 1) * co * per]);
                    if rule == New::Zero {
                        row[co * per..].fill(0.0);
                    }
                }
            }
        }
    }
    if !mismatched.is_empty() {
        bail!("only net.c_vec can be widened here; these tensors differ otherwise: {}", mismatched.join(", "));
    }
    Ok(out)
}

/// Does `init_cfg` differ from `cfg` in `net.c_vec` only (among the shapes)?
pub fn planes_wider(init_cfg: &Config, cfg: &Config) -> bool {
    let mut a = init_cfg.net.clone();
    a.c_vec = cfg.net.c_vec;
    init_cfg.net.c_vec != cfg.net.c_vec && a == cfg.net && init_cfg.grasp == cfg.grasp && init_cfg.plane_res == cfg.plane_res
}
