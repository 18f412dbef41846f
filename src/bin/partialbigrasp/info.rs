//! `partialbigrasp info`: the adapters, the one chosen and its limits.

pub fn info() -> anyhow::Result<()> {
    let all = partialbigrasp::gpu::list_adapters();
    println!("adapters found: {}", all.len());
    for a in &all {
        println!("  - {} [{} / {}] driver: {}", a.name, a.backend, a.device_type, a.driver);
    }
    match partialbigrasp::gpu::GpuContext::from_env() {
        Ok(ctx) => {
            let l = &ctx.limits;
            println!("chosen: {}", ctx.describe());
            println!("  max storage binding: {} MiB", l.max_storage_buffer_binding_size / (1 << 20));
            println!("  max buffer size: {} MiB", l.max_buffer_size / (1 << 20));
            println!("  max workgroups/dim: {}", l.max_compute_workgroups_per_dimension);
            println!("  max invocations/workgroup: {}", l.max_compute_invocations_per_workgroup);
            println!("  workgroup storage: {} KiB", l.max_compute_workgroup_storage_size / 1024);
            println!("  storage buffers per stage: {}", l.max_storage_buffers_per_shader_stage);
            println!("  timestamp queries: {}", if ctx.timestamps { "yes" } else { "no" });
            println!("CPU reference path: not used (a wgpu adapter is available)");
            if ctx.is_cpu_adapter() {
                println!("note: this adapter is a CPU driver; the kernels run on the CPU through it");
            }
        }
        Err(e) => {
            println!("chosen: none ({e})");
            println!("CPU reference path: WOULD BE USED (no usable wgpu adapter)");
        }
    }
    Ok(())
}
