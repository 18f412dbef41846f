//! CPU reference of `shaders/plane_index.wgsl` and the triplane conventions of
//! SPEC §2 (shared by the other CPU kernels).
pub use crate::contract::plane_index::PlaneIndexParams;

/// `1 + padding 0.1 + 1e-5`, as in Convolutional Occupancy Networks.
pub const PLANE_PAD: f32 = 1.10001;

/// Plane coordinate `(u, v) ∈ [0, 1)` of a normalized point on plane `pl`
/// (0 = xz, 1 = xy, 2 = yz).
pub fn plane_uv(p: [f32; 3], pl: usize) -> [f32; 2] {
    let uv = match pl {
        0 => [p[0], p[2]],
        1 => [p[0], p[1]],
        _ => [p[1], p[2]],
    };
    uv.map(|c| {
        let w = c / PLANE_PAD + 0.5;
        if w >= 1.0 {
            1.0 - 1e-5
        } else if w < 0.0 {
            0.0
        } else {
            w
        }
    })
}

/// Cell id `floor(u R) + R floor(v R)` within one plane.
pub fn cell(uv: [f32; 2], res: usize) -> usize {
    let cu = ((uv[0] * res as f32).floor() as usize).min(res - 1);
    let cv = ((uv[1] * res as f32).floor() as usize).min(res - 1);
    cu + res * cv
}

/// `idx [batch][3][n]` global cell ids `(b·3 + plane)·R² + cell`.
pub fn forward(p: &PlaneIndexParams, pts: &[f32], idx: &mut [u32]) {
    let (n, r) = (p.n as usize, p.res as usize);
    for b in 0..p.batch as usize {
        for i in 0..n {
            let e = b * n + i;
            let q = [pts[3 * e], pts[3 * e + 1], pts[3 * e + 2]];
            for pl in 0..3 {
                idx[(b * 3 + pl) * n + i] = ((b * 3 + pl) * r * r + cell(plane_uv(q, pl), r)) as u32;
            }
        }
    }
}
