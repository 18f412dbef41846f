//! Device buffers: upload, allocation (zeroed or poisoned), readback, and the
//! pool of reusable scratch buffers that each [`Stream`](super::Stream) owns.

use std::sync::Arc;

use wgpu::util::DeviceExt;

use crate::error::GpuError;
use crate::gpu::context::GpuContext;

/// A device buffer of `len` 4-byte elements (f32 or u32). Buffers from
/// [`GpuContext::scratch`] go back to the context's pool when dropped.
pub struct GpuTensor {
    pub(crate) buf: wgpu::Buffer,
    /// Number of 4-byte elements.
    pub len: usize,
    pub(crate) pool: Option<Arc<BufferPool>>,
}

impl Drop for GpuTensor {
    fn drop(&mut self) {
        if let Some(p) = self.pool.take() {
            p.put(self.buf.clone());
        }
    }
}

/// Free device buffers by power-of-two size class, for reuse across calls.
///
/// Each [`Stream`] owns its pool. That is what makes reuse safe: a buffer goes
/// back when its tensor is dropped, after the dispatches that use it were
/// recorded on this stream, and its next user is recorded on the same stream,
/// later, so it runs later. A pool shared between streams is NOT safe: stream A
/// may drop a buffer whose writes are still unsubmitted, stream B reuse it and
/// read it back, and A's late submission then overwrite B's data (this happened
/// with parallel tests on one context; see `parity::streams_do_not_share_scratch_buffers`).
#[derive(Default)]
pub struct BufferPool {
    free: std::sync::Mutex<std::collections::HashMap<u64, Vec<wgpu::Buffer>>>,
}

impl BufferPool {
    pub(crate) fn class(bytes: u64) -> u64 {
        bytes.max(256).next_power_of_two()
    }
    pub(crate) fn take(&self, bytes: u64) -> Option<wgpu::Buffer> {
        self.free.lock().unwrap_or_else(|e| e.into_inner()).get_mut(&Self::class(bytes)).and_then(|v| v.pop())
    }
    fn put(&self, b: wgpu::Buffer) {
        let mut m = self.free.lock().unwrap_or_else(|e| e.into_inner());
        let v = m.entry(b.size()).or_default();
        if v.len() < 64 {
            v.push(b);
        }
    }
}

impl std::fmt::Debug for GpuTensor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "GpuTensor[{}]", self.len)
    }
}

pub(crate) const USAGE: wgpu::BufferUsages =
    wgpu::BufferUsages::STORAGE.union(wgpu::BufferUsages::COPY_SRC).union(wgpu::BufferUsages::COPY_DST);

impl GpuContext {
    pub(crate) fn check_size(&self, len: usize) -> Result<u64, GpuError> {
        let bytes = (len.max(1) * 4) as u64;
        let max = self.limits.max_storage_buffer_binding_size as u64;
        if bytes > max {
            return Err(GpuError::Limit(format!(
                "a {bytes}-byte buffer exceeds this adapter's max storage binding of {max} bytes; use a smaller batch"
            )));
        }
        Ok(bytes)
    }

    /// Upload f32 data.
    pub fn upload_f32(&self, data: &[f32]) -> Result<GpuTensor, GpuError> {
        self.upload_bytes(bytemuck::cast_slice(data), data.len())
    }

    /// Upload u32 data.
    pub fn upload_u32(&self, data: &[u32]) -> Result<GpuTensor, GpuError> {
        self.upload_bytes(bytemuck::cast_slice(data), data.len())
    }

    fn upload_bytes(&self, bytes: &[u8], len: usize) -> Result<GpuTensor, GpuError> {
        self.check_size(len)?;
        let contents: &[u8] = if bytes.is_empty() { &[0u8; 4] } else { bytes };
        let buf = self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: None, contents, usage: USAGE });
        Ok(GpuTensor { buf, len, pool: None })
    }

    /// A zero-filled buffer of `len` elements.
    pub fn zeros(&self, len: usize) -> Result<GpuTensor, GpuError> {
        let size = self.check_size(len)?;
        let buf = self.device.create_buffer(&wgpu::BufferDescriptor { label: None, size, usage: USAGE, mapped_at_creation: false });
        Ok(GpuTensor { buf, len, pool: None })
    }

    /// A buffer filled with NaN, so any element a kernel fails to write shows up.
    pub fn poisoned(&self, len: usize) -> Result<GpuTensor, GpuError> {
        self.upload_f32(&vec![f32::NAN; len])
    }

    /// Read f32 data back (blocks until all submitted work is done).
    pub fn read_f32(&self, t: &GpuTensor) -> Result<Vec<f32>, GpuError> {
        Ok(self.read_many_f32(&[t])?.pop().unwrap_or_default())
    }

    /// Read u32 data back.
    pub fn read_u32(&self, t: &GpuTensor) -> Result<Vec<u32>, GpuError> {
        Ok(bytemuck::cast_slice(&self.read_f32(t)?).to_vec())
    }

    /// Read several tensors back with one copy submission and one host wait.
    pub fn read_many_f32(&self, ts: &[&GpuTensor]) -> Result<Vec<Vec<f32>>, GpuError> {
        let sizes: Vec<u64> = ts.iter().map(|t| (t.len * 4) as u64).collect();
        let total: u64 = sizes.iter().sum();
        if total == 0 {
            return Ok(ts.iter().map(|_| Vec::new()).collect());
        }
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: total,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc = self.device.create_command_encoder(&Default::default());
        let mut off = 0;
        for (t, &n) in ts.iter().zip(&sizes) {
            if n > 0 {
                enc.copy_buffer_to_buffer(&t.buf, 0, &staging, off, n);
            }
            off += n;
        }
        self.submit([enc.finish()]);
        let (tx, rx) = std::sync::mpsc::channel();
        staging.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        self.sync();
        rx.recv().map_err(|e| GpuError::Readback(e.to_string()))?.map_err(|e| GpuError::Readback(e.to_string()))?;
        let view = staging.get_mapped_range(..).map_err(|e| GpuError::Readback(format!("{e:?}")))?;
        let all: &[f32] = bytemuck::cast_slice(&view);
        let mut out = Vec::with_capacity(ts.len());
        let mut at = 0usize;
        for &n in &sizes {
            let k = n as usize / 4;
            out.push(all[at..at + k].to_vec());
            at += k;
        }
        drop(view);
        staging.unmap();
        Ok(out)
    }
}
