// Cell -> point lists (CSR) for the scatter kernels, built from plane_index's
// output: exclusive scan of the counts into offsets [T + 1], a fill of the lists
// (atomic cursors), then a per-cell sort so every list is in point order and the
// scatter results are deterministic.
// Entry points, in order: scan_blocks, scan_totals, scan_add, clear, fill, sort.

struct Params {
    total: u32,   // T: number of cells (B * 3 * R * R)
    n: u32,       // points per batch element
    entries: u32, // B * 3 * n
    nblocks: u32, // ceil(T / 1024)
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> idx: array<u32>;
@group(0) @binding(2) var<storage, read_write> counts: array<atomic<u32>>;
@group(0) @binding(3) var<storage, read_write> offsets: array<u32>;
@group(0) @binding(4) var<storage, read_write> sums: array<u32>;
@group(0) @binding(5) var<storage, read_write> list: array<u32>;

@compute @workgroup_size(256)
fn scan_blocks(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let blk = wid.x + wid.y * nwg.x;
    let base = blk * 1024u + lid * 4u;
    var v = vec4<u32>(0u);
    for (var j = 0u; j < 4u; j = j + 1u) {
        if (blk < P.nblocks && base + j < P.total) {
            v[j] = atomicLoad(&counts[base + j]);
        }
    }
    let s = v.x + v.y + v.z + v.w;
    let incl = wg_scan(lid, s);
    var run = incl - s;
    for (var j = 0u; j < 4u; j = j + 1u) {
        if (blk < P.nblocks && base + j < P.total) {
            offsets[base + j] = run;
        }
        run = run + v[j];
    }
    if (lid == 255u && blk < P.nblocks) {
        sums[blk] = incl;
    }
}

@compute @workgroup_size(256)
fn scan_totals(@builtin(local_invocation_index) lid: u32) {
    var carry = 0u;
    let chunks = (P.nblocks + 1023u) / 1024u;
    for (var c = 0u; c < chunks; c = c + 1u) {
        let base = c * 1024u + lid * 4u;
        var v = vec4<u32>(0u);
        for (var j = 0u; j < 4u; j = j + 1u) {
            if (base + j < P.nblocks) {
                v[j] = sums[base + j];
            }
        }
        let s = v.x + v.y + v.z + v.w;
        let incl = wg_scan(lid, s);
        var run = carry + incl - s;
        for (var j = 0u; j < 4u; j = j + 1u) {
            if (base + j < P.nblocks) {
                sums[base + j] = run;
            }
            run = run + v[j];
        }
        carry = carry + sh[255];
        workgroupBarrier();
    }
    if (lid == 0u) {
        offsets[P.total] = carry;
    }
}

@compute @workgroup_size(256)
fn scan_add(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = (wid.x + wid.y * nwg.x) * 256u + lid;
    if (i < P.total) {
        offsets[i] = offsets[i] + sums[i / 1024u];
    }
}

@compute @workgroup_size(256)
fn clear(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = (wid.x + wid.y * nwg.x) * 256u + lid;
    if (i < P.total) {
        atomicStore(&counts[i], 0u);
    }
}

@compute @workgroup_size(256)
fn fill(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let e = (wid.x + wid.y * nwg.x) * 256u + lid;
    if (e >= P.entries) {
        return;
    }
    let g = idx[e];
    let slot = atomicAdd(&counts[g], 1u);
    list[offsets[g] + slot] = e % P.n;
}

@compute @workgroup_size(256)
fn sort(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let g = (wid.x + wid.y * nwg.x) * 256u + lid;
    if (g >= P.total) {
        return;
    }
    let s = offsets[g];
    let e = offsets[g + 1u];
    for (var i = s + 1u; i < e; i = i + 1u) {
        let key = list[i];
        var j = i;
        while (j > s && list[j - 1u] > key) {
            list[j] = list[j - 1u];
            j = j - 1u;
        }
        list[j] = key;
    }
}
