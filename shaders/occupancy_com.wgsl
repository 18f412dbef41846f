// Centre-of-mass estimate (issue 10). mode 0: from the decoded global
// occupancy, the mean of the grid points with logit > thr, mapped to the world
// by the scene's normalization, or the cloud's mean when none is occupied.
// mode 1: the scene's centre (the cloud's bounding-box centre; stats occupied
// and fallback 0), reading no logits, points or cloud. Then the centres
// the physics pair score tests: the estimate (weight P.weight) and, with
// ncom = 5, the estimate +x, -x, +y, -y by P.offset (weight (1 - weight)/4).
//   logits [Q], pts [Q][3] (global normalized), cloud [N][3] (world),
//   scene [4] → coms [C][4] (x, y, z, weight), stats[STAT_COM..+4] =
//   (occupied, fallback 0/1, estimate x, y). One workgroup; strided partial sums, then a tree.

struct Params {
    q: u32,
    n: u32,
    ncom: u32,
    mode: u32,
    offset: f32,
    weight: f32,
    thr: f32,
    _p2: f32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> logits: array<f32>;
@group(0) @binding(2) var<storage, read> pts: array<f32>;
@group(0) @binding(3) var<storage, read> cloud: array<f32>;
@group(0) @binding(4) var<storage, read> scene: array<f32>;
@group(0) @binding(5) var<storage, read_write> coms: array<f32>;
@group(0) @binding(6) var<storage, read_write> stats: array<f32>;

var<workgroup> part: array<vec4<f32>, 256>;
var<workgroup> cpart: array<vec3<f32>, 256>;

@compute @workgroup_size(256)
fn main(@builtin(local_invocation_index) t: u32) {
    var acc = vec4<f32>(0.0);
    let occ = P.mode == 0u;
    for (var i = t; occ && i < P.q; i += 256u) {
        if (logits[i] > P.thr) {
            acc += vec4<f32>(pts[3u * i], pts[3u * i + 1u], pts[3u * i + 2u], 1.0);
        }
    }
    var cacc = vec3<f32>(0.0);
    for (var i = t; occ && i < P.n; i += 256u) {
        cacc += vec3<f32>(cloud[3u * i], cloud[3u * i + 1u], cloud[3u * i + 2u]);
    }
    part[t] = acc;
    cpart[t] = cacc;
    workgroupBarrier();
    for (var w = 128u; w > 0u; w /= 2u) {
        if (t < w) {
            part[t] += part[t + w];
            cpart[t] += cpart[t + w];
        }
        workgroupBarrier();
    }
    if (t != 0u) {
        return;
    }
    let cnt = part[0].w;
    var est = cpart[0] / f32(max(P.n, 1u));
    if (!occ) {
        est = vec3<f32>(scene[0], scene[1], scene[2]);
    } else if (cnt > 0.0) {
        est = vec3<f32>(scene[0], scene[1], scene[2]) + scene[3] * part[0].xyz / cnt;
    }
    var w0 = 1.0;
    if (P.ncom > 1u) {
        w0 = P.weight;
    }
    coms[0] = est.x;
    coms[1] = est.y;
    coms[2] = est.z;
    coms[3] = w0;
    let rest = (1.0 - P.weight) / 4.0;
    for (var k = 1u; k < min(P.ncom, 5u); k++) {
        var c = est;
        var sg = -1.0;
        if (k % 2u == 1u) {
            sg = 1.0;
        }
        c[(k - 1u) / 2u] += sg * P.offset;
        coms[4u * k] = c.x;
        coms[4u * k + 1u] = c.y;
        coms[4u * k + 2u] = c.z;
        coms[4u * k + 3u] = rest;
    }
    stats[STAT_COM] = cnt;
    stats[STAT_COM + 1u] = select(0.0, 1.0, occ && cnt == 0.0);
    stats[STAT_COM + 2u] = est.x;
    stats[STAT_COM + 3u] = est.y;
}
