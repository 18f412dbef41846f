// Physics pair score (issue 10): DG16M's dual-grasp force test on every
// candidate pair, by a fixed-iteration accelerated projected gradient (FISTA
// with gradient restart, preconditioned by the Cholesky factor of W Wᵀ) on the
// four contact forces, under `ncom` centres of
// mass. See src/cpu/pair_physics.rs (the CPU twin) for the derivation.
// One invocation per unordered pair.
//   pairs    [P][2]  candidate indices (f32)
//   contacts [K][16] p0 (3), n0 (3), p1 (3), n1 (3), valid, pad (3); n outward
//   coms     [C][4]  x, y, z, weight
//   critic   [P]     the critic's pair score, -1 = not a pair
//   score    [P]     -1 where critic is -1; else share + 1e-3 critic (mode 1)
//                    or share * critic (mode 2)

struct Params {
    pairs: u32,
    ncom: u32,
    iters: u32,
    mode: u32,
    mu: f32,
    fmax: f32,
    weight: f32,
    tau: f32,
    soft: f32,
    _p0: u32,
    _p1: u32,
    _p2: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> pairs: array<f32>;
@group(0) @binding(2) var<storage, read> contacts: array<f32>;
@group(0) @binding(3) var<storage, read> coms: array<f32>;
@group(0) @binding(4) var<storage, read> critic: array<f32>;
@group(0) @binding(5) var<storage, read_write> score: array<f32>;

fn cone(x: vec3<f32>, e: vec3<f32>) -> vec3<f32> {
    let s = dot(x, e);
    let v = x - e * s;
    let t = length(v);
    if (t <= P.mu * s) {
        return x;
    }
    if (P.mu * t <= -s) {
        return vec3<f32>(0.0);
    }
    let c = 1.0 / sqrt(1.0 + P.mu * P.mu);
    let d = (e + v * (P.mu / max(t, 1e-30))) * c;
    return d * max(dot(x, d), 0.0);
}

fn project(x: vec3<f32>, e: vec3<f32>) -> vec3<f32> {
    let y = cone(x, e);
    let l = length(y);
    if (l > P.fmax) {
        return y * (P.fmax / l);
    }
    return y;
}

fn vec_at(o: u32) -> vec3<f32> {
    return vec3<f32>(contacts[o], contacts[o + 1u], contacts[o + 2u]);
}

// Cholesky factor (lower, row-major 6 x 6) of a symmetric positive definite matrix.
fn cholesky(m: array<f32, 36>) -> array<f32, 36> {
    var l: array<f32, 36>;
    for (var i = 0u; i < 36u; i++) {
        l[i] = 0.0;
    }
    for (var i = 0u; i < 6u; i++) {
        for (var j = 0u; j <= i; j++) {
            var s = m[6u * i + j];
            for (var k = 0u; k < j; k++) {
                s -= l[6u * i + k] * l[6u * j + k];
            }
            if (i == j) {
                l[6u * i + j] = sqrt(max(s, 1e-20));
            } else {
                l[6u * i + j] = s / l[6u * j + j];
            }
        }
    }
    return l;
}

// Solve L L^T z = r.
fn chol_solve(l: array<f32, 36>, r: array<f32, 6>) -> array<f32, 6> {
    var y: array<f32, 6>;
    for (var i = 0u; i < 6u; i++) {
        var s = r[i];
        for (var k = 0u; k < i; k++) {
            s -= l[6u * i + k] * y[k];
        }
        y[i] = s / l[6u * i + i];
    }
    var z: array<f32, 6>;
    for (var ii = 0u; ii < 6u; ii++) {
        let i = 5u - ii;
        var s = y[i];
        for (var k = i + 1u; k < 6u; k++) {
            s -= l[6u * k + i] * z[k];
        }
        z[i] = s / l[6u * i + i];
    }
    return z;
}

// ‖r‖ after the fixed iterations for contacts p, inward normals e, centre c:
// FISTA with gradient restart on ½‖L⁻¹ r‖², L Lᵀ = W Wᵀ + εI, step 1.
fn residual(p: array<vec3<f32>, 4>, e: array<vec3<f32>, 4>, c: vec3<f32>) -> f32 {
    var a: array<vec3<f32>, 4>;
    var lsum = 0.0;
    for (var i = 0u; i < 4u; i++) {
        a[i] = p[i] - c;
        lsum += length(a[i]);
    }
    let il = 1.0 / max(0.25 * lsum, 0.05);
    var am: array<f32, 36>;
    for (var i = 0u; i < 36u; i++) {
        am[i] = 0.0;
    }
    for (var i = 0u; i < 4u; i++) {
        for (var k = 0u; k < 3u; k++) {
            var ek = vec3<f32>(0.0);
            ek[k] = 1.0;
            let tq = cross(a[i], ek) * il;
            let col = array<f32, 6>(ek.x, ek.y, ek.z, tq.x, tq.y, tq.z);
            for (var r = 0u; r < 6u; r++) {
                for (var q = 0u; q < 6u; q++) {
                    am[6u * r + q] += col[r] * col[q];
                }
            }
        }
    }
    var tr = 0.0;
    for (var k = 0u; k < 6u; k++) {
        tr += am[7u * k];
    }
    for (var k = 0u; k < 6u; k++) {
        am[7u * k] += 1e-4 * tr / 6.0;
    }
    let lc = cholesky(am);
    var x: array<vec3<f32>, 4>;
    var y: array<vec3<f32>, 4>;
    for (var i = 0u; i < 4u; i++) {
        x[i] = vec3<f32>(0.0);
        y[i] = vec3<f32>(0.0);
    }
    var t = 1.0;
    for (var k = 0u; k < P.iters; k++) {
        var rf = vec3<f32>(0.0, 0.0, -P.weight);
        var rt = vec3<f32>(0.0);
        for (var i = 0u; i < 4u; i++) {
            rf += y[i];
            rt += cross(a[i], y[i]) * il;
        }
        let z = chol_solve(lc, array<f32, 6>(rf.x, rf.y, rf.z, rt.x, rt.y, rt.z));
        let zf = vec3<f32>(z[0], z[1], z[2]);
        let zt = vec3<f32>(z[3], z[4], z[5]);
        var xn: array<vec3<f32>, 4>;
        var restart = 0.0;
        for (var i = 0u; i < 4u; i++) {
            let g = zf + cross(zt, a[i]) * il;
            xn[i] = project(y[i] - g, e[i]);
            restart += dot(g, xn[i] - x[i]);
        }
        if (restart > 0.0) {
            t = 1.0;
        }
        let tn = 0.5 * (1.0 + sqrt(1.0 + 4.0 * t * t));
        let beta = (t - 1.0) / tn;
        for (var i = 0u; i < 4u; i++) {
            y[i] = xn[i] + (xn[i] - x[i]) * beta;
            x[i] = xn[i];
        }
        t = tn;
    }
    var rf = vec3<f32>(0.0, 0.0, -P.weight);
    var rt = vec3<f32>(0.0);
    for (var i = 0u; i < 4u; i++) {
        rf += x[i];
        rt += cross(a[i], x[i]) * il;
    }
    return sqrt(dot(rf, rf) + dot(rt, rt));
}

@compute @workgroup_size(64)
fn main(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let q = (wid.x + wid.y * nwg.x) * 64u + lid;
    if (q >= P.pairs) {
        return;
    }
    let c = critic[q];
    if (c < 0.0) {
        score[q] = -1.0;
        return;
    }
    let bi = CONTACT_LEN * u32(pairs[2u * q]);
    let bj = CONTACT_LEN * u32(pairs[2u * q + 1u]);
    var s = 0.0;
    if (contacts[bi + CONTACT_VALID] >= 0.5 && contacts[bj + CONTACT_VALID] >= 0.5) {
        let p = array<vec3<f32>, 4>(vec_at(bi + CONTACT_P0), vec_at(bi + CONTACT_P1), vec_at(bj + CONTACT_P0), vec_at(bj + CONTACT_P1));
        let e = array<vec3<f32>, 4>(
            -normalize(vec_at(bi + CONTACT_N0)), -normalize(vec_at(bi + CONTACT_N1)),
            -normalize(vec_at(bj + CONTACT_N0)), -normalize(vec_at(bj + CONTACT_N1)));
        for (var k = 0u; k < P.ncom; k++) {
            let cm = vec3<f32>(coms[4u * k], coms[4u * k + 1u], coms[4u * k + 2u]);
            let over = residual(p, e, cm) - P.tau * P.weight;
            if (over < 0.0) {
                s += coms[4u * k + 3u];
            } else if (P.soft > 0.0) {
                s += coms[4u * k + 3u] * exp(-over / (P.soft * P.weight));
            }
        }
    }
    if (P.mode == 2u) {
        score[q] = s * c;
    } else {
        score[q] = s + 1e-3 * c;
    }
}
