// Symmetric pair score (SPEC 3.5 / 4 step 4) over all unordered candidate pairs
// (i < j): score = (sigmoid(l(i,j)) + sigmoid(l(j,i))) / 2 when both are real
// candidates and their grasp centres (t + d a) are at least min_dist apart,
// else -1. logits [2P]: row 2p = (i, j), row 2p + 1 = (j, i).
// pairs [P][2] (f32), rec [K][16] candidate grasp records, stats[1] = candidates.

struct Params {
    pairs: u32,
    depth: f32,
    min_dist: f32,
    _pad: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> logits: array<f32>;
@group(0) @binding(2) var<storage, read> pairs: array<f32>;
@group(0) @binding(3) var<storage, read> rec: array<f32>;
@group(0) @binding(4) var<storage, read> stats: array<f32>;
@group(0) @binding(5) var<storage, read_write> score: array<f32>;

fn centre(g: u32) -> vec3<f32> {
    let b = GRASP_LEN * g;
    return vec3<f32>(rec[b + GRASP_T], rec[b + GRASP_T + 1u], rec[b + GRASP_T + 2u]) + P.depth * vec3<f32>(rec[b + 1u], rec[b + 4u], rec[b + 7u]);
}

@compute @workgroup_size(256)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let p = (wid.x + wid.y * nwg.x) * 256u + lid;
    if (p >= P.pairs) {
        return;
    }
    let i = u32(pairs[2u * p]);
    let j = u32(pairs[2u * p + 1u]);
    let nc = u32(stats[STAT_CANDIDATES]);
    var s = -1.0;
    if (i < nc && j < nc && distance(centre(i), centre(j)) >= P.min_dist) {
        s = 0.5 * (1.0 / (1.0 + exp(-logits[2u * p])) + 1.0 / (1.0 + exp(-logits[2u * p + 1u])));
    }
    score[p] = s;
}
