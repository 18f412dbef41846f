//! Device buffers: upload, allocation (zeroed or poisoned), readback, and the
//! [`Stream`] that records dispatches into one command encoder until a readback
//! (or [`Stream::flush`]) submits them.

use std::cell::RefCell;
use std::sync::Arc;

use bytemuck::Pod;
use wgpu::util::DeviceExt;

use crate::error::GpuError;
use crate::gpu::context::GpuContext;
use crate::shaders::Shader;

/// Largest workgroup count per dispatch dimension (WebGPU's guaranteed limit).
pub const MAX_GROUPS: u32 = 65_535;

/// A device buffer of `len` 4-byte elements (f32 or u32). Buffers from
/// [`GpuContext::scratch`] go back to the context's pool when dropped.
pub struct GpuTensor {
    pub(crate) buf: wgpu::Buffer,
    /// Number of 4-byte elements.
    pub len: usize,
    pool: Option<Arc<BufferPool>>,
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
    fn class(bytes: u64) -> u64 {
        bytes.max(256).next_power_of_two()
    }
    fn take(&self, bytes: u64) -> Option<wgpu::Buffer> {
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

const USAGE: wgpu::BufferUsages = wgpu::BufferUsages::STORAGE.union(wgpu::BufferUsages::COPY_SRC).union(wgpu::BufferUsages::COPY_DST);

/// Split a 1-D workgroup count into (x, y) with x ≤ 65 535; shaders rebuild the
/// linear id as `wid.x + wid.y * nwg.x` and bounds-check it.
pub fn split_groups(groups: u32) -> [u32; 3] {
    if groups <= MAX_GROUPS {
        [groups.max(1), 1, 1]
    } else {
        let y = groups.div_ceil(MAX_GROUPS);
        [groups.div_ceil(y), y, 1]
    }
}

impl GpuContext {
    fn check_size(&self, len: usize) -> Result<u64, GpuError> {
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
        Ok(bytemuck::cast_slice(&self.read_bytes(t)?).to_vec())
    }

    /// Read u32 data back.
    pub fn read_u32(&self, t: &GpuTensor) -> Result<Vec<u32>, GpuError> {
        Ok(bytemuck::cast_slice(&self.read_bytes(t)?).to_vec())
    }

    fn read_bytes(&self, t: &GpuTensor) -> Result<Vec<u8>, GpuError> {
        let size = (t.len * 4) as u64;
        if size == 0 {
            return Ok(Vec::new());
        }
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc = self.device.create_command_encoder(&Default::default());
        enc.copy_buffer_to_buffer(&t.buf, 0, &staging, 0, size);
        self.queue.submit([enc.finish()]);
        let (tx, rx) = std::sync::mpsc::channel();
        staging.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        self.sync();
        rx.recv().map_err(|e| GpuError::Readback(e.to_string()))?.map_err(|e| GpuError::Readback(e.to_string()))?;
        let view = staging.get_mapped_range(..).map_err(|e| GpuError::Readback(format!("{e:?}")))?;
        let out = view.to_vec();
        drop(view);
        staging.unmap();
        Ok(out)
    }
}

/// Records dispatches into one command encoder; submitted on [`Stream::flush`].
pub struct Stream {
    /// The device this stream records for.
    pub ctx: Arc<GpuContext>,
    enc: RefCell<Option<wgpu::CommandEncoder>>,
    count: RefCell<usize>,
    pool: Arc<BufferPool>,
    profile: Option<RefCell<std::collections::BTreeMap<&'static str, (usize, f64)>>>,
    ts: Option<RefCell<Timestamps>>,
}

/// Device-side timing with timestamp queries: every compute pass writes a begin
/// and an end timestamp; the elapsed device time is summed per stage label.
struct Timestamps {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    next: u32,
    labels: Vec<String>,
    stage: String,
    totals: Vec<(String, f64)>,
}

const TS_PAIRS: u32 = 2048;

impl Stream {
    /// A new, empty stream.
    pub fn new(ctx: &Arc<GpuContext>) -> Self {
        Self { ctx: ctx.clone(), enc: RefCell::new(None), count: RefCell::new(0), pool: Default::default(), profile: None, ts: None }
    }

    /// A buffer of at least `len` elements with UNDEFINED content, from this
    /// stream's pool when one is free (no allocation, no clear); for outputs
    /// that the kernel writes completely. It returns to the pool when dropped.
    /// Use it only in dispatches recorded on this stream (see [`BufferPool`]).
    pub fn scratch(&self, len: usize) -> Result<GpuTensor, GpuError> {
        let bytes = self.ctx.check_size(len)?;
        let buf = match self.pool.take(bytes) {
            Some(b) => b,
            None => self.ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("pooled"),
                size: BufferPool::class(bytes),
                usage: USAGE,
                mapped_at_creation: false,
            }),
        };
        Ok(GpuTensor { buf, len, pool: Some(self.pool.clone()) })
    }

