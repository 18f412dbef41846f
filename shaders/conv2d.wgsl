// 2D convolution, stride 1, zero padding ksize/2 (ksize 3 or 1), optional ReLU.
// x [B][cin][H][W], w [cout][cin][k][k], b [cout] -> y [B][cout][H][W].
// Implicit GEMM: M = cout, N = B*H*W, K = cin*k*k.

struct Params {
    batch: u32,
    cin: u32,
    cout: u32,
    h: u32,
    w: u32,
    ksize: u32,
    relu: u32,
    _pad: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> x: array<f32>;
@group(0) @binding(2) var<storage, read> wt: array<f32>;
@group(0) @binding(3) var<storage, read> bias: array<f32>;
@group(0) @binding(4) var<storage, read_write> y: array<f32>;

fn gemm_a(m: u32, k: u32) -> f32 {
    return wt[m * P.cin * P.ksize * P.ksize + k];
}

fn gemm_b(k: u32, n: u32) -> f32 {
    let hw = P.h * P.w;
    let b = n / hw;
    let pix = n - b * hw;
    let py = pix / P.w;
    let px = pix - py * P.w;
    let kk = P.ksize * P.ksize;
    let ci = k / kk;
    let r = k - ci * kk;
    let ky = r / P.ksize;
    let kx = r - ky * P.ksize;
    let pad = i32(P.ksize / 2u);
    let iy = i32(py) + i32(ky) - pad;
    let ix = i32(px) + i32(kx) - pad;
    if (iy < 0 || ix < 0 || iy >= i32(P.h) || ix >= i32(P.w)) {
        return 0.0;
    }
    return x[((b * P.cin + ci) * P.h + u32(iy)) * P.w + u32(ix)];
}

fn gemm_store(m: u32, n: u32, v: f32) {
    let hw = P.h * P.w;
    let b = n / hw;
    let pix = n - b * hw;
    var r = v + bias[m];
    if (P.relu != 0u) {
        r = max(r, 0.0);
    }
    y[(b * P.cout + m) * hw + pix] = r;
}

@compute @workgroup_size(128)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let o = gemm_origin(wid, nwg);
    gemm_tile(lid, o.x, o.y, P.cout, P.batch * P.h * P.w, P.cin * P.ksize * P.ksize);
}
