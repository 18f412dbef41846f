//! The dispatch [`Stream`]: records kernels into one command encoder and one
//! open compute pass, and submits them on [`Stream::flush`] (a readback, a stage
//! boundary, or a full uniform ring).
//!
//! What a dispatch costs on the host is kept small for real GPUs:
//! - **params** go into a per-stream uniform ring at aligned slots, bound with a
//!   dynamic offset; the ring is written once per submission (`write_buffer`,
//!   ordered before the submission that reads it), so no buffer is created per
//!   dispatch. A full ring flushes first, so a slot is never rewritten before the
//!   submission that read it was queued (the queue orders the two);
//! - **bind groups** are cached by (shader, entry point, storage buffers): the
//!   uniform is the same ring buffer every time, only its offset changes;
//! - **one compute pass** stays open across dispatches until the stage changes
//!   or the stream submits (dispatches in a pass see each other's writes);
//! - **no host wait** unless something is read back, or a caller asks for one.

use std::cell::RefCell;
use std::collections::{BTreeMap, HashMap};
use std::num::NonZeroU64;
use std::sync::Arc;

use bytemuck::Pod;

use crate::error::GpuError;
use crate::gpu::buffer::{BufferPool, GpuTensor, USAGE};
use crate::gpu::context::GpuContext;
use crate::gpu::pipeline::Kernel;
use crate::kernels::{self as k, Shader, MAX_GROUPS};

/// Params slots in one stream's uniform ring (a submission holds at most this many dispatches).
pub const RING_SLOTS: u64 = 1024;
/// Cached bind groups kept before the cache is cleared (they hold their buffers alive).
const BIND_CACHE_MAX: usize = 4096;
const TS_PAIRS: u32 = 2048;

