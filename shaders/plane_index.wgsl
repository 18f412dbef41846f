// Plane cell index of every point on the three planes, and per-cell counts.
// pts [B][n][3] normalized coords -> idx [B][3][n] holding the global cell id
// (b*3 + plane) * R*R + floor(u R) + R floor(v R); counts[cell] += 1 (atomic,
// the counts buffer must be zero).

struct Params {
    n: u32,
    batch: u32,
    res: u32,
    _pad: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> pts: array<f32>;
@group(0) @binding(2) var<storage, read_write> idx: array<u32>;
@group(0) @binding(3) var<storage, read_write> counts: array<atomic<u32>>;

@compute @workgroup_size(256)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let e = (wid.x + wid.y * nwg.x) * 256u + lid;
    if (e >= P.n * P.batch) {
        return;
    }
    let b = e / P.n;
    let i = e - b * P.n;
    let p = vec3<f32>(pts[3u * e], pts[3u * e + 1u], pts[3u * e + 2u]);
    let rf = f32(P.res);
    for (var pl = 0u; pl < 3u; pl = pl + 1u) {
        let w = plane_uv(p, pl);
        let cu = min(u32(floor(w.x * rf)), P.res - 1u);
        let cv = min(u32(floor(w.y * rf)), P.res - 1u);
        let g = (b * 3u + pl) * P.res * P.res + cu + P.res * cv;
        idx[(b * 3u + pl) * P.n + i] = g;
        atomicAdd(&counts[g], 1u);
    }
}
