//! Bit-exact serde for `f64` values (used by checkpoints).
//!
//! Finite values are written as JSON numbers (exact with `serde_json`'s `float_roundtrip`,
//! which this crate enables); non-finite values, which JSON cannot hold, as the strings
//! `"inf"`, `"-inf"` and `"nan:XXXXXXXXXXXXXXXX"` (the NaN's 64 bits in hex, so even its
//! payload survives).

use serde::de::{Error, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;

/// An `f64` with the exact encoding above.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Exact(pub f64);

impl Serialize for Exact {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let v = self.0;
        if v.is_finite() {
            s.serialize_f64(v)
        } else if v == f64::INFINITY {
            s.serialize_str("inf")
        } else if v == f64::NEG_INFINITY {
            s.serialize_str("-inf")
        } else {
            s.serialize_str(&format!("nan:{:016x}", v.to_bits()))
        }
    }
}

impl<'de> Deserialize<'de> for Exact {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Exact;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number, \"inf\", \"-inf\" or \"nan:<hex bits>\"")
            }
            fn visit_f64<E: Error>(self, v: f64) -> Result<Exact, E> {
                Ok(Exact(v))
            }
            fn visit_i64<E: Error>(self, v: i64) -> Result<Exact, E> {
                Ok(Exact(v as f64))
            }
            fn visit_u64<E: Error>(self, v: u64) -> Result<Exact, E> {
                Ok(Exact(v as f64))
            }
            fn visit_str<E: Error>(self, v: &str) -> Result<Exact, E> {
                match v {
                    "inf" => Ok(Exact(f64::INFINITY)),
                    "-inf" => Ok(Exact(f64::NEG_INFINITY)),
                    _ => v
                        .strip_prefix("nan:")
                        .and_then(|h| u64::from_str_radix(h, 16).ok())
                        .map(|b| Exact(f64::from_bits(b)))
                        .ok_or_else(|| E::custom(format!("not a number: {v:?}"))),
                }
            }
        }
        d.deserialize_any(V)
    }
}

/// `#[serde(with = "crate::exact::scalar")]` for `f64` fields.
pub(crate) mod scalar {
    use super::*;
    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        Exact(*v).serialize(s)
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Exact::deserialize(d)?.0)
    }
}

/// `#[serde(with = "crate::exact::vec")]` for `Vec<f64>` fields.
pub(crate) mod vec {
    use super::*;
    pub fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(|&x| Exact(x)))
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        Ok(Vec::<Exact>::deserialize(d)?
            .into_iter()
            .map(|e| e.0)
            .collect())
    }
}

/// `#[serde(with = "crate::exact::opt_vecvec")]` for `Option<Vec<Vec<f64>>>` fields.
pub(crate) mod opt_vecvec {
    use super::*;
    pub fn serialize<S: Serializer>(v: &Option<Vec<Vec<f64>>>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            None => s.serialize_none(),
            Some(rows) => s.serialize_some(
                &rows
                    .iter()
                    .map(|r| r.iter().map(|&x| Exact(x)).collect::<Vec<_>>())
                    .collect::<Vec<_>>(),
            ),
        }
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec<Vec<f64>>>, D::Error> {
        Ok(Option::<Vec<Vec<Exact>>>::deserialize(d)?.map(|rows| {
            rows.into_iter()
                .map(|r| r.into_iter().map(|e| e.0).collect())
                .collect()
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_every_bit() {
        let nan_neg = f64::from_bits(0xfff8_0000_0000_0001);
        let vals = vec![
            0.1,
            -0.0,
            1e-310,
            f64::MAX,
            f64::MIN_POSITIVE,
            1.0 / 3.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            nan_neg,
            12345.0,
        ];
        #[derive(Serialize, Deserialize)]
        struct T(#[serde(with = "vec")] Vec<f64>);
        let s = serde_json::to_string(&T(vals.clone())).unwrap();
        let back: T = serde_json::from_str(&s).unwrap();
        for (a, b) in vals.iter().zip(&back.0) {
            assert_eq!(a.to_bits(), b.to_bits(), "{a} in {s}");
        }
        // many random-looking values
        let mut x = 0.123456789f64;
        for _ in 0..10_000 {
            x = (x * 3.999 * (1.0 - x)).abs() + 1e-17;
            let s = serde_json::to_string(&Exact(x)).unwrap();
            let y: Exact = serde_json::from_str(&s).unwrap();
            assert_eq!(x.to_bits(), y.0.to_bits());
        }
    }
}
