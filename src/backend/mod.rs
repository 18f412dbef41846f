//! The backend layer: one generic [`Backend::run`] of any [`Kernel`] on three
//! implementations — [`CpuBackend`] (runs the kernel's CPU twin on host
//! vectors), [`GpuBackend`] (records the kernel's launches on one
//! [`Stream`](crate::gpu::Stream), read back only when asked) and
//! [`CountBackend`] (computes nothing, adds up the kernel's work). The network's
//! ops below ([`Backend::vn_linear`], [`Backend::conv2d`], …) are written once,
//! on top of `run`; so are the network ([`crate::model::Net`]) and the pipeline
//! stages. Output sizes, launches and work come from each kernel's module in
//! [`crate::kernels`].

mod count;
mod cpu;
mod gpu;

pub use count::CountBackend;
pub use cpu::{CpuBackend, CpuTensor};
pub use gpu::GpuBackend;

use crate::error::{Error, Result};
use crate::gpu::Counts;
pub use crate::kernels::Work;
use crate::kernels::{
    concat::ConcatParams,
    conv2d::Conv2dParams,
    conv_transpose::ConvTransposeParams,
    critic_pairs::CriticPairsParams,
    csr::{CsrClear, CsrLists, CsrParams},
    grasp_pose::GraspPoseParams,
    linear::{self, LinearParams},
    local_residual::LocalResidualParams,
    max_pool::MaxPoolParams,
    plane_index::PlaneIndexParams,
    pose_points::PosePointsParams,
    scatter_max::{ScatterMax, ScatterParams},
    scatter_mean::ScatterMean,
    triplane_query::TriplaneQueryParams,
    vn_leaky_relu::VnLeakyReluParams,
    vn_linear::VnLinearParams,
    Kernel,
};

/// The buffers of one [`Backend::run`], by binding name, in binding order:
/// built with [`bufs!`](crate::bufs) and checked against the kernel's
/// [`Kernel::BINDINGS`] before any work.
pub struct Bufs<'a, T> {
    /// Read-only buffers.
    pub read: &'a [(&'static str, &'a T)],
    /// Read-write buffers.
    pub write: &'a [(&'static str, &'a T)],
}

