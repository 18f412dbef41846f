//! `partialbigrasp info`: the adapters, the one chosen and its limits.

pub fn info() -> anyhow::Result<()> {
    let all = partialbigrasp::gpu::list_adapters();
    outln!("adapters found: {}", all.len());
    for a in &all {
        outln!("  - {} [{} / {}] driver: {}", a.name, a.backend, a.device_type, a.driver);
    }
    match partialbigrasp::gpu::GpuContext::from_env() {
        Ok(ctx) => {
            let l = &ctx.limits;
            outln!("chosen: {}", ctx.describe());
            outln!("  max storage binding: {} MiB", l.max_storage_buffer_binding_size / (1 << 20));
            outln!("  max buffer size: {} MiB", l.max_buffer_size / (1 << 20));
            outln!("  max workgroups/dim: {}", l.max_compute_workgroups_per_dimension);
            outln!("  max invocations/workgroup: {}", l.max_compute_invocations_per_workgroup);
            outln!("  workgroup storage: {} KiB", l.max_compute_workgroup_storage_size / 1024);
            outln!("  storage buffers per stage: {}", l.max_storage_buffers_per_shader_stage);
            outln!("  timestamp queries: {}", if ctx.timestamps { "yes" } else { "no" });
            outln!("CPU reference path: not used (a wgpu adapter is available)");
            if ctx.is_cpu_adapter() {
                outln!("note: this adapter is a CPU driver; the kernels run on the CPU through it");
            }
        }
        Err(e) => {
            outln!("chosen: none ({e})");
            outln!("CPU reference path: WOULD BE USED (no usable wgpu adapter)");
        }
    }
    Ok(())
}
