//! The box space of observations and actions (Gymnasium's `spaces.Box`).

use serde::{Deserialize, Serialize};

/// A box space `[low, high]` per dimension (Gymnasium's `spaces.Box`), f32.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BoxSpace {
    /// Lower bounds (may be −∞ for observations).
    #[serde(with = "bounds_serde")]
    pub low: Vec<f32>,
    /// Upper bounds (may be +∞ for observations).
    #[serde(with = "bounds_serde")]
    pub high: Vec<f32>,
}

impl BoxSpace {
    /// A box with the given bounds.
    ///
    /// # Panics
    /// If the lengths differ or some `low > high`.
    pub fn new(low: Vec<f32>, high: Vec<f32>) -> Self {
        assert_eq!(
            low.len(),
            high.len(),
            "BoxSpace: low and high lengths differ"
        );
        assert!(
            low.iter().zip(&high).all(|(l, h)| l <= h),
            "BoxSpace: low > high"
        );
        Self { low, high }
    }
    /// `dim` dimensions, all with bounds `[low, high]`.
    pub fn uniform(dim: usize, low: f32, high: f32) -> Self {
        Self::new(vec![low; dim], vec![high; dim])
    }
    /// Number of dimensions.
    pub fn dim(&self) -> usize {
        self.low.len()
    }
}

/// JSON has no ±∞: bounds are written as numbers, or the strings "inf" / "-inf".
mod bounds_serde {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    #[serde(untagged)]
    enum Bound {
        Num(f32),
        Text(String),
    }

    pub fn serialize<S: Serializer>(v: &[f32], s: S) -> Result<S::Ok, S::Error> {
        let b: Vec<Bound> = v
            .iter()
            .map(|&x| {
                if x == f32::INFINITY {
                    Bound::Text("inf".into())
                } else if x == f32::NEG_INFINITY {
                    Bound::Text("-inf".into())
                } else {
                    Bound::Num(x)
                }
            })
            .collect();
        b.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f32>, D::Error> {
        let b = Vec::<Bound>::deserialize(d)?;
        b.into_iter()
            .map(|x| match x {
                Bound::Num(v) => Ok(v),
                Bound::Text(t) if t == "inf" => Ok(f32::INFINITY),
                Bound::Text(t) if t == "-inf" => Ok(f32::NEG_INFINITY),
                Bound::Text(t) => Err(serde::de::Error::custom(format!("bad bound {t:?}"))),
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_space_json_roundtrip_with_infinities() {
        let b = BoxSpace::new(vec![f32::NEG_INFINITY, -1.0], vec![f32::INFINITY, 2.5]);
        let j = serde_json::to_string(&b).unwrap();
        assert!(j.contains("\"inf\""), "{j}");
        let back: BoxSpace = serde_json::from_str(&j).unwrap();
        assert_eq!(back, b);
    }
}
