//! "A number or a list of numbers": the YAML shape of gains, per-axis and
//! per-joint values and study parameters, read by one serde visitor.
//!
//! A schema may also allow a mapping (a study parameter's distribution):
//! [`NumberOrList<M>`] then holds it, read by `M`'s [`MapForm`]. The
//! visitor's `expecting` text completes serde's "invalid type: ..., expected
//! ..." messages, so each schema keeps its own wording.

use std::fmt;
use std::marker::PhantomData;

use serde::de::{self, Deserializer, Expected, MapAccess, SeqAccess, Unexpected, Visitor};

/// A number, a list of numbers or (where `M` allows one) a mapping.
#[derive(Debug, Clone, PartialEq)]
pub enum NumberOrList<M = NoMap> {
    /// One number.
    Number(f64),
    /// A list of numbers.
    List(Vec<f64>),
    /// A mapping, read by `M`.
    Map(M),
}

/// The mapping form of a schema that has none: a mapping is refused.
#[derive(Debug, Clone, PartialEq)]
pub enum NoMap {}

/// How the mapping form of a [`NumberOrList`] is read.
pub trait MapForm: Sized {
    /// Reads the mapping; `expected` describes the whole value, for errors.
    fn from_map<'de, A: MapAccess<'de>>(map: A, expected: &dyn Expected) -> Result<Self, A::Error>;
}

impl MapForm for NoMap {
    fn from_map<'de, A: MapAccess<'de>>(_map: A, expected: &dyn Expected) -> Result<Self, A::Error> {
        Err(de::Error::invalid_type(Unexpected::Map, expected))
    }
}

impl NumberOrList {
    /// The numbers: one, or the list.
    pub fn as_slice(&self) -> &[f64] {
        match self {
            Self::Number(x) => std::slice::from_ref(x),
            Self::List(v) => v,
            Self::Map(never) => match *never {},
        }
    }
}

impl<'de> de::Deserialize<'de> for NumberOrList {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        deserialize_number_or_list(d, "a number or a list of numbers", None)
    }
}

/// Reads a number, a list of numbers (exactly `len` of them, if given) or a
/// mapping (see [`MapForm`]); `expecting` names the shape in errors.
pub fn deserialize_number_or_list<'de, D: Deserializer<'de>, M: MapForm>(
    d: D,
    expecting: &'static str,
    len: Option<usize>,
) -> Result<NumberOrList<M>, D::Error> {
    d.deserialize_any(NumberOrListVisitor {
        expecting,
        len,
        map: PhantomData,
    })
}

struct NumberOrListVisitor<M> {
    expecting: &'static str,
    len: Option<usize>,
    map: PhantomData<M>,
}

impl<'de, M: MapForm> Visitor<'de> for NumberOrListVisitor<M> {
    type Value = NumberOrList<M>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(self.expecting)
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Self::Value, E> {
        Ok(NumberOrList::Number(v))
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Self::Value, E> {
        Ok(NumberOrList::Number(v as f64))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Self::Value, E> {
        Ok(NumberOrList::Number(v as f64))
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let mut out = Vec::new();
        match self.len {
            None => {
                while let Some(x) = seq.next_element::<f64>()? {
                    out.push(x);
                }
            }
            Some(len) => {
                for i in 0..len {
                    out.push(seq.next_element()?.ok_or_else(|| de::Error::invalid_length(i, &self))?);
                }
                if seq.next_element::<f64>()?.is_some() {
                    return Err(de::Error::invalid_length(len + 1, &self));
                }
            }
        }
        Ok(NumberOrList::List(out))
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
        M::from_map(map, &self).map(NumberOrList::Map)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn three(text: &str) -> Result<NumberOrList, serde_yaml::Error> {
        deserialize_number_or_list(serde_yaml::Deserializer::from_str(text), "three numbers", Some(3))
    }

    #[test]
    fn numbers_and_lists_are_read() {
        let one: NumberOrList = serde_yaml::from_str("2").expect("a number");
        assert_eq!(one.as_slice(), &[2.0]);
        let many: NumberOrList = serde_yaml::from_str("[1, 2.5]").expect("a list");
        assert_eq!(many.as_slice(), &[1.0, 2.5]);
        assert_eq!(
            three("[1, 2, 3]").expect("three"),
            NumberOrList::List(vec![1.0, 2.0, 3.0])
        );
    }

    #[test]
    fn wrong_shapes_name_the_expected_one() {
        let e = serde_yaml::from_str::<NumberOrList>("{a: 1}").unwrap_err().to_string();
        assert!(
            e.contains("invalid type: map, expected a number or a list of numbers"),
            "{e}"
        );
        let e = three("[1, 2]").unwrap_err().to_string();
        assert!(e.contains("invalid length 2, expected three numbers"), "{e}");
        let e = three("[1, 2, 3, 4]").unwrap_err().to_string();
        assert!(e.contains("invalid length 4, expected three numbers"), "{e}");
    }
}
