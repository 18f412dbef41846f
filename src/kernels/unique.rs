//! Unique grasps of the selected pairs (`shaders/unique.wgsl`; see the shader for buffer layouts).
use super::{f, Bindings, Kernel, Work};
use super::Shader;

/// Params of `shaders/unique.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct UniqueParams {
    /// Selected pairs.
    pub k: u32,
    /// Candidate slots.
    pub kc: u32,
    /// Padding.
    pub _p0: u32,
    /// Padding.
    pub _p1: u32,
}

impl Kernel for UniqueParams {
    type Params = Self;
    fn params(&self) -> Self {
        *self
    }
    const SHADER: Shader = Shader::Unique;
    const BINDINGS: Bindings = Bindings { read: &["sel", "pairs"], write: &["slots", "uniq", "stats", "map"] };
    fn groups(&self) -> [u32; 3] {
        [1, 1, 1]
    }
    fn work(&self) -> Work {
        Work::new(0.0, 6.0 * f(self.k))
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[sel, pairs], [slots, uniq, stats, _map]) = (r, w) else { return };
        forward(self, sel, pairs, slots, uniq, stats);
    }
}

// ---- CPU twin ----

/// Unique grasps of the selected pairs, in order of first use.
pub fn forward(p: &UniqueParams, sel: &[f32], pairs: &[f32], slots: &mut [f32], uniq: &mut [f32], stats: &mut [f32]) {
    let (k, kc) = (p.k as usize, p.kc as usize);
    let mut slot_of = vec![-1f32; kc];
    uniq[..kc].fill(-1.0);
    slots[..3 * k].fill(-1.0);
    let mut n = 0;
    for q in 0..k {
        let s = sel[q];
        if s < 0.0 {
            break;
        }
        slots[3 * q] = s;
        for e in 0..2 {
            let c = pairs[2 * s as usize + e] as usize;
            if slot_of[c] < 0.0 {
                slot_of[c] = n as f32;
                uniq[n] = c as f32;
                n += 1;
            }
            slots[3 * q + 1 + e] = slot_of[c];
        }
    }
    stats[3] = n as f32;
}
