//! (seed, stream, chunk) ⇒ a portable stream of random numbers: u64 and uniform f64 in [0, 1).
//!
//! Written out here (SplitMix64 and Xoshiro256++, after Vigna's reference code) rather
//! than taken from `rand`, so that the numbers a seed gives never change with a library
//! version or a platform: `rand` reserves the right to change its generators and its
//! float conversion. A chunk's generator depends only on (seed, stream, chunk), so work
//! split into chunks gives the same numbers whichever thread draws them.
//!
//! [`Xoshiro256PlusPlusX8`] steps eight generators at once, for vectorised code.
//! [`Xoshiro256PlusPlus`] also implements `rand`'s core trait (`rand::TryRng`, so
//! `rand::Rng`), for code that wants `rand`'s distributions over this stream; the
//! project's own draws call [`Xoshiro256PlusPlus::next_u64`] and
//! [`Xoshiro256PlusPlus::next_f64`], whose numbers no `rand` version can change.

use std::convert::Infallible;

/// SplitMix64: a 64-bit state advanced by the golden-ratio increment, then mixed.
#[derive(Clone, Debug)]
pub struct SplitMix64 {
    state: u64,
}

/// 2^64 / φ, the SplitMix64 increment.
const GOLDEN_GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// The SplitMix64 output function (a bijection of u64).
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl SplitMix64 {
    pub fn new(seed: u64) -> SplitMix64 {
        SplitMix64 { state: seed }
    }

    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(GOLDEN_GAMMA);
        mix(self.state)
    }
}

/// Xoshiro256++: 256 bits of state, period 2^256 − 1.
#[derive(Clone, Debug)]
pub struct Xoshiro256PlusPlus {
    s: [u64; 4],
}

impl Xoshiro256PlusPlus {
    /// The generator with this state (not all zero).
    pub fn from_state(s: [u64; 4]) -> Xoshiro256PlusPlus {
        assert!(s.iter().any(|&w| w != 0), "an all-zero state never leaves zero");
        Xoshiro256PlusPlus { s }
    }

    /// The generator whose state is four successive outputs of SplitMix64 from `seed`
    /// (the seeding the algorithm's authors recommend; never all zero).
    pub fn from_seed(seed: u64) -> Xoshiro256PlusPlus {
        let mut sm = SplitMix64::new(seed);
        Xoshiro256PlusPlus { s: std::array::from_fn(|_| sm.next_u64()) }
    }

    /// The generator of one chunk of one stream: seeded by mixing `seed`, then `stream`,
    /// then `chunk` through the SplitMix64 output function.
    pub fn for_chunk(seed: u64, stream: u64, chunk: u64) -> Xoshiro256PlusPlus {
        let key = mix(mix(mix(seed.wrapping_add(GOLDEN_GAMMA)) ^ stream) ^ chunk);
        Xoshiro256PlusPlus::from_seed(key)
    }

    #[inline(always)]
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[0].wrapping_add(s[3]).rotate_left(23).wrapping_add(s[0]);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// A uniform number in [0, 1): the top 53 bits of the next output times 2^−53.
    #[inline(always)]
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// Eight Xoshiro256++ generators stepped together: lane k gives the numbers generator k
/// would alone, and the loop over the lanes compiles to vector instructions.
#[derive(Clone, Debug)]
pub struct Xoshiro256PlusPlusX8 {
    /// Word w of lane k's state at s[w][k].
    s: [[u64; 8]; 4],
}

impl Xoshiro256PlusPlusX8 {
    /// The eight generators, side by side.
    pub fn new(lanes: [Xoshiro256PlusPlus; 8]) -> Xoshiro256PlusPlusX8 {
        Xoshiro256PlusPlusX8 { s: std::array::from_fn(|w| std::array::from_fn(|k| lanes[k].s[w])) }
    }

    /// The next number of every lane.
    #[inline(always)]
    pub fn next_u64(&mut self) -> [u64; 8] {
        let mut result = [0u64; 8];
        let [s0, s1, s2, s3] = &mut self.s;
        for k in 0..8 {
            result[k] = s0[k].wrapping_add(s3[k]).rotate_left(23).wrapping_add(s0[k]);
            let t = s1[k] << 17;
            s2[k] ^= s0[k];
            s3[k] ^= s1[k];
            s1[k] ^= s2[k];
            s0[k] ^= s3[k];
            s2[k] ^= t;
            s3[k] = s3[k].rotate_left(45);
        }
        result
    }
}

/// `rand`'s view of the stream: `next_u64` is ours, `next_u32` its upper half (the
/// better bits of Xoshiro256++, as its authors advise), bytes little-endian.
impl rand::TryRng for Xoshiro256PlusPlus {
    type Error = Infallible;

