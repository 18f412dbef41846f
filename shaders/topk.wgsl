// Top-k selection on the device, one workgroup: the k largest non-negative
// scores, in descending order (lowest index first on ties). sel [k] = indices
// as f32 (-1 past the count); stats[slot] = count. work [n] scratch copy.
//
// One launch makes selections start .. min(start + TOPK_CHUNK, k) (layout.wgsl;
// src/kernels/topk.rs records ceil(k / TOPK_CHUNK) launches): the launch with
// start 0 copies the scores into work and fills sel with -1; a later one goes
// on from work and from the count the previous launch left in stats[slot], and
// does nothing if that launch ran out of non-negative scores. Lavapipe (Mesa 22.3) stopped one
// long-running launch after ~735 of 1000 selections on 19,900 scores, so no
// launch loops longer than TOPK_CHUNK.

struct Params {
    n: u32,
    k: u32,
    slot: u32,
    start: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> scores: array<f32>;
@group(0) @binding(2) var<storage, read_write> sel: array<f32>;
@group(0) @binding(3) var<storage, read_write> stats: array<f32>;
@group(0) @binding(4) var<storage, read_write> work: array<f32>;

var<workgroup> before: u32;

@compute @workgroup_size(256)
fn main(@builtin(local_invocation_index) lid: u32) {
    if (P.start == 0u) {
        for (var i = lid; i < P.n; i = i + 256u) {
            work[i] = scores[i];
        }
        for (var c = lid; c < P.k; c = c + 256u) {
            sel[c] = -1.0;
        }
    } else if (lid == 0u) {
        before = u32(stats[P.slot]);
    }
    storageBarrier();
    let prev = workgroupUniformLoad(&before);
    if (P.start > 0u && prev < P.start) {
        return;
    }
    var count = P.start;
    for (var c = P.start; c < min(P.k, P.start + TOPK_CHUNK); c = c + 1u) {
        var bv = -1.0;
        var bi = 0xffffffffu;
        for (var i = lid; i < P.n; i = i + 256u) {
            let v = work[i];
            if (v > bv) {
                bv = v;
                bi = i;
            }
        }
        wg_argmax(lid, bv, bi);
        let top = workgroupUniformLoad(&sv[0]);
        if (top < 0.0) {
            break;
        }
        let w = si[0];
        if (lid == 0u) {
            sel[c] = f32(w);
            work[w] = -2.0;
        }
        count = c + 1u;
        storageBarrier();
    }
    if (lid == 0u) {
        stats[P.slot] = f32(count);
    }
}