impl<T> Bufs<'_, T> {
    /// The buffers, read-only first, once their names are the kernel's bindings.
    pub fn checked<K: Kernel>(&self) -> Result<Vec<&T>> {
        let names = |v: &[(&'static str, &T)]| v.iter().map(|b| b.0).collect::<Vec<_>>();
        let b = K::BINDINGS;
        if names(self.read) != b.read || names(self.write) != b.write {
            return Err(Error::Binding(format!(
                "{} binds {:?} => {:?}, but was given {:?} => {:?}",
                K::SHADER.stem(),
                b.read,
                b.write,
                names(self.read),
                names(self.write)
            )));
        }
        Ok(self.read.iter().chain(self.write).map(|b| b.1).collect())
    }
}

/// The buffers of a [`Backend::run`]: `bufs!(x, w: &wt => y: &out)` names each
/// buffer by its binding (`name` alone uses the variable of that name), the
/// read-only ones before `=>`.
#[macro_export]
macro_rules! bufs {
    (@e $n:ident : $e:expr) => { $e };
    (@e $n:ident) => { $n };
    ($($rn:ident $(: $re:expr)?),* => $($wn:ident $(: $we:expr)?),* $(,)?) => {
        $crate::backend::Bufs {
            read: &[$((stringify!($rn), $crate::bufs!(@e $rn $(: $re)?))),*],
            write: &[$((stringify!($wn), $crate::bufs!(@e $wn $(: $we)?))),*],
        }
    };
}

/// The cell ids and cell → point lists of a point set on its planes.
pub struct Cells<T> {
    /// `[batch][3][n]` global cell id of each point on each plane (`u32` bits).
    pub idx: T,
    /// `[T + 1]` start of each cell's list.
    pub offsets: T,
    /// `[batch·3·n]` point indices (within their batch element), ascending per cell.
    pub list: T,
    /// The shape they were built for.
    pub p: PlaneIndexParams,
}

/// A device the network runs on. Tensors are flat f32 buffers; shapes travel in
/// the params structs.
pub trait Backend {
    /// Tensor handle.
    type T;
    /// Human-readable name of what runs.
    fn name(&self) -> String;
    /// Upload host data.
    fn upload(&self, data: &[f32]) -> Result<Self::T>;
    /// Read a tensor back (on the GPU this submits all recorded work and waits).
    fn read(&self, t: &Self::T) -> Result<Vec<f32>>;
    /// Read several tensors back at once (on the GPU: one copy, one host wait).
    fn read_many(&self, ts: &[&Self::T]) -> Result<Vec<Vec<f32>>> {
        ts.iter().map(|t| self.read(t)).collect()
    }
    /// A tensor of `n` elements for a kernel to write (zero on the CPU, pooled
    /// and undefined on the GPU: every kernel writes its whole output).
    fn alloc(&self, n: usize) -> Result<Self::T>;
    /// Run one kernel: its buffers by binding name ([`bufs!`](crate::bufs)),
    /// outputs written in place; no buffer may be written and bound twice.
    fn run<K: Kernel>(&self, k: &K, bufs: Bufs<'_, Self::T>) -> Result<()>;
    /// Submit recorded work and wait (GPU); nothing on the CPU. For stage timings.
    fn sync(&self) {}
    /// Submit recorded work without waiting (GPU); nothing on the CPU.
    fn flush(&self) {}
    /// Name the pipeline stage whose work is recorded next (device timing labels).
    fn stage(&self, _name: &str) {}
    /// Dispatches, submits and host waits so far, where the backend has a device.
    fn counters(&self) -> Option<Counts> {
        None
    }
    /// The largest tensor (elements) this backend may hold, e.g. the adapter's
    /// storage-binding limit; sizes the refinement's crop chunks. Host backends
    /// use 2²⁵ (128 MiB), the binding limit WebGPU guarantees.
    fn max_tensor_len(&self) -> usize {
        1 << 25
    }
    /// Device time per stage from timestamp queries, where the backend has them.
    fn device_times(&self) -> Option<Vec<(String, f64)>> {
        None
    }

    // ---- the network's ops, written once on top of `run` ----

    /// [`crate::kernels::vn_linear`]: `y = W x (+ add)`.
    fn vn_linear(&self, p: &VnLinearParams, x: &Self::T, w: &Self::T, add: Option<&Self::T>) -> Result<Self::T> {
        let y = self.alloc(p.out_len())?;
        let p = VnLinearParams { add: add.is_some() as u32, ..*p };
        self.run(&p, bufs!(x, w, addend: add.unwrap_or(x) => y: &y))?;
        Ok(y)
    }
    /// [`crate::kernels::vn_leaky_relu`] over `count` vector channels.
    fn vn_leaky_relu(&self, count: usize, x: &Self::T, d: &Self::T) -> Result<Self::T> {
        let y = self.alloc(count * 3)?;
        self.run(&VnLeakyReluParams { count: count as u32, _p: [0; 3] }, bufs!(x, d => y: &y))?;
        Ok(y)
    }
    /// [`crate::kernels::plane_index`] and [`crate::kernels::csr`]: each point's
    /// cell on each plane and the per-cell point lists.
    fn cells(&self, p: &PlaneIndexParams, pts: &Self::T) -> Result<Cells<Self::T>> {
        let cp = CsrParams::new(p.batch, p.n, p.res);
        let (idx, counts) = (self.alloc(cp.entries as usize)?, self.alloc(cp.total as usize)?);
        let (offsets, sums, list) =
            (self.alloc(cp.total as usize + 1)?, self.alloc(cp.nblocks as usize)?, self.alloc(cp.entries as usize)?);
        let (idx_, counts_) = (&idx, &counts);
        self.run(&CsrClear(cp), bufs!(idx: idx_ => counts: counts_, offsets: &offsets, sums: &sums, list: &list))?;
        self.run(p, bufs!(pts => idx: idx_, counts: counts_))?;
        self.run(&CsrLists(cp), bufs!(idx: idx_ => counts: counts_, offsets: &offsets, sums: &sums, list: &list))?;
        Ok(Cells { idx, offsets, list, p: *p })
    }
    /// [`crate::kernels::scatter_max`]: `[batch][n][f]` → pooled, same shape.
    fn scatter_max(&self, cells: &Cells<Self::T>, f: usize, feat: &Self::T) -> Result<Self::T> {
        let p = ScatterParams::on(&cells.p, f);
        let (scratch, pooled) = (self.alloc(p.planes_len())?, self.alloc(p.pooled_len())?);
        let c = cells;
        self.run(&ScatterMax(p), bufs!(feat, idx: &c.idx, offsets: &c.offsets, list: &c.list => scratch: &scratch, pooled: &pooled))?;
        Ok(pooled)
    }
    /// [`crate::kernels::scatter_mean`]: `[batch][n][f]` → `[batch][3][f][R][R]`.
    fn scatter_mean(&self, cells: &Cells<Self::T>, f: usize, feat: &Self::T) -> Result<Self::T> {
        let p = ScatterParams::on(&cells.p, f);
        let planes = self.alloc(p.planes_len())?;
        self.run(&ScatterMean(p), bufs!(feat, offsets: &cells.offsets, list: &cells.list => planes: &planes))?;
        Ok(planes)
    }
    /// [`crate::kernels::conv2d`].
    fn conv2d(&self, p: &Conv2dParams, x: &Self::T, w: &Self::T, b: &Self::T) -> Result<Self::T> {
        let y = self.alloc(p.out_len())?;
        self.run(p, bufs!(x, w, b => y: &y))?;
        Ok(y)
    }
    /// [`crate::kernels::max_pool`].
    fn max_pool(&self, p: &MaxPoolParams, x: &Self::T) -> Result<Self::T> {
        let y = self.alloc(p.out_len())?;
        self.run(p, bufs!(x => y: &y))?;
        Ok(y)
    }
    /// [`crate::kernels::conv_transpose`].
    fn conv_transpose(&self, p: &ConvTransposeParams, x: &Self::T, w: &Self::T, b: &Self::T) -> Result<Self::T> {
        let y = self.alloc(p.out_len())?;
        self.run(p, bufs!(x, w, b => y: &y))?;
        Ok(y)
    }
    /// [`crate::kernels::concat`].
    fn concat(&self, p: &ConcatParams, a: &Self::T, b: &Self::T) -> Result<Self::T> {
        let y = self.alloc(p.out_len())?;
        self.run(p, bufs!(a, b => y: &y))?;
        Ok(y)
    }
    /// [`crate::kernels::triplane_query`].
    fn triplane_query(&self, p: &TriplaneQueryParams, planes: &Self::T, pts: &Self::T) -> Result<Self::T> {
        let out = self.alloc(p.out_len())?;
        self.run(p, bufs!(planes, pts => out: &out))?;
        Ok(out)
    }
    /// [`crate::kernels::linear`]: `y = act(W act(x) + b) (+ add)`.
    fn linear(&self, p: &LinearParams, x: &Self::T, w: &Self::T, b: &Self::T, add: Option<&Self::T>) -> Result<Self::T> {
        let y = self.alloc(p.out_len())?;
        let flags = if add.is_some() { p.flags | linear::ADD } else { p.flags & !linear::ADD };
        self.run(&LinearParams { flags, ..*p }, bufs!(x, w, b, addend: add.unwrap_or(x) => y: &y))?;
        Ok(y)
    }
    /// [`crate::kernels::local_residual`], in place on `local`.
    fn local_residual(&self, p: &LocalResidualParams, crops: &Self::T, scenes: &Self::T, global: &Self::T, local: &Self::T) -> Result<()> {
        self.run(p, bufs!(crops, scenes, global => local))
    }
    /// [`crate::kernels::pose_points`].
    fn pose_points(&self, p: &PosePointsParams, poses: &Self::T, pts: &Self::T, scene: &Self::T) -> Result<Self::T> {
        let out = self.alloc(p.out_len())?;
        self.run(p, bufs!(poses, pts, scene => out: &out))?;
        Ok(out)
    }
    /// [`crate::kernels::grasp_pose`].
    fn grasp_pose(&self, p: &GraspPoseParams, contacts: &Self::T, heads: &Self::T) -> Result<Self::T> {
        let out = self.alloc(p.out_len())?;
        self.run(p, bufs!(contacts, heads => out: &out))?;
        Ok(out)
    }
    /// [`crate::kernels::critic_pairs`].
    fn critic_pairs(&self, p: &CriticPairsParams, pairs: &Self::T, u: &Self::T, v: &Self::T) -> Result<Self::T> {
        let h = self.alloc(p.out_len())?;
        self.run(p, bufs!(pairs, u, v => h: &h))?;
        Ok(h)
    }
}
