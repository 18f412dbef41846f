//! The GPU path: every op records a dispatch on one [`Stream`]; nothing is read
//! back until [`Backend::read`].
use std::sync::Arc;

use super::{Backend, Bufs};
use crate::error::Result;
use crate::gpu::{Counts, GpuContext, GpuTensor, Stream};
use crate::kernels::Kernel;

/// The GPU path: every op records a dispatch on one stream; nothing is read back
/// until [`Backend::read`].
pub struct GpuBackend {
    /// The device.
    pub ctx: Arc<GpuContext>,
    /// Where dispatches are recorded.
    pub stream: Stream,
}

impl GpuBackend {
    /// A backend recording on a fresh stream of `ctx`.
    pub fn new(ctx: &Arc<GpuContext>) -> Self {
        Self { ctx: ctx.clone(), stream: Stream::new(ctx) }
    }

    /// A backend whose stream times every dispatch with timestamp queries (when
    /// the adapter has them), for per-stage device times.
    pub fn timed(ctx: &Arc<GpuContext>) -> Self {
        Self { ctx: ctx.clone(), stream: Stream::timed(ctx) }
    }
}

impl Backend for GpuBackend {
    type T = GpuTensor;

    fn name(&self) -> String {
        format!("GPU: {}", self.ctx.describe())
    }
    fn upload(&self, data: &[f32]) -> Result<GpuTensor> {
        Ok(self.ctx.upload_f32(data)?)
    }
    fn read(&self, t: &GpuTensor) -> Result<Vec<f32>> {
        Ok(self.stream.read_many(&[t])?.pop().unwrap_or_default())
    }
    fn read_many(&self, ts: &[&GpuTensor]) -> Result<Vec<Vec<f32>>> {
        Ok(self.stream.read_many(ts)?)
    }
    /// A buffer from the stream's pool: every kernel writes its whole output.
    fn alloc(&self, n: usize) -> Result<GpuTensor> {
        Ok(self.stream.scratch(n)?)
    }
    fn run<K: Kernel>(&self, k: &K, bufs: Bufs<'_, GpuTensor>) -> Result<()> {
        let b = bufs.checked::<K>()?;
        Ok(self.stream.run(k, &b)?)
    }
    fn sync(&self) {
        self.stream.sync();
    }
    fn flush(&self) {
        self.stream.flush();
    }
    fn counters(&self) -> Option<Counts> {
        Some(self.ctx.counters.snapshot())
    }
    fn max_tensor_len(&self) -> usize {
        self.ctx.limits.max_storage_buffer_binding_size as usize / 4
    }
    fn stage(&self, name: &str) {
        self.stream.set_stage(name);
    }
    fn device_times(&self) -> Option<Vec<(String, f64)>> {
        self.stream.device_times()
    }
}
