// Unique grasps of the selected pairs (SPEC 4 step 5), in order of first use.
// sel [k] selected pair indices (f32, -1 = none), pairs [P][2] candidate ids,
// slots [k][3] -> (selected pair, grasp slot A, grasp slot B), -1 = none, uniq [kc] -> candidate id per
// slot (-1 unused), stats[3] = unique grasps. slot_of [kc] scratch (candidate -> slot).
// Serial (a few hundred steps) in invocation 0; the others clear the outputs.

struct Params {
    k: u32,
    kc: u32,
    _p0: u32,
    _p1: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> sel: array<f32>;
@group(0) @binding(2) var<storage, read> pairs: array<f32>;
@group(0) @binding(3) var<storage, read_write> slots: array<f32>;
@group(0) @binding(4) var<storage, read_write> uniq: array<f32>;
@group(0) @binding(5) var<storage, read_write> stats: array<f32>;
@group(0) @binding(6) var<storage, read_write> slot_of: array<f32>;

@compute @workgroup_size(64)
fn main(@builtin(local_invocation_index) lid: u32) {
    for (var i = lid; i < P.kc; i = i + 64u) {
        uniq[i] = -1.0;
        slot_of[i] = -1.0;
    }
    for (var i = lid; i < 3u * P.k; i = i + 64u) {
        slots[i] = -1.0;
    }
    storageBarrier();
    workgroupBarrier();
    if (lid != 0u) {
        return;
    }
    var n = 0u;
    for (var p = 0u; p < P.k; p = p + 1u) {
        let s = sel[p];
        if (s < 0.0) {
            break;
        }
        slots[3u * p] = s;
        for (var e = 0u; e < 2u; e = e + 1u) {
            let c = u32(pairs[2u * u32(s) + e]);
            if (slot_of[c] < 0.0) {
                slot_of[c] = f32(n);
                uniq[n] = f32(c);
                n = n + 1u;
            }
            slots[3u * p + 1u + e] = slot_of[c];
        }
    }
    stats[STAT_UNIQUE] = f32(n);
}
