// Triplane conventions (SPEC section 2), shared by plane_index, triplane_query
// and local_residual. Planes in order xz (u=x, v=z), xy (u=x, v=y), yz (u=y, v=z);
// per plane storage [C][v][u].

const PLANE_PAD: f32 = 1.10001; // 1 + padding 0.1 + 1e-5

fn plane_uv(p: vec3<f32>, plane: u32) -> vec2<f32> {
    var uv = p.yz;
    if (plane == 0u) {
        uv = p.xz;
    } else if (plane == 1u) {
        uv = p.xy;
    }
    var w = uv / PLANE_PAD + vec2<f32>(0.5);
    w = select(w, vec2<f32>(1.0 - 1e-5), w >= vec2<f32>(1.0));
    w = select(w, vec2<f32>(0.0), w < vec2<f32>(0.0));
    return w;
}

// Bilinear taps, align-corners, border clamp: offsets into one [R][R] plane and weights.
struct Taps {
    o: vec4<u32>,
    w: vec4<f32>,
}

fn bilinear_taps(uv: vec2<f32>, res: u32) -> Taps {
    let s = f32(res - 1u);
    let X = uv.x * s;
    let Y = uv.y * s;
    let x0f = clamp(floor(X), 0.0, s);
    let y0f = clamp(floor(Y), 0.0, s);
    let fx = X - x0f;
    let fy = Y - y0f;
    let x0 = u32(x0f);
    let y0 = u32(y0f);
    let x1 = min(x0 + 1u, res - 1u);
    let y1 = min(y0 + 1u, res - 1u);
    var t: Taps;
    t.o = vec4<u32>(y0 * res + x0, y0 * res + x1, y1 * res + x0, y1 * res + x1);
    t.w = vec4<f32>((1.0 - fx) * (1.0 - fy), fx * (1.0 - fy), (1.0 - fx) * fy, fx * fy);
    return t;
}
