// Empty crops give zero point features (SPEC 3.6): zero the splatted local
// planes of every crop whose count is 0 (before the global residual is added).
// planes [crops][per]; counts [crops].

struct Params {
    crops: u32,
    per: u32,
    _p0: u32,
    _p1: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> counts: array<f32>;
@group(0) @binding(2) var<storage, read_write> planes: array<f32>;

@compute @workgroup_size(256)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let e = (wid.x + wid.y * nwg.x) * 256u + lid;
    if (e >= P.crops * P.per) {
        return;
    }
    if (counts[e / P.per] == 0.0) {
        planes[e] = 0.0;
    }
}
