// Row gather: out[i] = src[idx[i]] for rows of `width` floats; idx holds row
// indices as f32, a negative index gives a zero row. One invocation per element.

struct Params {
    rows: u32,
    width: u32,
    _p0: u32,
    _p1: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> src: array<f32>;
@group(0) @binding(2) var<storage, read> idx: array<f32>;
@group(0) @binding(3) var<storage, read_write> out: array<f32>;

@compute @workgroup_size(256)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let e = (wid.x + wid.y * nwg.x) * 256u + lid;
    if (e >= P.rows * P.width) {
        return;
    }
    let r = e / P.width;
    let c = e - r * P.width;
    let s = idx[r];
    if (s < 0.0) {
        out[e] = 0.0;
    } else {
        out[e] = src[u32(s) * P.width + c];
    }
}
