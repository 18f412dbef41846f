// First layer of the critic MLP for a list of ordered pairs, with the layer
// split per grasp (exact): W1 = [W_A | W_B], U = W_A desc + b1 and V = W_B desc
// are computed once per grasp (by the linear kernel); pair (A, B) is then
// h = relu(U_A + V_B). pairs [P][2] hold grasp indices as f32 (exact < 2^24).
// u, v [m][hid] -> h [P][hid]. One invocation per (pair, hidden unit).

struct Params {
    pairs: u32,
    hid: u32,
    _p0: u32,
    _p1: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> pairs: array<f32>;
@group(0) @binding(2) var<storage, read> u: array<f32>;
@group(0) @binding(3) var<storage, read> v: array<f32>;
@group(0) @binding(4) var<storage, read_write> h: array<f32>;

@compute @workgroup_size(256)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let e = (wid.x + wid.y * nwg.x) * 256u + lid;
    if (e >= P.pairs * P.hid) {
        return;
    }
    let p = e / P.hid;
    let k = e - p * P.hid;
    let a = u32(pairs[2u * p]);
    let b = u32(pairs[2u * p + 1u]);
    h[e] = max(u[a * P.hid + k] + v[b * P.hid + k], 0.0);
}
