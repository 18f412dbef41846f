// MPPI cost of each sample (SPEC 5) from occupancy logits at the gripper's
// outer then inner control points: o = sigmoid(logit),
// J = w_free mean(o_outer) + w_collide mean(k_outer largest o_outer)
//     + w_contact (1 - kth largest o_inner) + w_reg |xi|^2
// (w_collide = 0 is the paper's cost; k_outer = 1 makes the collision term the max).
// logits [crops][no + ni], xi [all][6]; writes cost [all][4] at first + crop:
// (J, max o_outer, max o_inner, kth largest o_inner).

struct Params {
    crops: u32,
    first: u32,
    n_outer: u32,
    n_inner: u32,
    k_top: u32,
    w_free: f32,
    w_contact: f32,
    w_reg: f32,
    k_outer: u32,
    w_collide: f32,
    _p0: u32,
    _p1: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> logits: array<f32>;
@group(0) @binding(2) var<storage, read> xi: array<f32>;
@group(0) @binding(3) var<storage, read_write> cost: array<f32>;

fn occ(v: f32) -> f32 {
    return 1.0 / (1.0 + exp(-v));
}

@compute @workgroup_size(64)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let k = (wid.x + wid.y * nwg.x) * 64u + lid;
    if (k >= P.crops) {
        return;
    }
    let g = P.first + k;
    let nq = P.n_outer + P.n_inner;
    let b = k * nq;
    var sum_o = 0.0;
    var max_o = 0.0;
    for (var i = 0u; i < P.n_outer; i = i + 1u) {
        let o = occ(logits[b + i]);
        sum_o = sum_o + o;
        max_o = max(max_o, o);
    }
    var top_o = 0.0;
    for (var a = 0u; a < P.n_outer; a = a + 1u) {
        let oa = occ(logits[b + a]);
        var rank = 0u;
        for (var c = 0u; c < P.n_outer; c = c + 1u) {
            let oc = occ(logits[b + c]);
            if (oc > oa || (oc == oa && c < a)) {
                rank = rank + 1u;
            }
        }
        if (rank < P.k_outer) {
            top_o = top_o + oa;
        }
    }
    top_o = top_o / f32(max(min(P.k_outer, P.n_outer), 1u));
    var max_i = 0.0;
    var kth = 0.0;
    for (var a = 0u; a < P.n_inner; a = a + 1u) {
        let oa = occ(logits[b + P.n_outer + a]);
        max_i = max(max_i, oa);
        var rank = 0u;
        for (var c = 0u; c < P.n_inner; c = c + 1u) {
            let oc = occ(logits[b + P.n_outer + c]);
            if (oc > oa || (oc == oa && c < a)) {
                rank = rank + 1u;
            }
        }
        if (rank == P.k_top - 1u) {
            kth = oa;
        }
    }
    var x2 = 0.0;
    for (var d = 0u; d < 6u; d = d + 1u) {
        x2 = x2 + xi[6u * g + d] * xi[6u * g + d];
    }
    let j = P.w_free * sum_o / f32(max(P.n_outer, 1u)) + P.w_collide * top_o + P.w_contact * (1.0 - kth) + P.w_reg * x2;
    cost[4u * g] = j;
    cost[4u * g + 1u] = max_o;
    cost[4u * g + 2u] = max_i;
    cost[4u * g + 3u] = kth;
}
