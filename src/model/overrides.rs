//! One path for every inference setting (issue 31): `key=value` overrides of
//! [`InferenceConfig`], with the dotted names of `config.json`'s `inference`
//! block (`refine`, `physics.mass`, …). The CLI's `--set` and its shorthand
//! flags, the Python package's keywords and the evaluator's `--set` all go
//! through [`apply`]; the config's serde types are the only list of settings,
//! their values and their defaults. Ranges are checked afterwards by the engine
//! (`validate_opts`), whose messages name the setting.
use serde_json::Value;

use super::config::InferenceConfig;

/// Short names (CLI flags without `--`, Python keywords) that are not the
/// setting's own name, and the dotted key each one sets. Every other setting
/// is reached by its own name; `-` is read as `_` (`--mppi-iters` = `mppi_iters`).
pub const SHORTHANDS: &[(&str, &str)] = &[
    ("n_pairs", "n_pairs_out"),
    ("threshold", "grasp_threshold"),
    ("max_outer", "max_outer_occ"),
    ("min_inner", "min_inner_occ"),
    ("mass", "physics.mass"),
    ("com_estimate", "physics.com_estimate"),
];

/// Settings where `off` (or a negative number) means "no limit" (`null`).
const OFF_MEANS_NULL: &[&str] = &["max_cloud_hits"];

/// Why an override was refused.
#[derive(Debug, Clone, PartialEq)]
pub enum OverrideError {
    /// No such setting (the message lists them).
    Unknown(String),
    /// The value does not fit the setting (the message names both).
    Value(String),
}

impl std::fmt::Display for OverrideError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Unknown(m) | Self::Value(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for OverrideError {}

/// The dotted key a name means: a [`SHORTHANDS`] entry's key, else the name with `-` read as `_`.
pub fn key_of(name: &str) -> String {
    let n = name.replace('-', "_");
    SHORTHANDS.iter().find(|(s, _)| *s == n).map_or(n, |(_, k)| k.to_string())
}

/// `--no-validation` / `validation=False`: validation thresholds that every
/// occupancy passes (finite, so the result's settings block states them) and
/// no cloud check.
pub fn no_validation() -> Vec<(String, Value)> {
    vec![("max_outer_occ".into(), Value::from(2.0)), ("min_inner_occ".into(), Value::from(-1.0)), ("max_cloud_hits".into(), Value::Null)]
}

/// A value as a command line writes it: JSON when it parses (numbers,
/// `true`/`false`, `null`, quoted strings, arrays, objects), else the word
/// itself as a string (`refine=none`, `pairing=physics`).
pub fn parse_value(s: &str) -> Value {
    serde_json::from_str(s).unwrap_or_else(|_| Value::String(s.to_string()))
}

/// `key=value` ([`parse_value`]).
pub fn parse_assignment(s: &str) -> Result<(String, Value), OverrideError> {
    let (k, v) =
        s.split_once('=').ok_or_else(|| OverrideError::Value(format!("{s:?}: expected key=value, e.g. refine=none or physics.mass=8")))?;
    Ok((k.trim().to_string(), parse_value(v.trim())))
}

/// Every settable dotted key, in the config's order (nested blocks expanded).
pub fn keys(o: &InferenceConfig) -> Vec<String> {
    fn walk(v: &Value, prefix: &str, out: &mut Vec<String>) {
        if let Value::Object(m) = v {
            for (k, c) in m {
                let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                if c.is_object() {
                    walk(c, &key, out);
                } else {
                    out.push(key);
                }
            }
        }
    }
    let mut out = Vec::new();
    walk(&serde_json::to_value(o).expect("settings serialize"), "", &mut out);
    out
}

/// The refusal of a name that is no setting of `o`, with the list of them.
fn unknown(name: &str, o: &InferenceConfig) -> OverrideError {
    OverrideError::Unknown(format!(
        "unknown setting '{name}'; the settings are: {} (and the short names {})",
        keys(o).join(", "),
        SHORTHANDS.iter().map(|(s, k)| format!("{s} = {k}")).collect::<Vec<_>>().join(", ")
    ))
}

/// The value at dotted `key` (`physics.mass`) of a settings document, if it has one.
pub fn value_at<'a>(doc: &'a Value, key: &str) -> Option<&'a Value> {
    key.split('.').try_fold(doc, |v, part| v.get(part))
}

/// The dotted key that `name` sets ([`key_of`]): a leaf setting or a block
/// (`physics`); [`OverrideError::Unknown`] when it names neither.
pub fn resolve(name: &str) -> Result<String, OverrideError> {
    let o = InferenceConfig::default();
    let key = key_of(name);
    let doc = serde_json::to_value(&o).expect("settings serialize");
    let known = value_at(&doc, &key).is_some();
    if known {
        Ok(key)
    } else {
        Err(unknown(name, &o))
    }
}

