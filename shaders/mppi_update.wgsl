// MPPI update per grasp slot (SPEC 5): w_i = softmax(-(J_i - J_min) / lambda),
// mu = sum w_i xi_i, Sigma = decay * sum w_i (xi_i - mu)(xi_i - mu)^T + floor I.
// cost [U*T][4], xi [U*T][6] -> mu [U][6], sigma [U][36] (row-major), over the
// first S of the T = stride samples of each grasp (stride 0: T = S).
// Slots u >= stats[3] are left unchanged.

struct Params {
    grasps: u32,
    samples: u32,
    lambda: f32,
    decay: f32,
    floor: f32,
    stride: u32,
    _p1: u32,
    _p2: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> cost: array<f32>;
@group(0) @binding(2) var<storage, read> xi: array<f32>;
@group(0) @binding(3) var<storage, read> stats: array<f32>;
@group(0) @binding(4) var<storage, read_write> mu: array<f32>;
@group(0) @binding(5) var<storage, read_write> sigma: array<f32>;

@compute @workgroup_size(64)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let u = (wid.x + wid.y * nwg.x) * 64u + lid;
    if (u >= P.grasps || f32(u) >= stats[STAT_UNIQUE]) {
        return;
    }
    let s0 = u * select(P.samples, P.stride, P.stride > 0u);
    var jmin = 3.0e38;
    for (var s = 0u; s < P.samples; s = s + 1u) {
        jmin = min(jmin, cost[4u * (s0 + s)]);
    }
    var wsum = 0.0;
    var m: array<f32, 6>;
    for (var s = 0u; s < P.samples; s = s + 1u) {
        let w = exp(-(cost[4u * (s0 + s)] - jmin) / P.lambda);
        wsum = wsum + w;
        for (var d = 0u; d < 6u; d = d + 1u) {
            m[d] = m[d] + w * xi[6u * (s0 + s) + d];
        }
    }
    for (var d = 0u; d < 6u; d = d + 1u) {
        m[d] = m[d] / wsum;
    }
    var c: array<f32, 36>;
    for (var s = 0u; s < P.samples; s = s + 1u) {
        let w = exp(-(cost[4u * (s0 + s)] - jmin) / P.lambda) / wsum;
        for (var i = 0u; i < 6u; i = i + 1u) {
            let di = xi[6u * (s0 + s) + i] - m[i];
            for (var j = 0u; j < 6u; j = j + 1u) {
                c[6u * i + j] = c[6u * i + j] + w * di * (xi[6u * (s0 + s) + j] - m[j]);
            }
        }
    }
    for (var i = 0u; i < 6u; i = i + 1u) {
        mu[6u * u + i] = m[i];
        for (var j = 0u; j < 6u; j = j + 1u) {
            var v = P.decay * c[6u * i + j];
            if (i == j) {
                v = v + P.floor;
            }
            sigma[36u * u + 6u * i + j] = v;
        }
    }
}
