// Local pooling inside the VN encoder: per plane cell, the max of every scalar
// feature over the cell's points (cell_max), then gathered back to each point and
// summed over the three planes (gather). feat [B][n][F]; cells [T][F] scratch.

struct Params {
    n: u32,
    batch: u32,
    res: u32,
    f: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> feat: array<f32>;
@group(0) @binding(2) var<storage, read> idx: array<u32>;
@group(0) @binding(3) var<storage, read> offsets: array<u32>;
@group(0) @binding(4) var<storage, read> list: array<u32>;
@group(0) @binding(5) var<storage, read_write> cells: array<f32>;
@group(0) @binding(6) var<storage, read_write> pooled: array<f32>;

@compute @workgroup_size(256)
fn cell_max(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let e = (wid.x + wid.y * nwg.x) * 256u + lid;
    let rr = P.res * P.res;
    let total = P.batch * 3u * rr;
    if (e >= total * P.f) {
        return;
    }
    let g = e / P.f;
    let c = e - g * P.f;
    let b = g / (3u * rr);
    let s = offsets[g];
    let t = offsets[g + 1u];
    var m = 0.0;
    if (t > s) {
        m = feat[(b * P.n + list[s]) * P.f + c];
        for (var k = s + 1u; k < t; k = k + 1u) {
            m = max(m, feat[(b * P.n + list[k]) * P.f + c]);
        }
    }
    cells[e] = m;
}

@compute @workgroup_size(256)
fn gather(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let e = (wid.x + wid.y * nwg.x) * 256u + lid;
    if (e >= P.batch * P.n * P.f) {
        return;
    }
    let pt = e / P.f;
    let c = e - pt * P.f;
    let b = pt / P.n;
    let i = pt - b * P.n;
    var s = 0.0;
    for (var pl = 0u; pl < 3u; pl = pl + 1u) {
        let g = idx[(b * 3u + pl) * P.n + i];
        s = s + cells[g * P.f + c];
    }
    pooled[e] = s;
}
