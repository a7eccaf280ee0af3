//! How angles leave the library in JSON: the analysis
//! computes in radians; its serialised form is in degrees, and every such
//! key says so (`phi_deg`, `rate_deg_per_time`), so that nobody reading
//! `--json` output has to guess the unit.

use serde::Serializer;

pub fn deg<S: Serializer>(rad: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_f64(rad.to_degrees())
}

pub(crate) fn deg_opt<S: Serializer>(rad: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
    match rad {
        Some(r) => s.serialize_some(&r.to_degrees()),
        None => s.serialize_none(),
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn angles_are_written_in_degrees_under_keys_that_say_so() {
        let b = crate::temporal::Behaviour::Steady {
            mean: std::f64::consts::FRAC_PI_2,
        };
        assert_eq!(
            serde_json::to_value(b).unwrap(),
            serde_json::json!({"kind": "steady", "mean_deg": 90.0})
        );
        let d = crate::temporal::Behaviour::Drifting {
            rate: std::f64::consts::PI,
        };
        assert_eq!(
            serde_json::to_value(d).unwrap(),
            serde_json::json!({"kind": "drifting", "rate_deg_per_time": 180.0})
        );
        assert_eq!(
            serde_json::to_value(crate::classify::State::Oscillating).unwrap(),
            serde_json::json!("oscillating")
        );
    }
}