    /// A stream that times every dispatch on the device with timestamp queries,
    /// when the adapter has them (else it behaves like [`Stream::new`]); read the
    /// per-stage sums with [`Stream::device_times`], label stages with [`Stream::set_stage`].
    pub fn timed(ctx: &Arc<GpuContext>) -> Self {
        let mut s = Self::new(ctx);
        if ctx.timestamps {
            let set = ctx.device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count: 2 * TS_PAIRS,
            });
            let resolve = ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timestamps"),
                size: 16 * TS_PAIRS as u64,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            s.ts =
                Some(RefCell::new(Timestamps { set, resolve, next: 0, labels: Vec::new(), stage: String::from("-"), totals: Vec::new() }));
        }
        s
    }

    /// Label the dispatches recorded from now on (for [`Stream::device_times`]).
    pub fn set_stage(&self, name: &str) {
        if let Some(ts) = &self.ts {
            ts.borrow_mut().stage = name.to_string();
        }
    }

    /// Device time per stage label (seconds), from timestamp queries; `None`
    /// when the adapter has no timestamp queries. Submits pending work.
    pub fn device_times(&self) -> Option<Vec<(String, f64)>> {
        self.flush_timestamps();
        self.ts.as_ref().map(|t| t.borrow().totals.clone())
    }

    fn flush_timestamps(&self) {
        let Some(ts) = &self.ts else { return };
        self.flush();
        let mut t = ts.borrow_mut();
        if t.next == 0 {
            return;
        }
        let n = t.next;
        let bytes = 16 * n as u64;
        let staging = self.ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("timestamps readback"),
            size: bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc = self.ctx.device.create_command_encoder(&Default::default());
        enc.resolve_query_set(&t.set, 0..2 * n, &t.resolve, 0);
        enc.copy_buffer_to_buffer(&t.resolve, 0, &staging, 0, bytes);
        self.ctx.queue.submit([enc.finish()]);
        staging.map_async(wgpu::MapMode::Read, .., |_| {});
        self.ctx.sync();
        let period = self.ctx.queue.get_timestamp_period() as f64 * 1e-9;
        if let Ok(view) = staging.get_mapped_range(..) {
            let v: &[u64] = bytemuck::cast_slice(&view);
            for i in 0..n as usize {
                let dt = v[2 * i + 1].saturating_sub(v[2 * i]) as f64 * period;
                let label = t.labels[i].clone();
                match t.totals.iter_mut().find(|(k, _)| *k == label) {
                    Some(e) => e.1 += dt,
                    None => t.totals.push((label, dt)),
                }
            }
        }
        t.next = 0;
        t.labels.clear();
    }

    /// A stream that submits and waits for every dispatch on its own and adds
    /// its wall time to a per-shader total ([`Stream::profile`]). For benchmarks:
    /// it removes all overlap, so the sum exceeds a normal stream's time.
    pub fn profiling(ctx: &Arc<GpuContext>) -> Self {
        Self { profile: Some(RefCell::new(Default::default())), ..Self::new(ctx) }
    }

    /// Per shader stem: (dispatches, seconds), when made with [`Stream::profiling`].
    pub fn profile(&self) -> Vec<(&'static str, usize, f64)> {
        self.profile.as_ref().map_or(Vec::new(), |p| p.borrow().iter().map(|(k, v)| (*k, v.0, v.1)).collect())
    }

    /// Record one dispatch of `shader::entry` with `params` as the uniform and
    /// `bufs` bound in order (read-only ones first, as the shader declares).
    pub fn dispatch<P: Pod>(
        &self,
        shader: Shader,
        entry: &'static str,
        params: &P,
        bufs: &[&GpuTensor],
        groups: [u32; 3],
    ) -> Result<(), GpuError> {
        let kernel = self.ctx.pipelines.get(&self.ctx.device, shader, entry)?;
        let expected = (kernel.n_read + kernel.n_write) as usize;
        assert_eq!(bufs.len(), expected, "{}::{entry} takes {expected} buffers", shader.stem());
        if groups.iter().any(|&g| g > MAX_GROUPS) {
            return Err(GpuError::Limit(format!("{}::{entry}: dispatch {groups:?} exceeds 65535", shader.stem())));
        }
        if groups.contains(&0) {
            return Ok(());
        }
        let ubuf = self.ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("params"),
            contents: bytemuck::bytes_of(params),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let mut entries = vec![wgpu::BindGroupEntry { binding: 0, resource: ubuf.as_entire_binding() }];
        for (i, b) in bufs.iter().enumerate() {
            entries.push(wgpu::BindGroupEntry { binding: 1 + i as u32, resource: b.buf.as_entire_binding() });
        }
        let bg = self.ctx.device.create_bind_group(&wgpu::BindGroupDescriptor { label: None, layout: &kernel.layout, entries: &entries });
        if self.ts.as_ref().is_some_and(|t| t.borrow().next >= TS_PAIRS) {
            self.flush_timestamps();
        }
        let mut tsb = self.ts.as_ref().map(|t| t.borrow_mut());
        let tw = tsb.as_mut().map(|t| {
            let i = t.next;
            t.next += 1;
            let label = t.stage.clone();
            t.labels.push(label);
            i
        });
        let mut slot = self.enc.borrow_mut();
        let enc = slot.get_or_insert_with(|| self.ctx.device.create_command_encoder(&Default::default()));
        {
            let writes = tsb.as_ref().zip(tw).map(|(t, i)| wgpu::ComputePassTimestampWrites {
                query_set: &t.set,
                beginning_of_pass_write_index: Some(2 * i),
                end_of_pass_write_index: Some(2 * i + 1),
            });
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some(entry), timestamp_writes: writes });
            pass.set_pipeline(&kernel.pipeline);
            pass.set_bind_group(0, &bg, &[]);
            pass.dispatch_workgroups(groups[0], groups[1], groups[2]);
        }
        if let Some(prof) = &self.profile {
            let e = slot.take().unwrap();
            self.ctx.sync();
            let t = std::time::Instant::now();
            self.ctx.queue.submit([e.finish()]);
            self.ctx.sync();
            let mut p = prof.borrow_mut();
            let v = p.entry(shader.stem()).or_insert((0, 0.0));
            v.0 += 1;
            v.1 += t.elapsed().as_secs_f64();
        }
        drop(tsb);
        let mut c = self.count.borrow_mut();
        *c += 1;
        // Keep command buffers bounded: submit every 256 dispatches.
        if *c % 256 == 0 && slot.is_some() {
            let e = slot.take().unwrap();
            self.ctx.queue.submit([e.finish()]);
        }
        Ok(())
    }

    /// Submit everything recorded so far.
    pub fn flush(&self) {
        if let Some(e) = self.enc.borrow_mut().take() {
            self.ctx.queue.submit([e.finish()]);
        }
    }

    /// Number of dispatches recorded so far.
    pub fn dispatches(&self) -> usize {
        *self.count.borrow()
    }
}
