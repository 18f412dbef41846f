// VN leaky ReLU, given d = W_d x (computed by vn_linear):
// q = x if <x, d> >= 0 else x - <x, d> / (|d|^2 + 1e-6) d;  y = 0.2 x + 0.8 q.
// One invocation per vector channel (point, channel).

struct Params {
    count: u32,
    _p0: u32,
    _p1: u32,
    _p2: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> x: array<f32>;
@group(0) @binding(2) var<storage, read> d: array<f32>;
@group(0) @binding(3) var<storage, read_write> y: array<f32>;

@compute @workgroup_size(256)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = (wid.x + wid.y * nwg.x) * 256u + lid;
    if (i >= P.count) {
        return;
    }
    let b = 3u * i;
    let xv = vec3<f32>(x[b], x[b + 1u], x[b + 2u]);
    let dv = vec3<f32>(d[b], d[b + 1u], d[b + 2u]);
    let dot_xd = dot(xv, dv);
    var q = xv;
    if (dot_xd < 0.0) {
        q = xv - (dot_xd / (dot(dv, dv) + 1e-6)) * dv;
    }
    let r = 0.2 * xv + 0.8 * q;
    y[b] = r.x;
    y[b + 1u] = r.y;
    y[b + 2u] = r.z;
}
