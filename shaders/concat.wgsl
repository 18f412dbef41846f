// Concatenate along the inner axis: a [outer][na], b [outer][nb] -> y [outer][na + nb].
// Serves VN channel concat (outer = points, na = 3 Ca) and plane channel concat
// (outer = images, na = Ca H W). Each invocation copies up to 4 consecutive
// output elements of one row (the row/segment split is computed once).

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
    let n = P.na + P.nb;
    let per_row = (n + 3u) / 4u;
    let t = (wid.x + wid.y * nwg.x) * 256u + lid;
    if (t >= P.outer * per_row) {
        return;
    }
    let o = t / per_row;
    let j0 = (t - o * per_row) * 4u;
    let j1 = min(j0 + 4u, n);
    let base = o * n;
    for (var j = j0; j < j1; j = j + 1u) {
        if (j < P.na) {
            y[base + j] = a[o * P.na + j];
        } else {
            y[base + j] = b[o * P.nb + (j - P.na)];
        }
    }
}
