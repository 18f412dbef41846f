//! CPU reference of `shaders/unique.wgsl`.
pub use crate::contract::unique::UniqueParams;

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
