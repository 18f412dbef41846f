// Transposed convolution 2x2, stride 2 (PyTorch ConvTranspose2d(k=2, s=2)):
// y[b, o, 2i+dy, 2j+dx] = bias[o] + sum_c x[b, c, i, j] w[c, o, dy, dx].
// x [B][cin][H][W], w [cin][cout][2][2] -> y [B][cout][2H][2W].
// GEMM with M = cout*4 (row = 4 o + 2 dy + dx), N = B*H*W, K = cin.

struct Params {
    batch: u32,
    cin: u32,
    cout: u32,
    h: u32,
    w: u32,
    _p0: u32,
    _p1: u32,
    _p2: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> x: array<f32>;
@group(0) @binding(2) var<storage, read> wt: array<f32>;
@group(0) @binding(3) var<storage, read> bias: array<f32>;
@group(0) @binding(4) var<storage, read_write> y: array<f32>;

fn gemm_a(m: u32, k: u32) -> f32 {
    let o = m / 4u;
    let q = m - 4u * o;
    return wt[(k * P.cout + o) * 4u + q];
}

fn gemm_b(k: u32, n: u32) -> f32 {
    let hw = P.h * P.w;
    let b = n / hw;
    let pix = n - b * hw;
    return x[(b * P.cin + k) * hw + pix];
}

fn gemm_store(m: u32, n: u32, v: f32) {
    let o = m / 4u;
    let q = m - 4u * o;
    let dy = q / 2u;
    let dx = q - 2u * dy;
    let hw = P.h * P.w;
    let b = n / hw;
    let pix = n - b * hw;
    let i = pix / P.w;
    let j = pix - i * P.w;
    let w2 = 2u * P.w;
    y[((b * P.cout + o) * 2u * P.h + 2u * i + dy) * w2 + 2u * j + dx] = v + bias[o];
}

@compute @workgroup_size(128)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let o = gemm_origin(wid, nwg);
    gemm_tile(lid, o.x, o.y, P.cout * 4u, P.batch * P.h * P.w, P.cin);
}
