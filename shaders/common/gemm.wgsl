// Shared tile loop for the GEMM-shaped kernels (vn_linear, linear, conv2d,
// conv_transpose): C[m, n] = sum_k A[m, k] * B[k, n].
//
// The kernel that includes this file defines
//   fn gemm_a(m: u32, k: u32) -> f32      (called only for m < M, k < K)
//   fn gemm_b(k: u32, n: u32) -> f32      (called only for k < K, n < N)
//   fn gemm_store(m: u32, n: u32, v: f32) (called only for m < M, n < N)
// and dispatches workgroups of 128 invocations; each workgroup computes a
// 32 x 64 tile of C, each invocation a 4 x 4 register block (vec4 accumulators)
// from 16-deep tiles of A and B staged in workgroup memory.

const GEMM_TM: u32 = 32u;
const GEMM_TN: u32 = 64u;
const GEMM_TK: u32 = 16u;
const GEMM_THREADS: u32 = 128u;

var<workgroup> gemm_sa: array<f32, 512>;  // [TK][TM]
var<workgroup> gemm_sb: array<f32, 1024>; // [TK][TN]

fn gemm_tile(lid: u32, m0: u32, n0: u32, M: u32, N: u32, K: u32) {
    let tm = (lid / 16u) * 4u;
    let tn = (lid % 16u) * 4u;
    var acc0 = vec4<f32>(0.0);
    var acc1 = vec4<f32>(0.0);
    var acc2 = vec4<f32>(0.0);
    var acc3 = vec4<f32>(0.0);
    for (var k0 = 0u; k0 < K; k0 = k0 + GEMM_TK) {
        // A tile: k fastest across invocations (row-major weights read in order).
        for (var i = 0u; i < 4u; i = i + 1u) {
            let e = lid + i * GEMM_THREADS;
            let kk = e % GEMM_TK;
            let mm = e / GEMM_TK;
            var v = 0.0;
            if (m0 + mm < M && k0 + kk < K) {
                v = gemm_a(m0 + mm, k0 + kk);
            }
            gemm_sa[kk * GEMM_TM + mm] = v;
        }
        // B tile: n fastest across invocations.
        for (var i = 0u; i < 8u; i = i + 1u) {
            let e = lid + i * GEMM_THREADS;
            let nn = e % GEMM_TN;
            let kk = e / GEMM_TN;
            var v = 0.0;
            if (n0 + nn < N && k0 + kk < K) {
                v = gemm_b(k0 + kk, n0 + nn);
            }
            gemm_sb[e] = v;
        }
        workgroupBarrier();
        for (var kk = 0u; kk < GEMM_TK; kk = kk + 1u) {
            let ab = kk * GEMM_TM + tm;
            let bb = kk * GEMM_TN + tn;
            let a = vec4<f32>(gemm_sa[ab], gemm_sa[ab + 1u], gemm_sa[ab + 2u], gemm_sa[ab + 3u]);
            let b = vec4<f32>(gemm_sb[bb], gemm_sb[bb + 1u], gemm_sb[bb + 2u], gemm_sb[bb + 3u]);
            acc0 = fma(vec4<f32>(a.x), b, acc0);
            acc1 = fma(vec4<f32>(a.y), b, acc1);
            acc2 = fma(vec4<f32>(a.z), b, acc2);
            acc3 = fma(vec4<f32>(a.w), b, acc3);
        }
        workgroupBarrier();
    }
    var acc = array<vec4<f32>, 4>(acc0, acc1, acc2, acc3);
    for (var r = 0u; r < 4u; r = r + 1u) {
        let m = m0 + tm + r;
        if (m < M) {
            for (var c = 0u; c < 4u; c = c + 1u) {
                let n = n0 + tn + c;
                if (n < N) {
                    gemm_store(m, n, acc[r][c]);
                }
            }
        }
    }
}

// Tile origin for a dispatch of (ceil(N/64) split over x and z, ceil(M/32) on y).
fn gemm_origin(wid: vec3<u32>, nwg: vec3<u32>) -> vec2<u32> {
    let ntile = wid.x + wid.z * nwg.x;
    return vec2<u32>(wid.y * GEMM_TM, ntile * GEMM_TN);
}
