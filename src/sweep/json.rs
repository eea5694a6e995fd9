//! Reading the sweep folder's JSON with every number exactly as written.
//!
//! serde_json's default float parser is fast but not correctly rounded: a 17-digit
//! float such as `1.0280389129293481` would come back one step off
//! (`1.028038912929348`), so a manifest read back with it would run, and list in
//! results.csv, a value other than the one planned. The crate is built with its
//! `float_roundtrip` feature (Cargo.toml), which reads the shortest round-trip text it
//! writes back to the same bits; these are the sweep's only ways in.

use serde::de::DeserializeOwned;

/// Parses JSON text into `T`, numbers exact.
pub fn from_str<T: DeserializeOwned>(text: &str) -> Result<T, String> {
    serde_json::from_str(text).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seventeen_digit_floats_read_back_to_the_bits_they_were_written_from() {
        // the value serde_json's fast parser reads one step off
        let x: f64 = "1.0280389129293481".parse().unwrap();
        let text = serde_json::to_string(&x).unwrap();
        assert_eq!(text, "1.0280389129293481");
        assert_eq!(from_str::<f64>(&text).unwrap().to_bits(), x.to_bits());
        let mut bits = 0x3ff0_0000_0000_0001_u64;
        for _ in 0..10_000 {
            bits =
                bits.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407) >> 2 | 0x3000_0000_0000_0000;
            let v = f64::from_bits(bits);
            let back: f64 = from_str(&serde_json::to_string(&v).unwrap()).unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{v:e}");
        }
    }
}
