// Counter-based RNG (PCG hash), bit-identical to src/model/rng.rs::hash.
fn pcg_hash(v: u32) -> u32 {
    let s = v * 747796405u + 2891336453u;
    let w = ((s >> ((s >> 28u) + 4u)) ^ s) * 277803737u;
    return (w >> 22u) ^ w;
}

fn rng_u32(seed: u32, a: u32, b: u32, c: u32) -> u32 {
    return pcg_hash(seed ^ pcg_hash(a ^ pcg_hash(b ^ pcg_hash(c))));
}

// Uniform in [0, 1) with 24 bits.
fn rng_unit(h: u32) -> f32 {
    return f32(h >> 8u) * (1.0 / 16777216.0);
}

// Standard normal from two counters (Box-Muller on (0, 1] x [0, 1)).
fn rng_normal(seed: u32, a: u32, b: u32, c: u32) -> f32 {
    let u1 = (f32(rng_u32(seed, a, b, 2u * c) >> 8u) + 1.0) * (1.0 / 16777216.0);
    let u2 = rng_unit(rng_u32(seed, a, b, 2u * c + 1u));
    return sqrt(-2.0 * log(u1)) * cos(6.283185307 * u2);
}
