//! Zero the planes of empty crops (`shaders/crop_mask.wgsl`; see the shader for buffer layouts).
use super::{f, groups_1d, Bindings, Kernel, Work};
use super::Shader;

/// Params of `shaders/crop_mask.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct CropMaskParams {
    /// Crops.
    pub crops: u32,
    /// Floats per crop.
    pub per: u32,
    /// Padding.
    pub _p0: u32,
    /// Padding.
    pub _p1: u32,
}

impl Kernel for CropMaskParams {
    type Params = Self;
    fn params(&self) -> Self {
        *self
    }
    const SHADER: Shader = Shader::CropMask;
    const BINDINGS: Bindings = Bindings { read: &["counts"], write: &["planes"] };
    fn groups(&self) -> [u32; 3] {
        groups_1d((self.crops * self.per) as usize, 256)
    }
    fn work(&self) -> Work {
        Work::new(0.0, 2.0 * f(self.crops * self.per))
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[counts], [planes]) = (r, w) else { return };
        forward(self, counts, planes);
    }
}

// ---- CPU twin ----

/// Zero the planes of crops with count 0.
pub fn forward(p: &CropMaskParams, counts: &[f32], planes: &mut [f32]) {
    let per = p.per as usize;
    for k in 0..p.crops as usize {
        if counts[k] == 0.0 {
            planes[k * per..(k + 1) * per].fill(0.0);
        }
    }
}
