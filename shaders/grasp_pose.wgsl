// Grasp poses from the four head outputs (SPEC 3.4): b = norm(b^),
// a = norm(a^ - (a^.b) b), R = [b, a, b x a] (columns), t = c - o b - d a.
// heads [m][8] = graspability logit, approach (3), baseline (3), offset.
// out [m][16] = R row-major (9), t (3), p_g = sigmoid(logit), offset, logit, 0.

struct Params {
    m: u32,
    depth: f32,
    _p0: u32,
    _p1: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> contacts: array<f32>;
@group(0) @binding(2) var<storage, read> heads: array<f32>;
@group(0) @binding(3) var<storage, read_write> out: array<f32>;

@compute @workgroup_size(256)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = (wid.x + wid.y * nwg.x) * 256u + lid;
    if (i >= P.m) {
        return;
    }
    let h = 8u * i;
    let logit = heads[h];
    let ah = vec3<f32>(heads[h + 1u], heads[h + 2u], heads[h + 3u]);
    let bh = vec3<f32>(heads[h + 4u], heads[h + 5u], heads[h + 6u]);
    let o = heads[h + 7u];
    let b = bh / max(length(bh), 1e-8);
    let ap = ah - dot(ah, b) * b;
    let a = ap / max(length(ap), 1e-8);
    let z = cross(b, a);
    let c = vec3<f32>(contacts[3u * i], contacts[3u * i + 1u], contacts[3u * i + 2u]);
    let t = c - o * b - P.depth * a;
    let r = GRASP_LEN * i;
    out[r] = b.x;
    out[r + 1u] = a.x;
    out[r + 2u] = z.x;
    out[r + 3u] = b.y;
    out[r + 4u] = a.y;
    out[r + 5u] = z.y;
    out[r + 6u] = b.z;
    out[r + 7u] = a.z;
    out[r + 8u] = z.z;
    out[r + GRASP_T] = t.x;
    out[r + GRASP_T + 1u] = t.y;
    out[r + GRASP_T + 2u] = t.z;
    out[r + GRASP_PG] = 1.0 / (1.0 + exp(-logit));
    out[r + GRASP_OFFSET] = o;
    out[r + GRASP_LOGIT] = logit;
    out[r + GRASP_LEN - 1u] = 0.0;
}
