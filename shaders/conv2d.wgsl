// 2D convolution, stride 1, zero padding ksize/2 (ksize 3 or 1), optional ReLU.
// x [B][cin][H][W], w [cout][cin][k][k], b [cout] -> y [B][cout][H][W].
// Direct convolution with a 4 x 4 register block per invocation: 4 output
// channels x 4 consecutive output pixels (flattened over B*H*W, so a block may
// straddle rows or images). Tap offsets and validity are computed once per
// invocation; the inner loop over (cin, taps) only loads and multiplies.
// Workgroups of 128 = 16 pixel blocks x 8 channel blocks; grid x*z: pixel
// blocks (64 pixels per group), y: channel blocks (32 channels per group).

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

@compute @workgroup_size(128)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let hw = P.h * P.w;
    let npix = P.batch * hw;
    let n0 = ((wid.x + wid.z * nwg.x) * 16u + lid % 16u) * 4u;
    let m0 = (wid.y * 8u + lid / 16u) * 4u;
    if (n0 >= npix || m0 >= P.cout) {
        return;
    }
    let kk = P.ksize * P.ksize;
    let pad = i32(P.ksize / 2u);
    // per pixel j of the block: image base offset and (y, x)
    var base: array<u32, 4>;
    var py: array<i32, 4>;
    var px: array<i32, 4>;
    for (var j = 0u; j < 4u; j = j + 1u) {
        let n = min(n0 + j, npix - 1u);
        let b = n / hw;
        let pix = n - b * hw;
        base[j] = b * P.cin * hw;
        py[j] = i32(pix / P.w);
        px[j] = i32(pix % P.w);
    }
    let mc = vec4<u32>(m0, min(m0 + 1u, P.cout - 1u), min(m0 + 2u, P.cout - 1u), min(m0 + 3u, P.cout - 1u));
    let wstride = P.cin * kk;
    var acc0 = vec4<f32>(0.0);
    var acc1 = vec4<f32>(0.0);
    var acc2 = vec4<f32>(0.0);
    var acc3 = vec4<f32>(0.0);
    for (var t = 0u; t < kk; t = t + 1u) {
        let dy = i32(t / P.ksize) - pad;
        let dx = i32(t % P.ksize) - pad;
        var off = vec4<u32>(0u);
        var ok = vec4<f32>(0.0);
        for (var j = 0u; j < 4u; j = j + 1u) {
            let iy = py[j] + dy;
            let ix = px[j] + dx;
            if (iy >= 0 && ix >= 0 && iy < i32(P.h) && ix < i32(P.w)) {
                off[j] = base[j] + u32(iy) * P.w + u32(ix);
                ok[j] = 1.0;
            } else {
                off[j] = base[j];
            }
        }
        for (var ci = 0u; ci < P.cin; ci = ci + 1u) {
            let c = ci * hw;
            let v = ok * vec4<f32>(x[off.x + c], x[off.y + c], x[off.z + c], x[off.w + c]);
            let wi = ci * kk + t;
            acc0 = fma(vec4<f32>(wt[mc.x * wstride + wi]), v, acc0);
            acc1 = fma(vec4<f32>(wt[mc.y * wstride + wi]), v, acc1);
            acc2 = fma(vec4<f32>(wt[mc.z * wstride + wi]), v, acc2);
            acc3 = fma(vec4<f32>(wt[mc.w * wstride + wi]), v, acc3);
        }
    }
    var acc = array<vec4<f32>, 4>(acc0, acc1, acc2, acc3);
    for (var r = 0u; r < 4u; r = r + 1u) {
        let m = m0 + r;
        if (m < P.cout) {
            for (var j = 0u; j < 4u; j = j + 1u) {
                let n = n0 + j;
                if (n < npix) {
                    let b = n / hw;
                    let pix = n - b * hw;
                    var v = acc[r][j] + bias[m];
                    if (P.relu != 0u) {
                        v = max(v, 0.0);
                    }
                    y[(b * P.cout + m) * hw + pix] = v;
                }
            }
        }
    }
}
