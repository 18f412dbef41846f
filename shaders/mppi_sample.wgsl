// MPPI sampling (SPEC 5): for grasp slot u and sample s, xi = mu_u + L_u z with
// L_u the Cholesky factor of Sigma_u and z ~ N(0, I) from the counter RNG
// (seed, u, iter, 6 s + dim); mode 1 uses xi = mu_u, mode 2 xi = 0; mode 3 samples
// s < S-1 as mode 0 and gives the last sample of each grasp xi = 0 (an MPPI
// iteration with the unrefined pose folded in). base [U][16]
// are grasp records (R row-major, t first). The sample
// pose is G_u exp(xi) (body frame), then moved back by standoff along its
// approach (its y axis): G_u exp(xi) T(-standoff y). Writes xi [U*S][6], pose [U*S][12] (R
// row-major, t) and the crop record [U*S][16] (R, crop centre t + d_crop a,
// crop size, scene 0, pad, crop key). The crop key seeds the crop's resampling: the
// sample's index u*S+s in an evaluation of S samples, as if mode 3's zero sample
// (key u) and random samples (key u*(S-1)+s) had been evaluated apart.
// Slots u >= stats[3] (unused) get a far-away pose.

struct Params {
    grasps: u32,
    samples: u32,
    iter: u32,
    seed: u32,
    mode: u32,
    d_crop: f32,
    crop_size: f32,
    standoff: f32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> base: array<f32>;
@group(0) @binding(2) var<storage, read> mu: array<f32>;
@group(0) @binding(3) var<storage, read> sigma: array<f32>;
@group(0) @binding(4) var<storage, read> stats: array<f32>;
@group(0) @binding(5) var<storage, read_write> xi_out: array<f32>;
@group(0) @binding(6) var<storage, read_write> pose_out: array<f32>;
@group(0) @binding(7) var<storage, read_write> crop_out: array<f32>;

@compute @workgroup_size(64)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let e = (wid.x + wid.y * nwg.x) * 64u + lid;
    if (e >= P.grasps * P.samples) {
        return;
    }
    let u = e / P.samples;
    let s = e - u * P.samples;
    var xi: array<f32, 6>;
    let zero_last = P.mode == MODE_SAMPLE_THEN_ZERO && s + 1u == P.samples;
    var key = e;
    if (P.mode == MODE_SAMPLE_THEN_ZERO) {
        key = select(u * (P.samples - 1u) + s, u, zero_last);
    }
    if ((P.mode == MODE_SAMPLE || P.mode == MODE_SAMPLE_THEN_ZERO) && !zero_last) {
        // Cholesky of Sigma (row-major 6x6), lower triangular L.
        var l: array<f32, 36>;
        for (var i = 0u; i < 6u; i = i + 1u) {
            for (var j = 0u; j <= i; j = j + 1u) {
                var acc = sigma[36u * u + 6u * i + j];
                for (var k = 0u; k < j; k = k + 1u) {
                    acc = acc - l[6u * i + k] * l[6u * j + k];
                }
                if (i == j) {
                    l[6u * i + i] = sqrt(max(acc, 1e-12));
                } else {
                    l[6u * i + j] = acc / l[6u * j + j];
                }
            }
        }
        var z: array<f32, 6>;
        for (var d = 0u; d < 6u; d = d + 1u) {
            z[d] = rng_normal(P.seed, u, P.iter, 6u * s + d);
        }
        for (var i = 0u; i < 6u; i = i + 1u) {
            var acc = mu[6u * u + i];
            for (var k = 0u; k <= i; k = k + 1u) {
                acc = acc + l[6u * i + k] * z[k];
            }
            xi[i] = acc;
        }
    } else if (P.mode == MODE_MEAN) {
        for (var d = 0u; d < 6u; d = d + 1u) {
            xi[d] = mu[6u * u + d];
        }
    } else {
        for (var d = 0u; d < 6u; d = d + 1u) {
            xi[d] = 0.0;
        }
    }
    let b = GRASP_LEN * u;
    var rg = mat3x3<f32>(
        vec3<f32>(base[b], base[b + 3u], base[b + 6u]),
        vec3<f32>(base[b + 1u], base[b + 4u], base[b + 7u]),
        vec3<f32>(base[b + 2u], base[b + 5u], base[b + 8u]));
    var tg = vec3<f32>(base[b + GRASP_T], base[b + GRASP_T + 1u], base[b + GRASP_T + 2u]);
    if (f32(u) >= stats[STAT_UNIQUE]) {
        rg = mat3x3<f32>(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), vec3<f32>(0.0, 0.0, 1.0));
        tg = vec3<f32>(1.0e4, 1.0e4, 1.0e4);
    }
    let x = se3_exp(vec3<f32>(xi[0], xi[1], xi[2]), vec3<f32>(xi[3], xi[4], xi[5]));
    let r = rg * x.r;
    let t = rg * x.t + tg - P.standoff * r[1];
    for (var d = 0u; d < 6u; d = d + 1u) {
        xi_out[6u * e + d] = xi[d];
    }
    let o = POSE_LEN * e;
    let c = CROP_LEN * e;
    for (var i = 0u; i < 3u; i = i + 1u) {
        for (var j = 0u; j < 3u; j = j + 1u) {
            pose_out[o + 3u * i + j] = r[j][i];
            crop_out[c + 3u * i + j] = r[j][i];
        }
        pose_out[o + POSE_T + i] = t[i];
        crop_out[c + CROP_CENTRE + i] = t[i] + P.d_crop * r[1][i];
    }
    crop_out[c + CROP_SIZE] = P.crop_size;
    crop_out[c + CROP_SCENE] = 0.0;
    crop_out[c + CROP_KEY - 1u] = 0.0;
    crop_out[c + CROP_KEY] = f32(key);
}
