// Bilinear triplane query: feature of a point = sum over the three planes of an
// align-corners, border-clamped bilinear sample. planes [B][3][C][R][R],
// pts [B][q][3] normalized -> out [B][q][C]. One invocation per query point.

struct Params {
    q: u32,
    batch: u32,
    res: u32,
    c: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> planes: array<f32>;
@group(0) @binding(2) var<storage, read> pts: array<f32>;
@group(0) @binding(3) var<storage, read_write> out: array<f32>;

@compute @workgroup_size(128)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let e = (wid.x + wid.y * nwg.x) * 128u + lid;
    if (e >= P.q * P.batch) {
        return;
    }
    let b = e / P.q;
    let p = vec3<f32>(pts[3u * e], pts[3u * e + 1u], pts[3u * e + 2u]);
    let rr = P.res * P.res;
    let t0 = bilinear_taps(plane_uv(p, 0u), P.res);
    let t1 = bilinear_taps(plane_uv(p, 1u), P.res);
    let t2 = bilinear_taps(plane_uv(p, 2u), P.res);
    let base = b * 3u * P.c * rr;
    for (var c = 0u; c < P.c; c = c + 1u) {
        out[e * P.c + c] = triplane_sample(base, c, P.c, rr, t0, t1, t2);
    }
}
