//! [`RngState`]: where a ChaCha8 stream stands, the one form every snapshot and checkpoint
//! stores a random stream in (an environment's binary snapshot, a learner's JSON checkpoint).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// The exact position of one ChaCha8 stream: seed, stream number and word position.
///
/// In JSON it is `{"seed": "<64 hex digits>", "stream": n, "word_pos": "<decimal>"}` (a u128 is
/// written as a string, which every JSON reader keeps exact).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RngState {
    /// The seed.
    pub seed: [u8; 32],
    /// The stream number.
    pub stream: u64,
    /// The word position in the stream.
    pub word_pos: u128,
}

impl RngState {
    /// Where `rng` is.
    pub fn of(rng: &ChaCha8Rng) -> Self {
        Self {
            seed: rng.get_seed(),
            stream: rng.get_stream(),
            word_pos: rng.get_word_pos(),
        }
    }

    /// A generator at this position.
    pub fn rng(&self) -> ChaCha8Rng {
        let mut r = ChaCha8Rng::from_seed(self.seed);
        r.set_stream(self.stream);
        r.set_word_pos(self.word_pos);
        r
    }
}

#[derive(Serialize, Deserialize)]
struct Text {
    seed: String,
    stream: u64,
    word_pos: String,
}

impl Serialize for RngState {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        Text {
            seed: self.seed.iter().map(|b| format!("{b:02x}")).collect(),
            stream: self.stream,
            word_pos: self.word_pos.to_string(),
        }
        .serialize(s)
    }
}

impl<'de> Deserialize<'de> for RngState {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        let t = Text::deserialize(d)?;
        if t.seed.len() != 64 || !t.seed.is_ascii() {
            return Err(D::Error::custom("rng seed must be 64 hex digits"));
        }
        let mut seed = [0u8; 32];
        for (i, b) in seed.iter_mut().enumerate() {
            *b = u8::from_str_radix(&t.seed[2 * i..2 * i + 2], 16)
                .map_err(|e| D::Error::custom(format!("rng seed: {e}")))?;
        }
        let word_pos = t
            .word_pos
            .parse::<u128>()
            .map_err(|e| D::Error::custom(format!("rng word_pos: {e}")))?;
        Ok(Self {
            seed,
            stream: t.stream,
            word_pos,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngCore;

    #[test]
    fn a_stream_resumes_exactly_from_its_state_and_its_json() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        rng.set_stream(3);
        for _ in 0..5 {
            rng.next_u64();
        }
        let state = RngState::of(&rng);
        let json = serde_json::to_string(&state).unwrap();
        assert!(json.contains("\"word_pos\":\"10\""), "{json}");
        let back: RngState = serde_json::from_str(&json).unwrap();
        assert_eq!(back, state);
        let (mut a, mut b) = (back.rng(), rng.clone());
        assert_eq!(a.next_u64(), b.next_u64());
    }

    #[test]
    fn a_bad_seed_or_position_is_refused() {
        for (json, needle) in [
            (
                r#"{"seed":"00","stream":0,"word_pos":"0"}"#,
                "64 hex digits",
            ),
            (
                &format!(
                    r#"{{"seed":"{}","stream":0,"word_pos":"0"}}"#,
                    "zz".repeat(32)
                ),
                "rng seed",
            ),
            (
                &format!(
                    r#"{{"seed":"{}","stream":0,"word_pos":"x"}}"#,
                    "00".repeat(32)
                ),
                "rng word_pos",
            ),
        ] {
            let e = serde_json::from_str::<RngState>(json)
                .unwrap_err()
                .to_string();
            assert!(e.contains(needle), "{e}");
        }
    }
}
