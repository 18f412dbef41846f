//! CPU reference of `shaders/crop_mask.wgsl`.
pub use crate::contract::crop_mask::CropMaskParams;

/// Zero the planes of crops with count 0.
pub fn forward(p: &CropMaskParams, counts: &[f32], planes: &mut [f32]) {
    let per = p.per as usize;
    for k in 0..p.crops as usize {
        if counts[k] == 0.0 {
            planes[k * per..(k + 1) * per].fill(0.0);
        }
    }
}
