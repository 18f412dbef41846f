// Splatting: per plane cell, the mean of each feature over the cell's points
// (zero for empty cells). feat [B][n][F] -> planes [B][3][F][R][R].

struct Params {
    n: u32,
    batch: u32,
    res: u32,
    f: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> feat: array<f32>;
@group(0) @binding(2) var<storage, read> offsets: array<u32>;
@group(0) @binding(3) var<storage, read> list: array<u32>;
@group(0) @binding(4) var<storage, read_write> planes: array<f32>;

@compute @workgroup_size(256)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let e = (wid.x + wid.y * nwg.x) * 256u + lid;
    let rr = P.res * P.res;
    if (e >= P.batch * 3u * P.f * rr) {
        return;
    }
    // e = ((b*3 + pl) * F + c) * RR + cell
    let cell = e % rr;
    let t0 = e / rr;
    let c = t0 % P.f;
    let bp = t0 / P.f;
    let b = bp / 3u;
    let g = bp * rr + cell;
    let s = offsets[g];
    let t = offsets[g + 1u];
    var acc = 0.0;
    for (var k = s; k < t; k = k + 1u) {
        acc = acc + feat[(b * P.n + list[k]) * P.f + c];
    }
    if (t > s) {
        acc = acc / f32(t - s);
    }
    planes[e] = acc;
}
