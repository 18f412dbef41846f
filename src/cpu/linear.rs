//! CPU reference of `shaders/linear.wgsl`.
pub use crate::contract::linear::{LinearParams, ADD, RELU_IN, RELU_OUT};

/// `y = act(W act(x) + b) (+ add)`, row-major `x [rows][fin]`, `w [fout][fin]`.
pub fn forward(p: &LinearParams, x: &[f32], w: &[f32], b: &[f32], add: Option<&[f32]>, y: &mut [f32]) {
    let (fin, fout) = (p.fin as usize, p.fout as usize);
    let mut xr = vec![0f32; fin];
    for r in 0..p.rows as usize {
        for (k, v) in xr.iter_mut().enumerate() {
            let t = x[r * fin + k];
            *v = if p.flags & RELU_IN != 0 { t.max(0.0) } else { t };
        }
        for o in 0..fout {
            let wr = &w[o * fin..(o + 1) * fin];
            let mut acc = 0f32;
            for k in 0..fin {
                acc += wr[k] * xr[k];
            }
            let mut v = acc + b[o];
            if p.flags & RELU_OUT != 0 {
                v = v.max(0.0);
            }
            let i = r * fout + o;
            if p.flags & ADD != 0 {
                v += add.expect("ADD flag needs an addend")[i];
            }
            y[i] = v;
        }
    }
}
