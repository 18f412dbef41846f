//! Adapter choice and device creation.
//!
//! [`GpuContext::from_env`] honours `WGPU_BACKEND` (e.g. `vulkan`, `gl`) and
//! `WGPU_ADAPTER_NAME` (a case-insensitive substring of the adapter name). Without
//! them it prefers a real GPU (discrete, integrated, virtual), then a CPU driver
//! (lavapipe on Vulkan before llvmpipe on GL). It never picks silently: the chosen
//! adapter is available through [`GpuContext::describe`].

use crate::error::GpuError;
use crate::gpu::pipeline::PipelineCache;

/// One adapter as found on this machine.
#[derive(Debug, Clone)]
pub struct AdapterSummary {
    /// Adapter name as the driver reports it.
    pub name: String,
    /// Backend (Vulkan, Gl, ...).
    pub backend: String,
    /// Device type (DiscreteGpu, Cpu, ...).
    pub device_type: String,
    /// Driver name and info.
    pub driver: String,
}

impl AdapterSummary {
    fn of(info: &wgpu::AdapterInfo) -> Self {
        Self {
            name: info.name.clone(),
            backend: format!("{:?}", info.backend),
            device_type: format!("{:?}", info.device_type),
            driver: format!("{} {}", info.driver, info.driver_info).trim().to_string(),
        }
    }
}

/// A device, its queue and the pipeline cache. Create once, share by reference.
pub struct GpuContext {
    /// The wgpu device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// The adapter it was made from.
    pub adapter: AdapterSummary,
    /// The device's limits (those of the adapter).
    pub limits: wgpu::Limits,
    /// Whether timestamp queries are available.
    pub timestamps: bool,
    pub(crate) pipelines: PipelineCache,
    /// Dispatches, submits and host waits on this device so far.
    pub counters: DeviceCounters,
}

/// Running totals of the device traffic that costs host time on a real GPU.
#[derive(Debug, Default)]
pub struct DeviceCounters {
    dispatches: std::sync::atomic::AtomicUsize,
    submits: std::sync::atomic::AtomicUsize,
    waits: std::sync::atomic::AtomicUsize,
}

/// A snapshot of [`DeviceCounters`] (or a difference of two).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct Counts {
    /// Compute dispatches recorded.
    pub dispatches: usize,
    /// Command-buffer submissions.
    pub submits: usize,
    /// Host waits for the device (poll until idle; every readback is one).
    pub host_waits: usize,
}

impl std::ops::Sub for Counts {
    type Output = Counts;
    fn sub(self, o: Counts) -> Counts {
        Counts { dispatches: self.dispatches - o.dispatches, submits: self.submits - o.submits, host_waits: self.host_waits - o.host_waits }
    }
}

impl DeviceCounters {
    /// The totals now.
    pub fn snapshot(&self) -> Counts {
        use std::sync::atomic::Ordering::Relaxed;
        Counts { dispatches: self.dispatches.load(Relaxed), submits: self.submits.load(Relaxed), host_waits: self.waits.load(Relaxed) }
    }
    pub(crate) fn dispatch(&self) {
        self.dispatches.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    }
    pub(crate) fn submit(&self) {
        self.submits.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    }
}

fn rank(info: &wgpu::AdapterInfo) -> u32 {
    use wgpu::DeviceType::*;
    let t = match info.device_type {
        DiscreteGpu => 50,
        IntegratedGpu => 40,
        VirtualGpu => 30,
        Other => 20,
        Cpu => 10,
    };
    // Among equals prefer Vulkan (lavapipe is faster than GL llvmpipe for compute).
    let b = match info.backend {
        wgpu::Backend::Vulkan | wgpu::Backend::Metal | wgpu::Backend::Dx12 => 2,
        wgpu::Backend::Gl => 1,
        _ => 0,
    };
    t + b
}

