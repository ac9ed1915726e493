//! R1 — the thesis's two random generators (§3.1.1), and the hashes the noises are built from.
//!
//! * [`Lcg`]: the linear congruential generator `x(n+1) = (a·x(n) + b) mod 2^32` with the
//!   Numerical Recipes constants `a = 1664525`, `b = 1013904223`.
//! * [`poly_hash24`]: the stateless hash `f(x) = (x(x(x(x(x+1)+1)+1)+1)+1) mod 2^24`, the Horner form
//!   of `x⁵+x⁴+x³+x²+x`. The thesis found experimentally that it is a bijection on `0..2^24`; this is
//!   Rivest's criterion for permutation polynomials modulo `2^w` (a₁ odd, a₂+a₄ even, a₃+a₅ even),
//!   so it holds for every `w`, and a test checks the 2^24 case exhaustively.
//!
//! A polynomial modulo `2^w` only carries information upwards: bit `k` of `f(x)` depends on bits
//! `0..=k` of `x` alone, so its low bits repeat with short periods and are unfit for noise on their
//! own. [`mix32`] therefore alternates the same polynomial (mod 2^32, still a bijection) with an
//! xorshift that brings the high bits down — the multiply/xorshift shape of MurmurHash's finaliser,
//! with the thesis's polynomial as the multiply. Everything random in the runtime comes from here,
//! so the same seed gives the same numbers on every platform.

/// The thesis's polynomial hash modulo 2^24 (R1, §3.1.1): four multiplications, four additions and
/// one mask.
#[inline]
pub const fn poly_hash24(x: u32) -> u32 {
    poly32(x) & 0x00FF_FFFF
}

/// The same polynomial modulo 2^32; a bijection on `u32` by Rivest's criterion.
#[inline]
pub const fn poly32(x: u32) -> u32 {
    let mut h = x.wrapping_add(1);
    h = x.wrapping_mul(h).wrapping_add(1);
    h = x.wrapping_mul(h).wrapping_add(1);
    h = x.wrapping_mul(h).wrapping_add(1);
    x.wrapping_mul(h)
}

/// A well-mixed 32-bit hash: `poly32` and xorshift, twice. A bijection on `u32`.
#[inline]
pub const fn mix32(x: u32) -> u32 {
    let mut h = poly32(x ^ 0x9E37_79B9);
    h ^= h >> 15;
    h = poly32(h);
    h ^= h >> 13;
    h = poly32(h);
    h ^ (h >> 16)
}

/// Hash of a lattice point and a seed: nested like Perlin's permutation, `mix(x + mix(y + mix(z +
/// mix(seed))))`.
#[inline]
pub const fn hash3(seed: u32, x: u32, y: u32, z: u32) -> u32 {
    mix32(x.wrapping_add(mix32(y.wrapping_add(mix32(z.wrapping_add(mix32(seed)))))))
}

/// The top 24 bits of a hash as a float in [0, 1).
#[inline]
pub const fn unit_f32(h: u32) -> f32 {
    (h >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// The thesis's linear congruential generator (R1), returning floats in [0, 1).
#[derive(Clone, Debug)]
pub struct Lcg {
    state: u32,
}

impl Lcg {
    pub const A: u32 = 1_664_525;
    pub const B: u32 = 1_013_904_223;

    /// A generator whose first state is the mixed seed (so seeds 0, 1, 2 start far apart).
    pub const fn new(seed: u32) -> Self {
        Lcg { state: mix32(seed) }
    }

    /// `x(n+1) = (a·x(n) + b) mod 2^32`.
    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        self.state = self.state.wrapping_mul(Self::A).wrapping_add(Self::B);
        self.state
    }

    /// The next number in [0, 1), from the high 24 bits (the LCG's low bits have short periods).
    #[inline]
    pub fn next_f32(&mut self) -> f32 {
        unit_f32(self.next_u32())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec;

    /// The thesis's claim (§3.1.1): `f` takes a different value for every x in 0..2^24.
    #[test]
    fn poly_hash24_is_a_bijection_on_2_pow_24() {
        const N: usize = 1 << 24;
        let mut seen = vec![0u64; N / 64];
        for x in 0..N as u32 {
            let h = poly_hash24(x) as usize;
            let (word, bit) = (h / 64, h % 64);
            assert_eq!(seen[word] >> bit & 1, 0, "f({x}) = {h} was already taken");
            seen[word] |= 1 << bit;
        }
        assert!(seen.iter().all(|w| *w == u64::MAX));
    }

    #[test]
    fn poly_hash24_matches_the_expanded_polynomial() {
        for x in [0u64, 1, 2, 3, 1000, 123_456, (1 << 24) - 1] {
            let x = u128::from(x as u32);
            let expanded = (x.pow(5) + x.pow(4) + x.pow(3) + x.pow(2) + x) % (1 << 24);
            assert_eq!(u128::from(poly_hash24(x as u32)), expanded, "x = {x}");
        }
    }

    #[test]
    fn lcg_follows_its_recurrence_and_seeds_repeat() {
        let mut a = Lcg::new(7);
        let mut b = Lcg::new(7);
        let first = a.state;
        assert_eq!(
            a.next_u32(),
            first.wrapping_mul(Lcg::A).wrapping_add(Lcg::B)
        );
        b.next_u32();
        for _ in 0..100 {
            let x = a.next_f32();
            assert_eq!(x, b.next_f32());
            assert!((0.0..1.0).contains(&x));
        }
        assert_ne!(Lcg::new(1).next_u32(), Lcg::new(2).next_u32());
    }

    /// Flipping one input bit flips about half of the output bits of `mix32`, on average.
    #[test]
    fn mix32_avalanches() {
        let mut flipped = 0u64;
        let mut trials = 0u64;
        for x in 0..4096u32 {
            let h = mix32(x);
            for bit in 0..32 {
                flipped += u64::from((h ^ mix32(x ^ (1 << bit))).count_ones());
                trials += 1;
            }
        }
        let mean = flipped as f64 / trials as f64;
        assert!((15.0..17.0).contains(&mean), "mean flipped bits {mean}");
    }

    /// Neighbouring lattice points give unrelated values: the low bit of `hash3` is balanced and
    /// uncorrelated along each axis (the plain polynomial fails this).
    #[test]
    fn hash3_low_bits_have_no_lattice_pattern() {
        let mut same_as_right = 0;
        let mut ones = 0;
        let n = 256;
        for y in 0..n {
            for x in 0..n {
                let a = hash3(5, x, y, 0) & 1;
                ones += a;
                same_as_right += u32::from(a == hash3(5, x + 1, y, 0) & 1);
            }
        }
        let total = (n * n) as f64;
        assert!((f64::from(ones) / total - 0.5).abs() < 0.01);
        assert!((f64::from(same_as_right) / total - 0.5).abs() < 0.01);
        // The thesis polynomial alone alternates its low bit along x.
        assert_ne!(poly32(0) & 1, poly32(1) & 1);
        assert_eq!(poly32(0) & 1, poly32(2) & 1);
    }
}
