// Canonical points placed by per-item poses, in a scene's global normalized
// frame: out[i][j] = (R_i q_j + t_i - centre) / scene_size.
// mode 0: poses [m][stride] starting with R row-major (9), t (3) (critic
// query points; stride 12 for pose records, 16 for grasp records);
// mode 1: poses [m][3] = t only, R = I (grasp-module queries around contacts).
// scene [4] = centre (3), scene size. One invocation per output point.

struct Params {
    m: u32,
    nq: u32,
    mode: u32,
    stride: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> poses: array<f32>;
@group(0) @binding(2) var<storage, read> pts: array<f32>;
@group(0) @binding(3) var<storage, read> scene: array<f32>;
@group(0) @binding(4) var<storage, read_write> out: array<f32>;

@compute @workgroup_size(256)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let e = (wid.x + wid.y * nwg.x) * 256u + lid;
    if (e >= P.m * P.nq) {
        return;
    }
    let i = e / P.nq;
    let j = e - i * P.nq;
    let q = vec3<f32>(pts[3u * j], pts[3u * j + 1u], pts[3u * j + 2u]);
    var w = q;
    if (P.mode == 0u) {
        let b = P.stride * i;
        w = vec3<f32>(
            poses[b] * q.x + poses[b + 1u] * q.y + poses[b + 2u] * q.z + poses[b + POSE_T],
            poses[b + 3u] * q.x + poses[b + 4u] * q.y + poses[b + 5u] * q.z + poses[b + POSE_T + 1u],
            poses[b + 6u] * q.x + poses[b + 7u] * q.y + poses[b + 8u] * q.z + poses[b + POSE_T + 2u]);
    } else {
        w = q + vec3<f32>(poses[3u * i], poses[3u * i + 1u], poses[3u * i + 2u]);
    }
    let g = (w - vec3<f32>(scene[0], scene[1], scene[2])) / scene[3];
    out[3u * e] = g.x;
    out[3u * e + 1u] = g.y;
    out[3u * e + 2u] = g.z;
}