    #[inline]
    fn try_next_u32(&mut self) -> Result<u32, Infallible> {
        Ok((Xoshiro256PlusPlus::next_u64(self) >> 32) as u32)
    }

    #[inline]
    fn try_next_u64(&mut self) -> Result<u64, Infallible> {
        Ok(Xoshiro256PlusPlus::next_u64(self))
    }

    #[inline]
    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Infallible> {
        rand::rand_core::utils::fill_bytes_via_next_word(dst, || Ok(Xoshiro256PlusPlus::next_u64(self)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_gives_the_reference_implementations_numbers() {
        // splitmix64.c (Vigna), seed 1477776061723855037
        let mut sm = SplitMix64::new(1477776061723855037);
        for expected in [1985237415132408290, 2979275885539914483, 13511426838097143398, 8488337342461049707] {
            assert_eq!(sm.next_u64(), expected);
        }
    }

    #[test]
    fn xoshiro256plusplus_gives_the_reference_implementations_numbers() {
        // xoshiro256plusplus.c (Blackman and Vigna), state (1, 2, 3, 4)
        let mut rng = Xoshiro256PlusPlus::from_state([1, 2, 3, 4]);
        for expected in [41943041, 58720359, 3588806011781223, 3591011842654386, 9228616714210784205] {
            assert_eq!(rng.next_u64(), expected);
        }
    }

    #[test]
    fn uniforms_are_the_top_53_bits_and_lie_in_the_half_open_unit_interval() {
        let mut a = Xoshiro256PlusPlus::from_state([1, 2, 3, 4]);
        // 41943041 >> 11 = 20480
        assert_eq!(a.next_f64(), 20480.0 / 9007199254740992.0);
        let mut rng = Xoshiro256PlusPlus::for_chunk(7, 1, 3);
        for _ in 0..10_000 {
            let u = rng.next_f64();
            assert!((0.0..1.0).contains(&u), "{u}");
        }
    }

    #[test]
    fn chunks_and_streams_are_different_sequences() {
        let first = |seed, stream, chunk| Xoshiro256PlusPlus::for_chunk(seed, stream, chunk).next_u64();
        let base = first(1, 0, 0);
        assert_ne!(base, first(1, 0, 1));
        assert_ne!(base, first(1, 1, 0));
        assert_ne!(base, first(2, 0, 0));
        assert_eq!(base, first(1, 0, 0));
    }

    #[test]
    fn eight_lanes_give_eight_generators_numbers() {
        let alone: [Xoshiro256PlusPlus; 8] = std::array::from_fn(|k| Xoshiro256PlusPlus::for_chunk(3, 9, k as u64));
        let mut lanes = Xoshiro256PlusPlusX8::new(alone.clone());
        let mut alone = alone;
        for step in 0..1000 {
            let together = lanes.next_u64();
            for (k, rng) in alone.iter_mut().enumerate() {
                assert_eq!(together[k], rng.next_u64(), "step {step}, lane {k}");
            }
        }
    }

    #[test]
    fn rand_sees_the_same_stream() {
        use rand::{Rng, RngExt};
        let mut ours = Xoshiro256PlusPlus::from_state([1, 2, 3, 4]);
        let mut theirs = Xoshiro256PlusPlus::from_state([1, 2, 3, 4]);
        assert_eq!(Rng::next_u64(&mut theirs), ours.next_u64(), "next_u64 through rand");
        assert_eq!(Rng::next_u32(&mut theirs), (ours.next_u64() >> 32) as u32, "next_u32: the upper half");
        let mut bytes = [0u8; 12];
        Rng::fill_bytes(&mut theirs, &mut bytes);
        let (a, b) = (ours.next_u64().to_le_bytes(), ours.next_u64().to_le_bytes());
        assert_eq!(bytes[..8], a, "fill_bytes: first word, little-endian");
        assert_eq!(bytes[8..], b[..4], "fill_bytes: the start of the second word");
        let x: f64 = theirs.random_range(2.0..3.0);
        assert!((2.0..3.0).contains(&x), "a rand distribution over our stream: {x}");
    }
}
