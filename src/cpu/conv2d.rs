//! CPU reference of `shaders/conv2d.wgsl`.
pub use crate::contract::conv2d::Conv2dParams;

/// Stride-1 convolution with zero padding `k/2`, optional ReLU.
pub fn forward(p: &Conv2dParams, x: &[f32], w: &[f32], b: &[f32], y: &mut [f32]) {
    let (ci_n, co_n, h, wd, k) = (p.cin as usize, p.cout as usize, p.h as usize, p.w as usize, p.ksize as usize);
    let pad = (k / 2) as isize;
    let hw = h * wd;
    for bi in 0..p.batch as usize {
        for co in 0..co_n {
            let out = &mut y[(bi * co_n + co) * hw..(bi * co_n + co + 1) * hw];
            out.fill(b[co]);
            for ci in 0..ci_n {
                let inp = &x[(bi * ci_n + ci) * hw..(bi * ci_n + ci + 1) * hw];
                for ky in 0..k {
                    for kx in 0..k {
                        let wv = w[((co * ci_n + ci) * k + ky) * k + kx];
                        let dy = ky as isize - pad;
                        let dx = kx as isize - pad;
                        for yy in 0..h {
                            let iy = yy as isize + dy;
                            if iy < 0 || iy >= h as isize {
                                continue;
                            }
                            let row = &inp[iy as usize * wd..(iy as usize + 1) * wd];
                            let orow = &mut out[yy * wd..(yy + 1) * wd];
                            let x0 = (-dx).max(0) as usize;
                            let x1 = (wd as isize - dx).min(wd as isize).max(0) as usize;
                            for xx in x0..x1 {
                                orow[xx] += wv * row[(xx as isize + dx) as usize];
                            }
                        }
                    }
                }
            }
            if p.relu != 0 {
                out.iter_mut().for_each(|v| *v = v.max(0.0));
            }
        }
    }
}