type BindKey = (Shader, &'static str, Vec<wgpu::Buffer>);

struct Recording {
    enc: Option<wgpu::CommandEncoder>,
    pass: Option<wgpu::ComputePass<'static>>,
    /// Params of the dispatches recorded since the last submission, slot by slot.
    staged: Vec<u8>,
    binds: HashMap<BindKey, wgpu::BindGroup>,
    dispatches: usize,
}

/// Device-side timing with timestamp queries: every compute pass writes a begin
/// and an end timestamp; the elapsed device time is summed per stage label.
struct Timestamps {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    next: u32,
    labels: Vec<String>,
    totals: Vec<(String, f64)>,
}

/// Records dispatches; submitted on [`Stream::flush`].
pub struct Stream {
    /// The device this stream records for.
    pub ctx: Arc<GpuContext>,
    rec: RefCell<Recording>,
    ring: wgpu::Buffer,
    slot: u64,
    stage: RefCell<String>,
    pool: Arc<BufferPool>,
    profile: Option<RefCell<BTreeMap<&'static str, (usize, f64)>>>,
    ts: Option<RefCell<Timestamps>>,
}

impl Stream {
    /// A new, empty stream.
    pub fn new(ctx: &Arc<GpuContext>) -> Self {
        let slot = ctx.uniform_slot();
        let ring = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("params ring"),
            size: slot * RING_SLOTS,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Self {
            ctx: ctx.clone(),
            rec: RefCell::new(Recording { enc: None, pass: None, staged: Vec::new(), binds: HashMap::new(), dispatches: 0 }),
            ring,
            slot,
            stage: RefCell::new(String::from("-")),
            pool: Default::default(),
            profile: None,
            ts: None,
        }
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

    /// A stream that times every compute pass on the device with timestamp
    /// queries, when the adapter has them (else it behaves like [`Stream::new`]);
    /// read the per-stage sums with [`Stream::device_times`], label stages with
    /// [`Stream::set_stage`].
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
            s.ts = Some(RefCell::new(Timestamps { set, resolve, next: 0, labels: Vec::new(), totals: Vec::new() }));
        }
        s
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

    /// Label the dispatches recorded from now on: ends the open compute pass, so
    /// each stage has its own pass (and its own device time on a timed stream).
    pub fn set_stage(&self, name: &str) {
        self.rec.borrow_mut().pass = None;
        *self.stage.borrow_mut() = name.to_string();
    }

    /// Device time per stage label (seconds), from timestamp queries; `None`
    /// when the adapter has no timestamp queries. Submits pending work and waits.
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
        self.ctx.submit([enc.finish()]);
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

    /// Record every launch of a kernel ([`k::Kernel::launches`]), with `bufs` in
    /// the binding order of `K::BINDINGS`.
    pub fn run<K: k::Kernel>(&self, kernel: &K, bufs: &[&GpuTensor]) -> Result<(), GpuError> {
        for l in kernel.launches() {
            self.dispatch(K::SHADER, l.entry, &l.params, bufs, l.groups)?;
        }
        Ok(())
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
        if bufs.len() != expected {
            return Err(GpuError::Limit(format!("{}::{entry} takes {expected} buffers, got {}", shader.stem(), bufs.len())));
        }
        if groups.iter().any(|&g| g > MAX_GROUPS) {
            return Err(GpuError::Limit(format!("{}::{entry}: dispatch {groups:?} exceeds 65535", shader.stem())));
        }
        if groups.contains(&0) {
            return Ok(());
        }
        let bytes = bytemuck::bytes_of(params);
        debug_assert!(bytes.len() as u64 <= self.slot);
        if self.rec.borrow().staged.len() as u64 + self.slot > self.slot * RING_SLOTS {
            self.flush();
        }
        if self.ts.as_ref().is_some_and(|t| t.borrow().next >= TS_PAIRS) {
            self.flush_timestamps();
        }
        let mut guard = self.rec.borrow_mut();
        let r = &mut *guard;
        let offset = r.staged.len();
        r.staged.extend_from_slice(bytes);
        r.staged.resize(offset + self.slot as usize, 0);
        let bg = self.bind_group(r, &kernel, shader, entry, bufs);
        if r.pass.is_none() {
            let mut tsb = self.ts.as_ref().map(|t| t.borrow_mut());
            let writes = tsb.as_mut().map(|t| {
                let i = t.next;
                t.next += 1;
                t.labels.push(self.stage.borrow().clone());
                wgpu::ComputePassTimestampWrites {
                    query_set: &t.set,
                    beginning_of_pass_write_index: Some(2 * i),
                    end_of_pass_write_index: Some(2 * i + 1),
                }
            });
            let enc = r.enc.get_or_insert_with(|| self.ctx.device.create_command_encoder(&Default::default()));
            let pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: None, timestamp_writes: writes }).forget_lifetime();
            r.pass = Some(pass);
        }
        let pass = r.pass.as_mut().expect("pass opened above");
        pass.set_pipeline(&kernel.pipeline);
        pass.set_bind_group(0, &bg, &[offset as u32]);
        pass.dispatch_workgroups(groups[0], groups[1], groups[2]);
        r.dispatches += 1;
        self.ctx.counters.dispatch();
        drop(guard);
        if let Some(prof) = &self.profile {
            let t = std::time::Instant::now();
            self.flush();
            self.ctx.sync();
            let mut p = prof.borrow_mut();
            let v = p.entry(shader.stem()).or_insert((0, 0.0));
            v.0 += 1;
            v.1 += t.elapsed().as_secs_f64();
        }
        Ok(())
    }

    fn bind_group(&self, r: &mut Recording, kernel: &Kernel, shader: Shader, entry: &'static str, bufs: &[&GpuTensor]) -> wgpu::BindGroup {
        let key: BindKey = (shader, entry, bufs.iter().map(|b| b.buf.clone()).collect());
        if let Some(bg) = r.binds.get(&key) {
            return bg.clone();
        }
        if r.binds.len() >= BIND_CACHE_MAX {
            r.binds.clear();
        }
        let uniform = wgpu::BufferBinding { buffer: &self.ring, offset: 0, size: NonZeroU64::new(self.slot) };
        let mut entries = vec![wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::Buffer(uniform) }];
        for (i, b) in bufs.iter().enumerate() {
            entries.push(wgpu::BindGroupEntry { binding: 1 + i as u32, resource: b.buf.as_entire_binding() });
        }
        let bg = self.ctx.device.create_bind_group(&wgpu::BindGroupDescriptor { label: None, layout: &kernel.layout, entries: &entries });
        r.binds.insert(key, bg.clone());
        bg
    }

    /// Submit everything recorded so far (no wait).
    pub fn flush(&self) {
        let mut r = self.rec.borrow_mut();
        r.pass = None;
        if let Some(enc) = r.enc.take() {
            if !r.staged.is_empty() {
                self.ctx.queue.write_buffer(&self.ring, 0, &r.staged);
            }
            r.staged.clear();
            self.ctx.submit([enc.finish()]);
        }
    }

    /// Submit everything recorded so far and wait for the device.
    pub fn sync(&self) {
        self.flush();
        self.ctx.sync();
    }

    /// Read tensors back with one copy and one host wait (submits pending work first).
    pub fn read_many(&self, ts: &[&GpuTensor]) -> Result<Vec<Vec<f32>>, GpuError> {
        self.flush();
        self.ctx.read_many_f32(ts)
    }

    /// Number of dispatches recorded so far.
    pub fn dispatches(&self) -> usize {
        self.rec.borrow().dispatches
    }
}
