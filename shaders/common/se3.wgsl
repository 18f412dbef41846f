// SE(3) exponential, xi = [rho; phi] (translation first), and pose records
// (R row-major 9, t 3). Mirrors src/geometry/se3.rs conventions.
struct Pose {
    r: mat3x3<f32>, // columns
    t: vec3<f32>,
}

fn skew(w: vec3<f32>) -> mat3x3<f32> {
    return mat3x3<f32>(vec3<f32>(0.0, w.z, -w.y), vec3<f32>(-w.z, 0.0, w.x), vec3<f32>(w.y, -w.x, 0.0));
}

fn se3_exp(rho: vec3<f32>, phi: vec3<f32>) -> Pose {
    let th2 = dot(phi, phi);
    let th = sqrt(th2);
    let k = skew(phi);
    let k2 = k * k;
    var a = 1.0 - th2 / 6.0;
    var b = 0.5 - th2 / 24.0;
    var c = 1.0 / 6.0 - th2 / 120.0;
    if (th > 1e-3) {
        a = sin(th) / th;
        b = (1.0 - cos(th)) / th2;
        c = (th - sin(th)) / (th2 * th);
    }
    let id = mat3x3<f32>(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), vec3<f32>(0.0, 0.0, 1.0));
    var p: Pose;
    p.r = id + a * k + b * k2;
    p.t = (id + b * k + c * k2) * rho;
    return p;
}
