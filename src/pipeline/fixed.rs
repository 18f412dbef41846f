//! Per-engine constants of the pipeline, uploaded once: the pair lists of the
//! critic, the gripper's query points, and the refinement's crop chunk.
use crate::backend::{Backend, CountBackend};
use crate::error::Result;
use crate::kernels::occupancy_com::OccupancyComParams;
use crate::model::config::Pairing;
use crate::model::{Family, Net, Weights};

/// Crops per local-encoder batch at most, whatever the adapter allows (bounds
/// host memory on the CPU path and the tile of query points below).
pub const CROP_CHUNK_MAX: usize = 4096;

/// Per-engine constant buffers and sizes.
pub struct Fixed<B: Backend> {
    /// Candidates the pair lists were built for.
    pub k: usize,
    /// `[P][2]` unordered candidate pairs (i < j), as f32.
    pub pairs_u: B::T,
    /// `[2P][2]` ordered pairs (i, j), (j, i), as f32.
    pub pairs_o: B::T,
    /// `[chunk][nq][3]` gripper query points in the crop frame, tiled per crop.
    pub local_q: B::T,
    /// `[nq][3]` gripper query points (outer, then inner) in the gripper frame.
    pub gripper_q: B::T,
    /// Outer (collision) query points.
    pub n_outer: usize,
    /// Inner (contact) query points.
    pub n_inner: usize,
    /// Crops per local-encoder batch: as many as the backend's largest tensor allows.
    pub crop_chunk: usize,
    /// `(g, [g³][3])` the physics score's centre-of-mass grid for the config's
    /// `physics.com_grid`, when the config ranks pairs by physics (a call with
    /// another size or pairing uploads its own).
    pub com_grid: Option<(usize, B::T)>,
    /// Wait for the device at every stage boundary (per-stage wall times).
    pub timing: bool,
}

impl<B: Backend> Fixed<B> {
    /// Gripper query points (outer + inner).
    pub fn nq(&self) -> usize {
        self.n_outer + self.n_inner
    }
}

/// Unordered (i < j) and ordered ((i, j), (j, i)) pair lists of `k` candidates.
pub fn pair_lists(k: usize) -> (Vec<f32>, Vec<f32>) {
    let mut u = Vec::with_capacity(k * (k - 1));
    let mut o = Vec::with_capacity(2 * k * (k - 1));
    for i in 0..k {
        for j in i + 1..k {
            u.extend([i as f32, j as f32]);
            o.extend([i as f32, j as f32, j as f32, i as f32]);
        }
    }
    (u, o)
}

/// Crops per local-encoder batch for `cfg` on a backend whose largest tensor
/// holds `max_len` elements: the local encoder and decoder of 1024 crops run on
/// the counting backend, and the largest tensor they make, per crop, bounds the
/// chunk (the constant tensors only make this conservative).
pub fn crop_chunk(cfg: &crate::Config, w: &Weights, nq: usize, max_len: usize) -> Result<usize> {
    const PROBE: usize = 1024;
    let count = Net::new(CountBackend::default(), cfg, w)?;
    let c = &count.backend;
    let (pts, rec, scene) = (c.alloc(PROBE * cfg.local.n_local * 3)?, c.alloc(PROBE * 16)?, c.alloc(4)?);
    let planes = c.alloc(3 * cfg.net.c_dim() * cfg.plane_res.pow(2))?;
    let counts = c.alloc(PROBE)?;
    c.reset_largest();
    let post = count.local_encode(&pts, PROBE, &rec, &scene, &planes, Some(&counts))?;
    count.decode(Family::Local, &post, &c.alloc(PROBE * nq * 3)?, PROBE, nq)?;
    let per_crop = c.largest_tensor().div_ceil(PROBE).max(1);
    Ok((max_len / per_crop).clamp(1, CROP_CHUNK_MAX))
}

impl<B: Backend> Fixed<B> {
    /// Build the constant buffers for `net`'s config and the gripper's query
    /// points in `w`; `timing` waits at every stage boundary.
    pub fn new(net: &Net<B>, w: &Weights, timing: bool) -> Result<Self> {
        let cfg = &net.cfg;
        let b = &net.backend;
        let (outer, inner) = (&w.get("gripper.outer_points").data, &w.get("gripper.inner_points").data);
        let k = cfg.inference.n_candidates;
        let (u, o) = pair_lists(k);
        let grip: Vec<f32> = outer.iter().chain(inner).copied().collect();
        let nq = grip.len() / 3;
        let crop_chunk = crop_chunk(cfg, w, nq, b.max_tensor_len())?;
        let mut tile = Vec::with_capacity(crop_chunk * grip.len());
        for _ in 0..crop_chunk {
            for q in grip.chunks(3) {
                tile.extend([q[0] / cfg.local.crop_size, (q[1] - cfg.local.d_crop) / cfg.local.crop_size, q[2] / cfg.local.crop_size]);
            }
        }
        let ph = &cfg.inference;
        let com_grid = match ph.pairing {
            Pairing::Critic => None,
            Pairing::Physics | Pairing::Both | Pairing::Learned => {
                let g = ph.physics.com_grid.max(1);
                Some((g, b.upload(&OccupancyComParams::grid(g))?))
            }
        };
        Ok(Self {
            k,
            pairs_u: b.upload(&u)?,
            pairs_o: b.upload(&o)?,
            local_q: b.upload(&tile)?,
            gripper_q: b.upload(&grip)?,
            n_outer: outer.len() / 3,
            n_inner: inner.len() / 3,
            crop_chunk,
            com_grid,
            timing,
        })
    }
}
