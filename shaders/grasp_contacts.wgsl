// Finger contacts of each candidate grasp from the global occupancy along its
// closing line (issue 10, the physics pair score). The line runs from
// centre - half b to centre + half b (centre = t + d a) in `samples` even
// steps; each finger, closing from its end, meets the object at the first
// occupied sample (logit > thr), placed at the threshold crossing with the free
// sample before it; normals -b (finger 0) and +b (finger 1). No occupied
// sample: fallback 1 takes the predicted width's contacts centre -/+ min(|o|,
// half) b, fallback 0 leaves valid = 0 (fallback 2: always the width's). A slot
// past the candidates (stats[STAT_CANDIDATES]): all zero, valid = 0.
//   cand [K][16] grasp records, occ [K][S] logits → contacts [K][16]:
//   p0 (3), n0 (3), p1 (3), n1 (3), valid, 0, 0, 0. One invocation per slot.

struct Params {
    k: u32,
    samples: u32,
    fallback: u32,
    _p1: u32,
    depth: f32,
    half: f32,
    thr: f32,
    _p3: f32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> cand: array<f32>;
@group(0) @binding(2) var<storage, read> occ: array<f32>;
@group(0) @binding(3) var<storage, read> stats: array<f32>;
@group(0) @binding(4) var<storage, read_write> contacts: array<f32>;

fn line_x(u: f32) -> f32 {
    return -P.half + 2.0 * P.half * u;
}

fn crossing(base: u32, free: u32, hit: u32, step: f32) -> f32 {
    let lf = occ[base + free] - P.thr;
    let lh = occ[base + hit] - P.thr;
    let u = lf / (lf - lh);
    return line_x((f32(free) + u * (f32(hit) - f32(free))) * step);
}

@compute @workgroup_size(64)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = (wid.x + wid.y * nwg.x) * 64u + lid;
    if (i >= P.k) {
        return;
    }
    let o = CONTACT_LEN * i;
    for (var j = 0u; j < CONTACT_LEN; j++) {
        contacts[o + j] = 0.0;
    }
    if (i >= u32(stats[STAT_CANDIDATES])) {
        return;
    }
    let s = P.samples;
    let base = s * i;
    let r = GRASP_LEN * i;
    let hw = min(abs(cand[r + GRASP_OFFSET]), P.half);
    var s0 = s;
    if (P.fallback != 2u) {
        for (var j = 0u; j < s; j++) {
            if (occ[base + j] > P.thr) {
                s0 = j;
                break;
            }
        }
    }
    var x0 = -hw;
    var x1 = hw;
    if (s0 == s) {
        if (P.fallback == 0u) {
            return;
        }
    } else {
        var s1 = s0;
        for (var j = s; j > 0u; j--) {
            if (occ[base + j - 1u] > P.thr) {
                s1 = j - 1u;
                break;
            }
        }
        let step = 1.0 / f32(max(s, 2u) - 1u);
        x0 = line_x(0.0);
        if (s0 > 0u) {
            x0 = crossing(base, s0 - 1u, s0, step);
        }
        x1 = line_x(1.0);
        if (s1 < s - 1u) {
            x1 = crossing(base, s1 + 1u, s1, step);
        }
    }
    let b = vec3<f32>(cand[r], cand[r + 3u], cand[r + 6u]);
    let c = vec3<f32>(cand[r + GRASP_T], cand[r + GRASP_T + 1u], cand[r + GRASP_T + 2u]) + P.depth * vec3<f32>(cand[r + 1u], cand[r + 4u], cand[r + 7u]);
    let p0 = c + x0 * b;
    let p1 = c + x1 * b;
    for (var a = 0u; a < 3u; a++) {
        contacts[o + CONTACT_P0 + a] = p0[a];
        contacts[o + CONTACT_N0 + a] = -b[a];
        contacts[o + CONTACT_P1 + a] = p1[a];
        contacts[o + CONTACT_N1 + a] = b[a];
    }
    contacts[o + CONTACT_VALID] = 1.0;
}
