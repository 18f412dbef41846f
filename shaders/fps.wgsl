// Graspability threshold + farthest-point sampling of candidate contacts
// (SPEC 4 step 3), one workgroup. records [n][16] (p_g at 12), contacts [n][3].
// Starts at the highest p_g above the threshold (lowest index on ties), then
// repeatedly takes the valid contact farthest from those taken.
// cand [k] = contact indices as f32 (-1 past the count); stats[0] = contacts
// above the threshold, stats[1] = candidates taken. dist [n] scratch.

struct Params {
    n: u32,
    k: u32,
    thr: f32,
    _pad: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> records: array<f32>;
@group(0) @binding(2) var<storage, read> contacts: array<f32>;
@group(0) @binding(3) var<storage, read_write> cand: array<f32>;
@group(0) @binding(4) var<storage, read_write> stats: array<f32>;
@group(0) @binding(5) var<storage, read_write> dist: array<f32>;

@compute @workgroup_size(256)
fn main(@builtin(local_invocation_index) lid: u32) {
    var bv = -1.0;
    var bi = 0xffffffffu;
    var valid = 0.0;
    for (var i = lid; i < P.n; i = i + 256u) {
        let pg = records[GRASP_LEN * i + GRASP_PG];
        if (pg > P.thr) {
            dist[i] = 3.0e38;
            valid = valid + 1.0;
            if (pg > bv) {
                bv = pg;
                bi = i;
            }
        } else {
            dist[i] = -1.0;
        }
    }
    wg_argmax(lid, bv, bi);
    sv[lid] = valid;
    workgroupBarrier();
    for (var s = 128u; s > 0u; s = s >> 1u) {
        if (lid < s) {
            sv[lid] = sv[lid] + sv[lid + s];
        }
        workgroupBarrier();
    }
    let nvalid = workgroupUniformLoad(&sv[0]);
    for (var c = lid; c < P.k; c = c + 256u) {
        cand[c] = -1.0;
    }
    if (lid == 0u) {
        stats[STAT_GRASPABLE] = nvalid;
    }
    storageBarrier();
    var taken = 0u;
    if (nvalid > 0.0) {
        for (var c = 0u; c < P.k; c = c + 1u) {
            let p = workgroupUniformLoad(&si[0]);
            if (lid == 0u) {
                cand[c] = f32(p);
            }
            taken = c + 1u;
            let q = vec3<f32>(contacts[3u * p], contacts[3u * p + 1u], contacts[3u * p + 2u]);
            var mv = -1.0;
            var mi = 0xffffffffu;
            for (var i = lid; i < P.n; i = i + 256u) {
                var d = dist[i];
                if (d >= 0.0) {
                    let x = vec3<f32>(contacts[3u * i], contacts[3u * i + 1u], contacts[3u * i + 2u]) - q;
                    d = min(d, dot(x, x));
                    dist[i] = d;
                    if (d > mv) {
                        mv = d;
                        mi = i;
                    }
                }
            }
            wg_argmax(lid, mv, mi);
            // stop when every valid contact is taken (or coincides with a taken one)
            if (workgroupUniformLoad(&sv[0]) <= 0.0) {
                break;
            }
        }
    }
    if (lid == 0u) {
        stats[STAT_CANDIDATES] = f32(taken);
    }
}
