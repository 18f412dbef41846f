// Sum of the three bilinear plane samples of channel c (SPEC 2) from the
// including kernel's `planes` buffer; `base` is the scene's offset, t0..t2 the
// point's taps on the xz, xy and yz planes (common/triplane.wgsl).
fn triplane_sample(base: u32, c: u32, nc: u32, rr: u32, t0: Taps, t1: Taps, t2: Taps) -> f32 {
    let b0 = base + c * rr;
    let b1 = base + (nc + c) * rr;
    let b2 = base + (2u * nc + c) * rr;
    let v0 = vec4<f32>(planes[b0 + t0.o.x], planes[b0 + t0.o.y], planes[b0 + t0.o.z], planes[b0 + t0.o.w]);
    let v1 = vec4<f32>(planes[b1 + t1.o.x], planes[b1 + t1.o.y], planes[b1 + t1.o.z], planes[b1 + t1.o.w]);
    let v2 = vec4<f32>(planes[b2 + t2.o.x], planes[b2 + t2.o.y], planes[b2 + t2.o.z], planes[b2 + t2.o.w]);
    return dot(v0, t0.w) + dot(v1, t1.w) + dot(v2, t2.w);
}
