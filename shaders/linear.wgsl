// Fully connected layer on row-major activations:
// y[r, o] = act_out(sum_k W[o, k] act_in(x[r, k]) + b[o]) (+ add[r, o]).
// flags: bit 0 ReLU on the input, bit 1 ReLU on the output, bit 2 add.
// GEMM with M = fout, N = rows, K = fin.

struct Params {
    rows: u32,
    fin: u32,
    fout: u32,
    flags: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> x: array<f32>;
@group(0) @binding(2) var<storage, read> w: array<f32>;
@group(0) @binding(3) var<storage, read> bias: array<f32>;
@group(0) @binding(4) var<storage, read> addend: array<f32>;
@group(0) @binding(5) var<storage, read_write> y: array<f32>;

fn gemm_a(m: u32, k: u32) -> f32 {
    return w[m * P.fin + k];
}

fn gemm_b(k: u32, n: u32) -> f32 {
    let v = x[n * P.fin + k];
    if ((P.flags & 1u) != 0u) {
        return max(v, 0.0);
    }
    return v;
}

fn gemm_store(m: u32, n: u32, v: f32) {
    var r = v + bias[m];
    if ((P.flags & 2u) != 0u) {
        r = max(r, 0.0);
    }
    let i = n * P.fout + m;
    if ((P.flags & 4u) != 0u) {
        r = r + addend[i];
    }
    y[i] = r;
}

@compute @workgroup_size(128)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let o = gemm_origin(wid, nwg);
    gemm_tile(lid, o.x, o.y, P.fout, P.rows, P.fin);
}
