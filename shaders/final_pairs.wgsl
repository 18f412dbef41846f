// Validation and output records (SPEC 4 steps 6-7). For each selected pair p
// with slots [k][3] = (pair index, grasp slot A, grasp slot B) (-1 = none): a
// grasp survives if max o_outer < max_outer and max o_inner > min_inner at its
// final pose (evals [2][U][4] from mppi_cost: before, then after refinement)
// and, with max_hits >= 0, at most max_hits observed points lie inside its body
// (hits [U][2] from cloud_hits: body, closing region); the pair keeps its score
// if both survive (validate = 0 keeps every pair). validate = 2 also asks it
// of each grasp's unrefined pose: the same occupancy thresholds on the before
// evals and, with max_hits >= 0, the cloud check on its unrefined counts
// (hits then [2][U][2]: at the final poses, then at the unrefined ones; the
// record keeps the final poses' counts). out [k][44]:
//   0..12 pose A (R row-major, t), 12..24 pose B, 24 width A, 25 width B,
//   26 p_g A, 27 p_g B, 28 pair score, 29 cost before A, 30 cost after A,
//   31 cost before B, 32 cost after B, 33 candidate A, 34 candidate B,
//   35 max o_outer A, 36 max o_inner A, 37 max o_outer B, 38 max o_inner B, 39 0,
//   40 cloud points in body A, 41 in closing region A, 42 body B, 43 closing B.
// fscore [k] = score or -1. Width = min(2 |offset|, max_width), the opening
// the predicted contact offset implies for a centred grasp.

struct Params {
    k: u32,
    validate: u32,
    max_outer: f32,
    min_inner: f32,
    max_width: f32,
    grasps: u32,
    max_hits: f32,
    _p1: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> slots: array<f32>;
@group(0) @binding(2) var<storage, read> scores: array<f32>;
@group(0) @binding(3) var<storage, read> poses: array<f32>;
@group(0) @binding(4) var<storage, read> cand: array<f32>;
@group(0) @binding(5) var<storage, read> uniq: array<f32>;
@group(0) @binding(6) var<storage, read> evals: array<f32>;
@group(0) @binding(7) var<storage, read> hits: array<f32>;
@group(0) @binding(8) var<storage, read_write> out: array<f32>;
@group(0) @binding(9) var<storage, read_write> fscore: array<f32>;

@compute @workgroup_size(64)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let p = (wid.x + wid.y * nwg.x) * 64u + lid;
    if (p >= P.k) {
        return;
    }
    let o = PAIR_LEN * p;
    for (var i = 0u; i < PAIR_LEN; i = i + 1u) {
        out[o + i] = 0.0;
    }
    let s = slots[3u * p];
    if (s < 0.0) {
        fscore[p] = -1.0;
        return;
    }
    var ok = true;
    for (var e = 0u; e < 2u; e = e + 1u) {
        let u = u32(slots[3u * p + 1u + e]);
        let c = u32(uniq[u]);
        for (var i = 0u; i < POSE_LEN; i = i + 1u) {
            out[o + PAIR_POSE + POSE_LEN * e + i] = poses[POSE_LEN * u + i];
        }
        out[o + PAIR_WIDTH + e] = min(2.0 * abs(cand[GRASP_LEN * c + GRASP_OFFSET]), P.max_width);
        out[o + PAIR_GRASPABILITY + e] = cand[GRASP_LEN * c + GRASP_PG];
        out[o + PAIR_COST + 2u * e] = evals[4u * u];
        out[o + PAIR_COST + 2u * e + 1u] = evals[4u * (P.grasps + u)];
        out[o + PAIR_CANDIDATE + e] = f32(c);
        out[o + PAIR_OCCUPANCY + 2u * e] = evals[4u * (P.grasps + u) + 1u];
        out[o + PAIR_OCCUPANCY + 2u * e + 1u] = evals[4u * (P.grasps + u) + 2u];
        out[o + PAIR_CLOUD + 2u * e] = hits[2u * u];
        out[o + PAIR_CLOUD + 2u * e + 1u] = hits[2u * u + 1u];
        if (!(evals[4u * (P.grasps + u) + 1u] < P.max_outer && evals[4u * (P.grasps + u) + 2u] > P.min_inner)) {
            ok = false;
        }
        if (P.max_hits >= 0.0 && hits[2u * u] > P.max_hits) {
            ok = false;
        }
        if (P.validate == 2u) {
            if (!(evals[4u * u + 1u] < P.max_outer && evals[4u * u + 2u] > P.min_inner)) {
                ok = false;
            }
            if (P.max_hits >= 0.0 && hits[2u * (P.grasps + u)] > P.max_hits) {
                ok = false;
            }
        }
    }
    let sc = scores[u32(s)];
    out[o + PAIR_SCORE] = sc;
    if (ok || P.validate == 0u) {
        fscore[p] = sc;
    } else {
        fscore[p] = -1.0;
    }
}
