// Grasp-aligned crops (SPEC 3.6), one workgroup per crop of a chunk
// [first, first + crops): the cloud points with ||R^T (p - c)||_inf <= size/2, in
// index order, resampled to n_local (more: systematic subsample with a random
// start from the counter RNG (seed, crop); fewer: repeated cyclically), in local
// normalized coords R^T (p - c) / size. Writes pts [crops][n_local][3],
// counts [crops] (points inside before resampling; 0 = empty crop, all-zero
// points) and the chunk's crop records rec_out [crops][16].
// rec [all crops][16] (R row-major, centre, size, ...); scratch [crops][n].

struct Params {
    n: u32,
    n_local: u32,
    first: u32,
    seed: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> cloud: array<f32>;
@group(0) @binding(2) var<storage, read> rec: array<f32>;
@group(0) @binding(3) var<storage, read_write> scratch: array<u32>;
@group(0) @binding(4) var<storage, read_write> pts: array<f32>;
@group(0) @binding(5) var<storage, read_write> counts: array<f32>;
@group(0) @binding(6) var<storage, read_write> rec_out: array<f32>;

@compute @workgroup_size(256)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let k = wid.x + wid.y * nwg.x; // crop within the chunk
    let g = P.first + k;           // crop overall
    let rb = CROP_LEN * g;
    let r = mat3x3<f32>(
        vec3<f32>(rec[rb], rec[rb + 3u], rec[rb + 6u]),
        vec3<f32>(rec[rb + 1u], rec[rb + 4u], rec[rb + 7u]),
        vec3<f32>(rec[rb + 2u], rec[rb + 5u], rec[rb + 8u]));
    let c = vec3<f32>(rec[rb + CROP_CENTRE], rec[rb + CROP_CENTRE + 1u], rec[rb + CROP_CENTRE + 2u]);
    let size = rec[rb + CROP_SIZE];
    let half = 0.5 * size;
    let chunk = (P.n + 255u) / 256u;
    let i0 = min(lid * chunk, P.n);
    let i1 = min(i0 + chunk, P.n);
    var mine = 0u;
    for (var i = i0; i < i1; i = i + 1u) {
        let l = transpose(r) * (vec3<f32>(cloud[3u * i], cloud[3u * i + 1u], cloud[3u * i + 2u]) - c);
        if (max(max(abs(l.x), abs(l.y)), abs(l.z)) <= half) {
            mine = mine + 1u;
        }
    }
    // exclusive scan of the per-invocation counts
    var w = wg_scan(lid, mine) - mine;
    let total = workgroupUniformLoad(&sh[255]);
    for (var i = i0; i < i1; i = i + 1u) {
        let l = transpose(r) * (vec3<f32>(cloud[3u * i], cloud[3u * i + 1u], cloud[3u * i + 2u]) - c);
        if (max(max(abs(l.x), abs(l.y)), abs(l.z)) <= half) {
            scratch[k * P.n + w] = i;
            w = w + 1u;
        }
    }
    storageBarrier();
    workgroupBarrier();
    let off = rng_unit(rng_u32(P.seed, u32(rec[rb + CROP_KEY]), 0x5eedu, 0u));
    for (var j = lid; j < P.n_local; j = j + 256u) {
        var q = vec3<f32>(0.0);
        if (total > 0u) {
            var src = j % total;
            if (total > P.n_local) {
                src = min(u32(floor((f32(j) + off) * f32(total) / f32(P.n_local))), total - 1u);
            }
            let i = scratch[k * P.n + src];
            q = transpose(r) * (vec3<f32>(cloud[3u * i], cloud[3u * i + 1u], cloud[3u * i + 2u]) - c) / size;
        }
        let o = 3u * (k * P.n_local + j);
        pts[o] = q.x;
        pts[o + 1u] = q.y;
        pts[o + 2u] = q.z;
    }
    if (lid == 0u) {
        counts[k] = f32(total);
    }
    if (lid < CROP_LEN) {
        rec_out[CROP_LEN * k + lid] = rec[rb + lid];
    }
}
