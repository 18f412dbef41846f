// VN linear layer: y[p, o, a] = sum_k W[o, k] x[p, k, a] (+ add[p, o, a]).
// Features are [points][channels][3]; W is [cout][cin].
// Register block per invocation: 4 output channels x 4 points x 3 axes (48
// accumulators; 12 + 4 loads per 48 FMAs). Workgroups of 128 = 16 point blocks
// x 8 channel blocks; grid x*z: point blocks (64 points per group), y: channel
// blocks (32 channels per group).

struct Params {
    n: u32,
    cin: u32,
    cout: u32,
    add: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> x: array<f32>;
@group(0) @binding(2) var<storage, read> w: array<f32>;
@group(0) @binding(3) var<storage, read> addend: array<f32>;
@group(0) @binding(4) var<storage, read_write> y: array<f32>;

@compute @workgroup_size(128)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let p0 = ((wid.x + wid.z * nwg.x) * 16u + lid % 16u) * 4u;
    let m0 = (wid.y * 8u + lid / 16u) * 4u;
    if (p0 >= P.n || m0 >= P.cout) {
        return;
    }
    let pc = vec4<u32>(p0, min(p0 + 1u, P.n - 1u), min(p0 + 2u, P.n - 1u), min(p0 + 3u, P.n - 1u));
    let mc = vec4<u32>(m0, min(m0 + 1u, P.cout - 1u), min(m0 + 2u, P.cout - 1u), min(m0 + 3u, P.cout - 1u));
    let s = 3u * P.cin;
    // a<o><axis> holds output channel m0+o, one axis, for the 4 points (unrolled:
    // dynamically indexed private arrays spill to memory on CPU drivers).
    var a0x = vec4<f32>(0.0);
    var a0y = vec4<f32>(0.0);
    var a0z = vec4<f32>(0.0);
    var a1x = vec4<f32>(0.0);
    var a1y = vec4<f32>(0.0);
    var a1z = vec4<f32>(0.0);
    var a2x = vec4<f32>(0.0);
    var a2y = vec4<f32>(0.0);
    var a2z = vec4<f32>(0.0);
    var a3x = vec4<f32>(0.0);
    var a3y = vec4<f32>(0.0);
    var a3z = vec4<f32>(0.0);
    for (var k = 0u; k < P.cin; k = k + 1u) {
        let b = 3u * k;
        let xa = vec4<f32>(x[pc.x * s + b], x[pc.y * s + b], x[pc.z * s + b], x[pc.w * s + b]);
        let xb = vec4<f32>(x[pc.x * s + b + 1u], x[pc.y * s + b + 1u], x[pc.z * s + b + 1u], x[pc.w * s + b + 1u]);
        let xc = vec4<f32>(x[pc.x * s + b + 2u], x[pc.y * s + b + 2u], x[pc.z * s + b + 2u], x[pc.w * s + b + 2u]);
        let w0 = vec4<f32>(w[mc.x * P.cin + k]);
        a0x = fma(w0, xa, a0x);
        a0y = fma(w0, xb, a0y);
        a0z = fma(w0, xc, a0z);
        let w1 = vec4<f32>(w[mc.y * P.cin + k]);
        a1x = fma(w1, xa, a1x);
        a1y = fma(w1, xb, a1y);
        a1z = fma(w1, xc, a1z);
        let w2 = vec4<f32>(w[mc.z * P.cin + k]);
        a2x = fma(w2, xa, a2x);
        a2y = fma(w2, xb, a2y);
        a2z = fma(w2, xc, a2z);
        let w3 = vec4<f32>(w[mc.w * P.cin + k]);
        a3x = fma(w3, xa, a3x);
        a3y = fma(w3, xb, a3y);
        a3z = fma(w3, xc, a3z);
    }
    var acc = array<array<vec4<f32>, 3>, 4>(
        array<vec4<f32>, 3>(a0x, a0y, a0z),
        array<vec4<f32>, 3>(a1x, a1y, a1z),
        array<vec4<f32>, 3>(a2x, a2y, a2z),
        array<vec4<f32>, 3>(a3x, a3y, a3z));
    for (var o = 0u; o < 4u; o = o + 1u) {
        let m = m0 + o;
        if (m < P.cout) {
            for (var j = 0u; j < 4u; j = j + 1u) {
                let p = p0 + j;
                if (p < P.n) {
                    for (var a = 0u; a < 3u; a = a + 1u) {
                        let i = (p * P.cout + m) * 3u + a;
                        var r = acc[o][a][j];
                        if (P.add != 0u) {
                            r = r + addend[i];
                        }
                        y[i] = r;
                    }
                }
            }
        }
    }
}
