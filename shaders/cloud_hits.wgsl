// Observed points inside each gripper, one workgroup per pose. poses
// [M][stride] (R row-major, t; world), cloud [N][3] (world), boxes [nb + 1][6]
// (centre, half extents; gripper frame): the body boxes, then the closing
// region. A point q = R^T (p - t) is inside a box when |q - c| <= h on every
// axis. Writes hits [M][2] = (points inside any body box, points inside the
// closing region); with w != 0 adds w * hits to cost[4 m] (MPPI cost records).

struct Params {
    m: u32,
    n: u32,
    nb: u32,
    stride: u32,
    w: f32,
    _p0: u32,
    _p1: u32,
    _p2: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> poses: array<f32>;
@group(0) @binding(2) var<storage, read> cloud: array<f32>;
@group(0) @binding(3) var<storage, read> boxes: array<f32>;
@group(0) @binding(4) var<storage, read_write> hits: array<f32>;
@group(0) @binding(5) var<storage, read_write> cost: array<f32>;

var<workgroup> body_n: atomic<u32>;
var<workgroup> seen_n: atomic<u32>;

fn inside(b: u32, q: vec3<f32>) -> bool {
    let o = 6u * b;
    let d = abs(q - vec3<f32>(boxes[o], boxes[o + 1u], boxes[o + 2u]));
    return d.x <= boxes[o + 3u] && d.y <= boxes[o + 4u] && d.z <= boxes[o + 5u];
}

@compute @workgroup_size(64)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let m = wid.x + wid.y * nwg.x;
    if (m >= P.m) {
        return;
    }
    if (lid == 0u) {
        atomicStore(&body_n, 0u);
        atomicStore(&seen_n, 0u);
    }
    workgroupBarrier();
    let o = P.stride * m;
    let t = vec3<f32>(poses[o + POSE_T], poses[o + POSE_T + 1u], poses[o + POSE_T + 2u]);
    var body = 0u;
    var seen = 0u;
    for (var i = lid; i < P.n; i = i + 64u) {
        let d = vec3<f32>(cloud[3u * i], cloud[3u * i + 1u], cloud[3u * i + 2u]) - t;
        // R^T d: the columns of R dotted with d
        let q = vec3<f32>(
            poses[o] * d.x + poses[o + 3u] * d.y + poses[o + 6u] * d.z,
            poses[o + 1u] * d.x + poses[o + 4u] * d.y + poses[o + 7u] * d.z,
            poses[o + 2u] * d.x + poses[o + 5u] * d.y + poses[o + 8u] * d.z);
        var hit = false;
        for (var b = 0u; b < P.nb; b = b + 1u) {
            if (inside(b, q)) {
                hit = true;
            }
        }
        if (hit) {
            body = body + 1u;
        }
        if (inside(P.nb, q)) {
            seen = seen + 1u;
        }
    }
    atomicAdd(&body_n, body);
    atomicAdd(&seen_n, seen);
    workgroupBarrier();
    if (lid == 0u) {
        let h = f32(atomicLoad(&body_n));
        hits[2u * m] = h;
        hits[2u * m + 1u] = f32(atomicLoad(&seen_n));
        if (P.w != 0.0) {
            cost[4u * m] = cost[4u * m] + P.w * h;
        }
    }
}
