//! Stage 1 (SPEC §4 steps 1–2): the global encoding of the scene and the grasp
//! heads on every contact.
use crate::backend::Backend;
use crate::error::Result;
use crate::model::Net;

/// The scene on the device after the global encoding.
pub struct Encoded<B: Backend> {
    /// `[n][3]` the resampled cloud, world frame.
    pub cloud: B::T,
    /// `[4]` the scene's normalization: centre (3), scene size.
    pub scene: B::T,
    /// `[3][c_dim][R][R]` the global triplanes `T_global_post`.
    pub planes: B::T,
    /// `[n][16]` one grasp record per contact (pose, p_g, offset, logit).
    pub grasps: B::T,
    /// Contacts.
    pub n: usize,
    /// Distinct points at the front of `cloud` (fewer than `n` when a short
    /// input was repeated to `n`): what the cloud checks count.
    pub distinct: usize,
}

/// Normalize the cloud into the scene cube (centre of its bounding box,
/// `scene_size`), encode it and run the grasp heads on every point. The first
/// `distinct` points of `pts` are distinct (the rest repeat them).
pub fn encode<B: Backend>(net: &Net<B>, pts: &[[f32; 3]], distinct: usize) -> Result<Encoded<B>> {
    let b = &net.backend;
    let g = global(net, pts)?;
    let n = pts.len();
    let cloud = b.upload(&pts.iter().flatten().copied().collect::<Vec<f32>>())?;
    let scene = b.upload(&g.scene)?;
    let grasps = net.grasp_heads(&g.planes, &cloud, &scene, n)?;
    Ok(Encoded { cloud, scene, planes: g.planes, grasps, n, distinct: distinct.clamp(1, n) })
}

/// The global encoding alone: the scene's normalization on the host and the planes.
pub struct Global<B: Backend> {
    /// Centre of the cloud's bounding box (3), scene size.
    pub scene: [f32; 4],
    /// `[3][c_dim][R][R]` the global triplanes `T_global_post`.
    pub planes: B::T,
}

/// Normalize the cloud into the scene cube (centre of its bounding box,
/// `scene_size`) and encode it (no grasp heads).
pub fn global<B: Backend>(net: &Net<B>, pts: &[[f32; 3]]) -> Result<Global<B>> {
    let size = net.cfg.scene_size;
    let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
    for p in pts {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    let centre: [f32; 3] = std::array::from_fn(|a| 0.5 * (lo[a] + hi[a]));
    let norm: Vec<f32> = pts.iter().flat_map(|p| (0..3).map(move |a| (p[a] - centre[a]) / size)).collect();
    let planes = net.global_encode(&net.backend.upload(&norm)?, 1, pts.len())?;
    Ok(Global { scene: [centre[0], centre[1], centre[2], size], planes })
}
