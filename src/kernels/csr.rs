//! Cell → point lists for the scatter kernels (`shaders/csr.wgsl`), built from
//! [`super::plane_index`]'s cell ids and counts: [`CsrClear`] zeroes the counts
//! before plane_index adds to them, [`CsrLists`] scans them into offsets, fills
//! the lists and sorts each one, so every list is in point order and the scatter
//! results are deterministic. `u32` data travels as the bits of `f32` tensors
//! ([`super::as_u32`]).
use super::{as_u32, as_u32_mut, f, groups_1d, split_groups, Bindings, Kernel, Launch, Shader, Work};

/// Params of every csr entry point.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct CsrParams {
    /// Cells T = batch·3·R².
    pub total: u32,
    /// Points per batch element.
    pub n: u32,
    /// batch·3·n index entries.
    pub entries: u32,
    /// ⌈T / 1024⌉ scan blocks.
    pub nblocks: u32,
}

impl CsrParams {
    /// The lists of `batch` point sets of `n` points on planes of `res`².
    pub fn new(batch: u32, n: u32, res: u32) -> Self {
        let total = batch * 3 * res * res;
        Self { total, n, entries: batch * 3 * n, nblocks: total.div_ceil(1024) }
    }
}

/// Buffers of every entry point of `shaders/csr.wgsl`, in binding order.
const BINDINGS: Bindings = Bindings { read: &["idx"], write: &["counts", "offsets", "sums", "list"] };

/// `counts ← 0` (the `clear` entry), before [`super::plane_index`] counts.
#[derive(Clone, Copy, Debug)]
pub struct CsrClear(pub CsrParams);

impl Kernel for CsrClear {
    type Params = CsrParams;
    const SHADER: Shader = Shader::Csr;
    const BINDINGS: Bindings = BINDINGS;
    fn params(&self) -> CsrParams {
        self.0
    }
    fn groups(&self) -> [u32; 3] {
        groups_1d(self.0.total as usize, 256)
    }
    fn launches(&self) -> Vec<Launch<CsrParams>> {
        vec![Launch { entry: "clear", params: self.0, groups: self.groups() }]
    }
    fn work(&self) -> Work {
        Work::new(0.0, f(self.0.total))
    }
    fn twin(&self, _r: &[&[f32]], w: &mut [&mut [f32]]) {
        let [counts, ..] = w else { return };
        counts[..self.0.total as usize].fill(0.0);
    }
}

/// Counts → `offsets [T + 1]` (exclusive scan; `sums` holds each 1024-cell
/// block's start), then `list [entries]`: each cell's point indices (within
/// their batch element), ascending. `counts` ends as it began.
#[derive(Clone, Copy, Debug)]
pub struct CsrLists(pub CsrParams);

impl Kernel for CsrLists {
    type Params = CsrParams;
    const SHADER: Shader = Shader::Csr;
    const BINDINGS: Bindings = BINDINGS;
    fn params(&self) -> CsrParams {
        self.0
    }
    fn groups(&self) -> [u32; 3] {
        groups_1d(self.0.total as usize, 256)
    }
    fn launches(&self) -> Vec<Launch<CsrParams>> {
        let (p, cells) = (self.0, self.groups());
        let l = |entry, groups| Launch { entry, params: p, groups };
        vec![
            l("scan_blocks", split_groups(p.nblocks)),
            l("scan_totals", [1, 1, 1]),
            l("scan_add", cells),
            l("clear", cells),
            l("fill", groups_1d(p.entries as usize, 256)),
            l("sort", cells),
        ]
    }
    fn work(&self) -> Work {
        let (t, e) = (f(self.0.total), f(self.0.entries));
        Work::new(2.0 * t + e, 6.0 * t + 4.0 * e)
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[idx], [counts, offsets, sums, list]) = (r, w) else { return };
        let (p, idx) = (self.0, as_u32(idx));
        let (counts, offsets, sums, list) = (as_u32(counts), as_u32_mut(offsets), as_u32_mut(sums), as_u32_mut(list));
        let total = p.total as usize;
        let mut run = 0u32;
        for g in 0..total {
            if g % 1024 == 0 {
                sums[g / 1024] = run;
            }
            offsets[g] = run;
            run += counts[g];
        }
        offsets[total] = run;
        let mut cursor = offsets[..total].to_vec();
        for (e, &g) in idx[..p.entries as usize].iter().enumerate() {
            list[cursor[g as usize] as usize] = e as u32 % p.n;
            cursor[g as usize] += 1;
        }
    }
}
