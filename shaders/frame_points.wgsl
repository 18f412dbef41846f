// The gripper points of every MPPI sample in the local field of its grasp's
// mean crop (SPEC 5 with local_field = per_iteration): for sample e = u S + s
// and gripper point j,
//   out[e][j] = R_u^T (R_e q_j + t_e - c_u) / size_u,
// with poses [U*S][12] (R row-major, t), crops [U][16] (R row-major, crop
// centre, crop size, ...) and pts [nq][3] in the gripper frame. One
// invocation per output point.

struct Params {
    grasps: u32,
    samples: u32,
    nq: u32,
    _pad: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> poses: array<f32>;
@group(0) @binding(2) var<storage, read> crops: array<f32>;
@group(0) @binding(3) var<storage, read> pts: array<f32>;
@group(0) @binding(4) var<storage, read_write> out: array<f32>;

@compute @workgroup_size(256)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = (wid.x + wid.y * nwg.x) * 256u + lid;
    if (i >= P.grasps * P.samples * P.nq) {
        return;
    }
    let e = i / P.nq;
    let j = i - e * P.nq;
    let u = e / P.samples;
    let q = vec3<f32>(pts[3u * j], pts[3u * j + 1u], pts[3u * j + 2u]);
    let b = POSE_LEN * e;
    let w = vec3<f32>(
        poses[b] * q.x + poses[b + 1u] * q.y + poses[b + 2u] * q.z + poses[b + POSE_T],
        poses[b + 3u] * q.x + poses[b + 4u] * q.y + poses[b + 5u] * q.z + poses[b + POSE_T + 1u],
        poses[b + 6u] * q.x + poses[b + 7u] * q.y + poses[b + 8u] * q.z + poses[b + POSE_T + 2u]);
    let c = CROP_LEN * u;
    let d = w - vec3<f32>(crops[c + CROP_CENTRE], crops[c + CROP_CENTRE + 1u], crops[c + CROP_CENTRE + 2u]);
    let s = crops[c + CROP_SIZE];
    out[3u * i] = (crops[c] * d.x + crops[c + 3u] * d.y + crops[c + 6u] * d.z) / s;
    out[3u * i + 1u] = (crops[c + 1u] * d.x + crops[c + 4u] * d.y + crops[c + 7u] * d.z) / s;
    out[3u * i + 2u] = (crops[c + 2u] * d.x + crops[c + 5u] * d.y + crops[c + 8u] * d.z) / s;
}
