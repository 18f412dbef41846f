// Concatenate along the inner axis: a [outer][na], b [outer][nb] -> y [outer][na + nb].
// Serves VN channel concat (outer = points, na = 3 Ca) and plane channel concat
// (outer = images, na = Ca H W).

struct Params {
    outer: u32,
    na: u32,
    nb: u32,
    _pad: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> a: array<f32>;
@group(0) @binding(2) var<storage, read> b: array<f32>;
@group(0) @binding(3) var<storage, read_write> y: array<f32>;

@compute @workgroup_size(256)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = (wid.x + wid.y * nwg.x) * 256u + lid;
    let n = P.na + P.nb;
    if (i >= P.outer * n) {
        return;
    }
    let o = i / n;
    let j = i - o * n;
    if (j < P.na) {
        y[i] = a[o * P.na + j];
    } else {
        y[i] = b[o * P.nb + (j - P.na)];
    }
}
