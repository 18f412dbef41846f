// Max-pool 2x2, stride 2: x [planes][H][W] -> y [planes][H/2][W/2] (floor).

struct Params {
    planes: u32,
    h: u32,
    w: u32,
    _pad: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> x: array<f32>;
@group(0) @binding(2) var<storage, read_write> y: array<f32>;

@compute @workgroup_size(256)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = (wid.x + wid.y * nwg.x) * 256u + lid;
    let ho = P.h / 2u;
    let wo = P.w / 2u;
    if (i >= P.planes * ho * wo) {
        return;
    }
    let pl = i / (ho * wo);
    let r = i - pl * ho * wo;
    let oy = r / wo;
    let ox = r - oy * wo;
    let base = (pl * P.h + 2u * oy) * P.w + 2u * ox;
    let m = max(max(x[base], x[base + 1u]), max(x[base + P.w], x[base + P.w + 1u]));
    y[i] = m;
}
