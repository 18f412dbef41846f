//! Compute pipelines with explicit bind-group layouts, cached by (shader, entry point).
//!
//! Every kernel uses one bind group: binding 0 is the `Params` uniform (a slot
//! of the stream's uniform ring, bound with a dynamic offset), then the
//! read-only storage buffers, then the read-write ones, in the order the shader
//! declares them ([`crate::kernels::Shader::layout`]).

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use crate::error::GpuError;
use crate::kernels::Shader;

/// A compiled pipeline and the layout of its single bind group.
pub struct Kernel {
    /// The pipeline.
    pub pipeline: wgpu::ComputePipeline,
    /// Layout of bind group 0.
    pub layout: wgpu::BindGroupLayout,
    /// Number of read-only storage buffers (after the uniform).
    pub n_read: u32,
    /// Number of read-write storage buffers (after the read-only ones).
    pub n_write: u32,
}

/// Cache of pipelines keyed by shader and entry point.
#[derive(Default)]
pub struct PipelineCache {
    map: Mutex<HashMap<(Shader, &'static str), Arc<Kernel>>>,
}

fn storage(binding: u32, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

impl PipelineCache {
    /// Get (or build) the pipeline for `shader`'s entry point `entry`.
    pub fn get(&self, device: &wgpu::Device, shader: Shader, entry: &'static str) -> Result<Arc<Kernel>, GpuError> {
        // Held across creation: wgpu error scopes are a per-device stack, so two
        // threads compiling at once would pop each other's scope.
        let mut map = self.map.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(k) = map.get(&(shader, entry)) {
            return Ok(k.clone());
        }
        let (n_read, n_write) = shader.layout(entry);
        let mut entries = vec![wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Uniform, has_dynamic_offset: true, min_binding_size: None },
            count: None,
        }];
        for i in 0..n_read {
            entries.push(storage(1 + i, true));
        }
        for i in 0..n_write {
            entries.push(storage(1 + n_read + i, false));
        }
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some(shader.stem()), entries: &entries });
        let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(shader.stem()),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let src = shader.source();
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(shader.stem()),
            source: wgpu::ShaderSource::Wgsl(src.into()),
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(entry),
            layout: Some(&pl),
            module: &module,
            entry_point: Some(entry),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            cache: None,
        });
        if let Some(err) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Shader { shader: format!("{}::{entry}", shader.stem()), reason: err.to_string() });
        }
        let k = Arc::new(Kernel { pipeline, layout, n_read, n_write });
        map.insert((shader, entry), k.clone());
        Ok(k)
    }
}
