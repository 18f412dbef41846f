//! Small deterministic RNGs: SplitMix64 for seeding and test data, and the
//! counter-based hash the kernels use (same bits on CPU and GPU).

/// SplitMix64 (Steele et al.), a fast, well-mixed 64-bit generator.
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// Seeded generator.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }
    /// Uniform integer in [0, n).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n.max(1) as u64) as usize
    }
    /// Standard normal (Box–Muller).
    pub fn normal(&mut self) -> f32 {
        let u = self.next_f32().max(1e-7);
        let v = self.next_f32();
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f32::consts::PI * v).cos()
    }
}

/// PCG hash, bit-identical to `shaders/common/rng.wgsl::pcg_hash`.
pub fn pcg_hash(v: u32) -> u32 {
    let s = v.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
    let w = ((s >> ((s >> 28) + 4)) ^ s).wrapping_mul(277_803_737);
    (w >> 22) ^ w
}

/// Counter-based random bits from (seed, a, b, c), as `rng_u32` in WGSL.
pub fn rng_u32(seed: u32, a: u32, b: u32, c: u32) -> u32 {
    pcg_hash(seed ^ pcg_hash(a ^ pcg_hash(b ^ pcg_hash(c))))
}

/// Uniform in [0, 1) from random bits, as `rng_unit` in WGSL.
pub fn rng_unit(h: u32) -> f32 {
    (h >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// Standard normal from counters, as `rng_normal` in WGSL (Box–Muller).
pub fn rng_normal(seed: u32, a: u32, b: u32, c: u32) -> f32 {
    let u1 = ((rng_u32(seed, a, b, 2 * c) >> 8) as f32 + 1.0) * (1.0 / 16_777_216.0);
    let u2 = rng_unit(rng_u32(seed, a, b, 2 * c + 1));
    (-2.0 * u1.ln()).sqrt() * (std::f32::consts::TAU * u2).cos() // 6.283185307 in WGSL: the same f32
}