/// `o` with `overrides` applied in order. `name` may be a dotted key, a
/// shorthand, or a block (`physics`) given an object, which is merged. An
/// unknown name is refused with the list of settings; a value that does not
/// fit is refused with serde's reason (the allowed words of a choice, the
/// expected type).
pub fn apply(o: &InferenceConfig, overrides: &[(String, Value)]) -> Result<InferenceConfig, OverrideError> {
    let mut doc = serde_json::to_value(o).expect("settings serialize");
    for (name, value) in overrides {
        let key = key_of(name);
        let mut slot = &mut doc;
        for part in key.split('.') {
            slot = match slot.get_mut(part) {
                Some(s) => s,
                None => return Err(unknown(name, o)),
            };
        }
        let off = OFF_MEANS_NULL.contains(&key.as_str()) && (value.as_str() == Some("off") || value.as_f64().is_some_and(|v| v < 0.0));
        match (slot, value) {
            (Value::Object(m), Value::Object(new)) => {
                for (k, v) in new {
                    if !m.contains_key(k) {
                        return Err(unknown(&format!("{key}.{k}"), o));
                    }
                    m.insert(k.clone(), v.clone());
                }
            }
            (s, _) if off => *s = Value::Null,
            (s, v) => *s = v.clone(),
        }
        if let Err(e) = serde_json::from_value::<InferenceConfig>(doc.clone()) {
            return Err(OverrideError::Value(format!("{name} = {value}: {e}")));
        }
    }
    Ok(serde_json::from_value(doc).expect("checked after every override"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::config::{LocalField, Pairing, Refine};

    fn set(o: &InferenceConfig, kv: &[&str]) -> Result<InferenceConfig, OverrideError> {
        let v: Vec<(String, Value)> = kv.iter().map(|s| parse_assignment(s).unwrap()).collect();
        apply(o, &v)
    }

    #[test]
    fn overrides_reach_every_setting_by_its_name_or_its_short_name() {
        let base = InferenceConfig::default();
        let o = set(
            &base,
            &[
                "refine=none",
                "n_pairs=7",
                "physics.mass=-1",
                "mass=8",
                "local_field=per-iteration",
                "pairing=physics",
                "k_inner=3",
                "standoff=0.01",
            ],
        )
        .unwrap();
        assert_eq!(o.refine, Refine::None);
        assert_eq!(o.n_pairs_out, 7);
        assert_eq!(o.physics.mass, 8.0, "the later override wins; negatives parse (the engine checks ranges)");
        assert_eq!(o.local_field, LocalField::PerIteration, "per-iteration and per_iteration both name it");
        assert_eq!(o.pairing, Pairing::Physics);
        assert_eq!((o.k_inner, o.standoff), (3, 0.01));
        let o = set(&base, &["max_cloud_hits=off"]).unwrap();
        assert_eq!(o.max_cloud_hits, None);
        let o = set(&base, &["max_cloud_hits=-1"]).unwrap();
        assert_eq!(o.max_cloud_hits, None);
        let o = set(&base, &["max_cloud_hits=4"]).unwrap();
        assert_eq!(o.max_cloud_hits, Some(4));
        let o = apply(&base, &[("physics".into(), serde_json::json!({"iters": 8}))]).unwrap();
        assert_eq!((o.physics.iters, o.physics.mass), (8, base.physics.mass), "a block merges");
        let o = apply(&base, &no_validation()).unwrap();
        assert_eq!((o.max_outer_occ, o.min_inner_occ, o.max_cloud_hits), (2.0, -1.0, None));
        // every key the list names can be set to its own value
        let all: Vec<(String, Value)> = keys(&base)
            .into_iter()
            .map(|k| {
                let v = k.split('.').fold(serde_json::to_value(&base).unwrap(), |v, p| v[p].clone());
                (k, v)
            })
            .collect();
        assert!(all.len() > 30);
        assert_eq!(apply(&base, &all).unwrap(), base);
    }

    #[test]
    fn bad_overrides_name_the_setting_and_the_reason() {
        let base = InferenceConfig::default();
        let e = set(&base, &["refine=fast"]).unwrap_err();
        assert!(matches!(e, OverrideError::Value(_)));
        assert!(e.to_string().contains("refine") && e.to_string().contains("local"), "{e}");
        let e = set(&base, &["n_pairs=lots"]).unwrap_err();
        assert!(e.to_string().starts_with("n_pairs = \"lots\""), "{e}");
        let e = set(&base, &["nonsense=1"]).unwrap_err();
        assert!(matches!(e, OverrideError::Unknown(_)));
        assert!(e.to_string().contains("physics.mass") && e.to_string().contains("n_pairs = n_pairs_out"), "{e}");
        let e = apply(&base, &[("physics".into(), serde_json::json!({"weight": 8}))]).unwrap_err();
        assert!(matches!(e, OverrideError::Unknown(_)), "{e}");
        assert!(parse_assignment("refine").is_err());
        assert_eq!(resolve("mass").unwrap(), "physics.mass");
        assert_eq!(resolve("physics").unwrap(), "physics");
        assert!(matches!(resolve("masss"), Err(OverrideError::Unknown(_))));
    }
}
