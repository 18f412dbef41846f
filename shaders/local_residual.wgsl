// Global residual of the local encoder (SPEC 3.6): for every cell centre of every
// local plane of every crop, invert the plane mapping (missing coordinate 0), map
// the local point to the world with the crop's pose, then to the scene's global
// normalized frame, and add the global feature field (sum of three bilinear
// samples of the post-U-Net global planes) to that cell, in place.
// crops [K][16]: R row-major (9), crop centre (3), crop size, scene index, pad(2).
// scenes [S][4]: centre (3), scene size. global [S][3][C][Rg][Rg];
// local [K][3][C][Rl][Rl] (read-write). One invocation per (crop, plane, cell).

struct Params {
    crops: u32,
    res_l: u32,
    c: u32,
    res_g: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> crops: array<f32>;
@group(0) @binding(2) var<storage, read> scenes: array<f32>;
@group(0) @binding(3) var<storage, read> planes: array<f32>;
@group(0) @binding(4) var<storage, read_write> local: array<f32>;

@compute @workgroup_size(128)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let e = (wid.x + wid.y * nwg.x) * 128u + lid;
    let rl2 = P.res_l * P.res_l;
    if (e >= P.crops * 3u * rl2) {
        return;
    }
    let cell = e % rl2;
    let kp = e / rl2;
    let pl = kp % 3u;
    let k = kp / 3u;
    let i = cell % P.res_l;
    let j = cell / P.res_l;
    let rl = f32(P.res_l);
    let a = ((f32(i) + 0.5) / rl - 0.5) * PLANE_PAD;
    let bb = ((f32(j) + 0.5) / rl - 0.5) * PLANE_PAD;
    var ln = vec3<f32>(0.0, a, bb);
    if (pl == 0u) {
        ln = vec3<f32>(a, 0.0, bb);
    } else if (pl == 1u) {
        ln = vec3<f32>(a, bb, 0.0);
    }
    let cb = k * CROP_LEN;
    let pm = ln * crops[cb + CROP_SIZE];
    let w = vec3<f32>(
        crops[cb + 0u] * pm.x + crops[cb + 1u] * pm.y + crops[cb + 2u] * pm.z + crops[cb + CROP_CENTRE],
        crops[cb + 3u] * pm.x + crops[cb + 4u] * pm.y + crops[cb + 5u] * pm.z + crops[cb + CROP_CENTRE + 1u],
        crops[cb + 6u] * pm.x + crops[cb + 7u] * pm.y + crops[cb + 8u] * pm.z + crops[cb + CROP_CENTRE + 2u]);
    let s = u32(crops[cb + CROP_SCENE]);
    let g = (w - vec3<f32>(scenes[4u * s], scenes[4u * s + 1u], scenes[4u * s + 2u])) / scenes[4u * s + 3u];
    let rg2 = P.res_g * P.res_g;
    let t0 = bilinear_taps(plane_uv(g, 0u), P.res_g);
    let t1 = bilinear_taps(plane_uv(g, 1u), P.res_g);
    let t2 = bilinear_taps(plane_uv(g, 2u), P.res_g);
    let base = s * 3u * P.c * rg2;
    for (var c = 0u; c < P.c; c = c + 1u) {
        let li = ((k * 3u + pl) * P.c + c) * rl2 + cell;
        local[li] = local[li] + triplane_sample(base, c, P.c, rg2, t0, t1, t2);
    }
}