fn instance() -> wgpu::Instance {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
    if std::env::var_os("WGPU_BACKEND").is_none() {
        desc.backends = wgpu::Backends::VULKAN | wgpu::Backends::GL | wgpu::Backends::METAL | wgpu::Backends::DX12;
    }
    wgpu::Instance::new(desc)
}

/// Every adapter wgpu can see with the current environment.
pub fn list_adapters() -> Vec<AdapterSummary> {
    let inst = instance();
    pollster::block_on(inst.enumerate_adapters(wgpu::Backends::all())).iter().map(|a| AdapterSummary::of(&a.get_info())).collect()
}

impl GpuContext {
    /// Pick an adapter as described in the module docs and create a device on it.
    pub fn from_env() -> Result<Self, GpuError> {
        let inst = instance();
        let mut adapters = pollster::block_on(inst.enumerate_adapters(wgpu::Backends::all()));
        if adapters.is_empty() {
            return Err(GpuError::NoAdapter("wgpu enumerated no adapters; install mesa-vulkan-drivers for lavapipe".into()));
        }
        if let Ok(want) = std::env::var("WGPU_ADAPTER_NAME") {
            let w = want.to_lowercase();
            adapters.retain(|a| a.get_info().name.to_lowercase().contains(&w));
            if adapters.is_empty() {
                return Err(GpuError::NoAdapter(format!("no adapter name contains WGPU_ADAPTER_NAME='{want}'")));
            }
        }
        adapters.sort_by_key(|a| std::cmp::Reverse(rank(&a.get_info())));
        let mut last_err = String::new();
        for adapter in adapters {
            let info = adapter.get_info();
            let limits = adapter.limits();
            let ts = adapter.features().contains(wgpu::Features::TIMESTAMP_QUERY);
            let features = if ts { wgpu::Features::TIMESTAMP_QUERY } else { wgpu::Features::empty() };
            let desc = wgpu::DeviceDescriptor {
                label: Some("partialbigrasp"),
                required_features: features,
                required_limits: limits.clone(),
                experimental_features: wgpu::ExperimentalFeatures::disabled(),
                memory_hints: wgpu::MemoryHints::Performance,
                trace: wgpu::Trace::Off,
            };
            match pollster::block_on(adapter.request_device(&desc)) {
                Ok((device, queue)) => {
                    return Ok(Self {
                        device,
                        queue,
                        adapter: AdapterSummary::of(&info),
                        limits,
                        timestamps: ts,
                        pipelines: PipelineCache::default(),
                        counters: DeviceCounters::default(),
                    })
                }
                Err(e) => last_err = format!("{}: {e}", info.name),
            }
        }
        Err(GpuError::Device { adapter: "all".into(), reason: last_err })
    }

    /// One line saying which adapter runs, e.g. for logs.
    pub fn describe(&self) -> String {
        format!("{} ({}, {}, driver {})", self.adapter.name, self.adapter.backend, self.adapter.device_type, self.adapter.driver)
    }

    /// Whether the adapter is a CPU driver (lavapipe / llvmpipe).
    pub fn is_cpu_adapter(&self) -> bool {
        self.adapter.device_type == "Cpu" || self.adapter.name.contains("llvmpipe")
    }

    /// Block until all submitted work is done.
    pub fn sync(&self) {
        self.counters.waits.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let _ = self.device.poll(wgpu::PollType::wait_indefinitely());
    }
}

impl GpuContext {
    /// Submit command buffers (counted).
    pub(crate) fn submit(&self, cmds: impl IntoIterator<Item = wgpu::CommandBuffer>) {
        self.counters.submit();
        self.queue.submit(cmds);
    }

    /// Bytes of one params slot in a uniform ring: the adapter's dynamic-offset
    /// alignment, at least 64 (every `Params` struct is at most 32 bytes).
    pub fn uniform_slot(&self) -> u64 {
        (self.limits.min_uniform_buffer_offset_alignment as u64).max(64)
    }
}
