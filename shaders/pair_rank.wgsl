// The learned pair ranker (pairing = learned): per unordered candidate pair,
// the mean over both orders of sigmoid(MLP(features(A, B))), the features as
// in src/contract/pair_rank.rs (FEATURES = 25): grasp centres t + d a relative
// to the centre-of-mass estimate, baselines (sign fixed), approaches, all in
// the frame x = horizontal A -> B, z = up; widths, graspabilities, the physics
// score s, ln(s + 1e-3), the centre distance. A pair whose physics score is
// < 0 (not a pair) scores -1.
// pairs [P][2] (f32), rec [K][16] candidate grasp records, phys [P],
// coms [4 ncom] (the first centre's x, y are used), weights: mean [25], std [25],
// W1 [H][25], b1 [H], W2 [H][H], b2 [H], w3 [H], b3. One invocation per pair.

struct Params {
    pairs: u32,
    hidden: u32,
    depth: f32,
    max_width: f32,
}

const D: u32 = 25u;
const MAXH: u32 = 64u;

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> pairs: array<f32>;
@group(0) @binding(2) var<storage, read> rec: array<f32>;
@group(0) @binding(3) var<storage, read> phys: array<f32>;
@group(0) @binding(4) var<storage, read> coms: array<f32>;
@group(0) @binding(5) var<storage, read> weights: array<f32>;
@group(0) @binding(6) var<storage, read_write> score: array<f32>;

struct G {
    c: vec3<f32>,
    b: vec3<f32>,
    a: vec3<f32>,
    w: f32,
    g: f32,
}

fn load(i: u32) -> G {
    let o = GRASP_LEN * i;
    let b = vec3<f32>(rec[o], rec[o + 3u], rec[o + 6u]);
    let a = vec3<f32>(rec[o + 1u], rec[o + 4u], rec[o + 7u]);
    let t = vec3<f32>(rec[o + GRASP_T], rec[o + GRASP_T + 1u], rec[o + GRASP_T + 2u]);
    return G(t + P.depth * a, b, a, min(2.0 * abs(rec[o + GRASP_OFFSET]), P.max_width), rec[o + GRASP_PG]);
}

fn logit(ga: G, gb: G, s: f32) -> f32 {
    let d = gb.c - ga.c;
    let hz = sqrt(d.x * d.x + d.y * d.y);
    var x = vec3<f32>(1.0, 0.0, 0.0);
    if (hz > 1e-9) {
        x = vec3<f32>(d.x / hz, d.y / hz, 0.0);
    }
    let y = vec3<f32>(-x.y, x.x, 0.0);
    let com = vec3<f32>(coms[0], coms[1], 0.5 * (ga.c.z + gb.c.z));
    let ra = ga.c - com;
    let rb = gb.c - com;
    var ba = vec3<f32>(dot(x, ga.b), dot(y, ga.b), ga.b.z);
    if (ba.x < 0.0) {
        ba = -ba;
    }
    var bb = vec3<f32>(dot(x, gb.b), dot(y, gb.b), gb.b.z);
    if (bb.x < 0.0) {
        bb = -bb;
    }
    var f: array<f32, 25>;
    f[0] = dot(x, ra);
    f[1] = dot(y, ra);
    f[2] = ra.z;
    f[3] = dot(x, rb);
    f[4] = dot(y, rb);
    f[5] = rb.z;
    f[6] = ba.x;
    f[7] = ba.y;
    f[8] = ba.z;
    f[9] = bb.x;
    f[10] = bb.y;
    f[11] = bb.z;
    f[12] = dot(x, ga.a);
    f[13] = dot(y, ga.a);
    f[14] = ga.a.z;
    f[15] = dot(x, gb.a);
    f[16] = dot(y, gb.a);
    f[17] = gb.a.z;
    f[18] = ga.w;
    f[19] = gb.w;
    f[20] = ga.g;
    f[21] = gb.g;
    f[22] = s;
    f[23] = log(max(s + 1e-3, 1e-6));
    f[24] = length(d);
    for (var i = 0u; i < D; i++) {
        f[i] = (f[i] - weights[i]) / weights[D + i];
    }
    let h = P.hidden;
    var o = 2u * D;
    var h1: array<f32, 64>;
    for (var j = 0u; j < h; j++) {
        var acc = weights[o + h * D + j];
        for (var i = 0u; i < D; i++) {
            acc += weights[o + j * D + i] * f[i];
        }
        h1[j] = max(acc, 0.0);
    }
    o += h * D + h;
    var out = weights[o + h * h + h + h];
    let o3 = o + h * h + h;
    for (var j = 0u; j < h; j++) {
        var acc = weights[o + h * h + j];
        for (var i = 0u; i < h; i++) {
            acc += weights[o + j * h + i] * h1[i];
        }
        out += weights[o3 + j] * max(acc, 0.0);
    }
    return out;
}

fn sig(v: f32) -> f32 {
    return 1.0 / (1.0 + exp(-v));
}

@compute @workgroup_size(64)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let q = (wid.x + wid.y * nwg.x) * 64u + lid;
    if (q >= P.pairs) {
        return;
    }
    let s = phys[q];
    if (s < 0.0) {
        score[q] = -1.0;
        return;
    }
    let ga = load(u32(pairs[2u * q]));
    let gb = load(u32(pairs[2u * q + 1u]));
    score[q] = 0.5 * (sig(logit(ga, gb, s)) + sig(logit(gb, ga, s)));
}
