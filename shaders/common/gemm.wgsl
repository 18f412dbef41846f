// Shared tile loop for the GEMM-shaped kernels (vn_linear, linear, conv2d,
// conv_transpose): C[m, n] = sum_k A[m, k] * B[k, n].
//
// The kernel that includes this file defines
//   fn gemm_a(m: u32, k: u32) -> f32      (called only for m < M, k < K)
//   fn gemm_b(k: u32, n: u32) -> f32      (called only for k < K, n < N)
//   fn gemm_store(m: u32, n: u32, v: f32) (called only for m < M, n < N)
// and dispatches workgroups of 128 invocations; each workgroup covers a 32 x 64
// tile of C, each invocation a 4 x 4 register block held in vec4 accumulators.
// Out-of-range rows / columns are clamped for the loads (always valid memory)
// and masked at the store, so the inner loop has no branches. No workgroup
// memory: on CPU drivers (lavapipe) barriers cost more than the reuse saves,
// and on GPUs the 4 x 4 blocking already gives 4 FMAs per load.

const GEMM_TM: u32 = 32u;
const GEMM_TN: u32 = 64u;

fn gemm_tile(lid: u32, m0: u32, n0: u32, M: u32, N: u32, K: u32) {
    let tm = m0 + (lid / 16u) * 4u;
    let tn = n0 + (lid % 16u) * 4u;
    if (tm >= M || tn >= N) {
        return;
    }
    let ma = vec4<u32>(tm, min(tm + 1u, M - 1u), min(tm + 2u, M - 1u), min(tm + 3u, M - 1u));
    let nb = vec4<u32>(tn, min(tn + 1u, N - 1u), min(tn + 2u, N - 1u), min(tn + 3u, N - 1u));
    var acc0 = vec4<f32>(0.0);
    var acc1 = vec4<f32>(0.0);
    var acc2 = vec4<f32>(0.0);
    var acc3 = vec4<f32>(0.0);
    for (var k = 0u; k < K; k = k + 1u) {
        let b = vec4<f32>(gemm_b(k, nb.x), gemm_b(k, nb.y), gemm_b(k, nb.z), gemm_b(k, nb.w));
        acc0 = fma(vec4<f32>(gemm_a(ma.x, k)), b, acc0);
        acc1 = fma(vec4<f32>(gemm_a(ma.y, k)), b, acc1);
        acc2 = fma(vec4<f32>(gemm_a(ma.z, k)), b, acc2);
        acc3 = fma(vec4<f32>(gemm_a(ma.w, k)), b, acc3);
    }
    var acc = array<vec4<f32>, 4>(acc0, acc1, acc2, acc3);
    for (var r = 0u; r < 4u; r = r + 1u) {
        let m = tm + r;
        if (m < M) {
            for (var c = 0u; c < 4u; c = c + 1u) {
                let n = tn + c;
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
