// VN linear layer: y[p, o, a] = sum_k W[o, k] x[p, k, a] (+ add[p, o, a]).
// Features are [points][channels][3]; W is [cout][cin]. GEMM with
// M = cout, N = points * 3 (column = 3 p + a), K = cin.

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

fn gemm_a(m: u32, k: u32) -> f32 {
    return w[m * P.cin + k];
}

fn gemm_b(k: u32, n: u32) -> f32 {
    let p = n / 3u;
    let a = n - 3u * p;
    return x[(p * P.cin + k) * 3u + a];
}

fn gemm_store(m: u32, n: u32, v: f32) {
    let p = n / 3u;
    let a = n - 3u * p;
    let i = (p * P.cout + m) * 3u + a;
    var r = v;
    if (P.add != 0u) {
        r = r + addend[i];
    }
    y[i] = r;
}

@compute @workgroup_size(128)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let o = gemm_origin(wid, nwg);
    gemm_tile(lid, o.x, o.y, P.cout, P.n * 3u, P.cin);
}
