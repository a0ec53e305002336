//! Missing values (NaN) through JSON, which has no NaN: written as `null` and read back as NaN, so that side
//! channels with holes and summaries of empty columns survive a worker's reply and a saved session.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// For a `Vec<f64>` field: `#[serde(with = "crate::io::missing::values")]`.
pub mod values {
    use super::*;

    pub fn serialize<S: Serializer>(values: &[f64], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(values.iter().map(|v| v.is_finite().then_some(*v)))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        let values: Vec<Option<f64>> = Vec::deserialize(d)?;
        Ok(values.into_iter().map(|v| v.unwrap_or(f64::NAN)).collect())
    }
}

/// For an `f64` field: `#[serde(with = "crate::io::missing::value")]`.
pub mod value {
    use super::*;

    pub fn serialize<S: Serializer>(value: &f64, s: S) -> Result<S::Ok, S::Error> {
        value.is_finite().then_some(*value).serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }
}

#[cfg(test)]
mod tests {
    #[derive(serde::Serialize, serde::Deserialize)]
    struct Holey {
        #[serde(with = "super::values")]
        v: Vec<f64>,
        #[serde(with = "super::value")]
        x: f64,
    }

    #[test]
    fn holes_round_trip_through_json() {
        let text = serde_json::to_string(&Holey { v: vec![1.5, f64::NAN, -2.0], x: f64::INFINITY }).unwrap();
        assert_eq!(text, r#"{"v":[1.5,null,-2.0],"x":null}"#);
        let back: Holey = serde_json::from_str(&text).unwrap();
        assert_eq!((back.v[0], back.v[2]), (1.5, -2.0));
        assert!(back.v[1].is_nan() && back.x.is_nan());
    }
}
