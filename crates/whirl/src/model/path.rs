//! Dotted paths into a model: `speed.rpm`, `contact[0].clearance`,
//! `unbalance[1].magnitude`, `rotor[0].section[2].length` — the field names
//! of the model file (docs/model-file.md), arrays of tables indexed from 0.
//! A sweep sets numbers through them; the result is parsed and validated
//! again, so a value the model cannot take is the same clear error as in a
//! file.

use super::Model;
use crate::InputError;
use serde::Deserialize;

/// One segment of a path: a key and an optional array index.
fn segments(path: &str) -> Result<Vec<(&str, Option<usize>)>, String> {
    if path.is_empty() {
        return Err("is empty".into());
    }
    path.split('.')
        .map(|seg| {
            let (key, index) = match seg.find('[') {
                Some(i) => {
                    let rest = &seg[i + 1..];
                    let Some(inner) = rest.strip_suffix(']') else {
                        return Err(format!("segment `{seg}`: an index is written `name[k]`"));
                    };
                    let k = inner
                        .parse::<usize>()
                        .map_err(|_| format!("segment `{seg}`: `{inner}` is not an index ≥ 0"))?;
                    (&seg[..i], Some(k))
                }
                None => (seg, None),
            };
            if key.is_empty() || !key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                return Err(format!("segment `{seg}` is not a field name"));
            }
            Ok((key, index))
        })
        .collect()
}

/// The model with the number at `path` set to `value`, re-validated.
/// Errors name the path (field) and say why: an unknown field, an index out
/// of range, a field that is not a number, or the value the model rejects.
pub fn set_number(model: &Model, path: &str, value: f64) -> Result<Model, InputError> {
    let err = |reason: String| InputError::field(path, reason);
    let segs = segments(path).map_err(err)?;
    let mut doc = toml::Value::try_from(model)
        .map_err(|e| err(format!("cannot represent the model: {e}")))?;
    let mut here = &mut doc;
    let last = segs.len() - 1;
    for (i, &(key, index)) in segs.iter().enumerate() {
        let table = here
            .as_table_mut()
            .ok_or_else(|| err(format!("`{key}` is inside a value that is not a table")))?;
        if i == last && index.is_none() {
            let old = table.get(key);
            let new = match old {
                Some(toml::Value::Integer(_)) => {
                    if value.fract() != 0.0 || !value.is_finite() || value.abs() > 9.0e15 {
                        return Err(err(format!(
                            "is an integer field; {value} is not an integer"
                        )));
                    }
                    toml::Value::Integer(value as i64)
                }
                Some(toml::Value::Float(_)) | None => toml::Value::Float(value),
                Some(other) => {
                    return Err(err(format!(
                        "is not a number (it holds {}): only numeric fields can be set",
                        other.type_str()
                    )))
                }
            };
            table.insert(key.to_string(), new);
            break;
        }
        let entry = match index {
            // a missing intermediate table (e.g. `damping` not given) is
            // created: parsing then accepts or names the field
            None => table
                .entry(key.to_string())
                .or_insert_with(|| toml::Value::Table(Default::default())),
            Some(k) => {
                let arr = table
                    .get_mut(key)
                    .and_then(|v| v.as_array_mut())
                    .ok_or_else(|| err(format!("the model has no `[[{key}]]` entries")))?;
                let n = arr.len();
                arr.get_mut(k).ok_or_else(|| {
                    err(if n == 0 {
                        format!("the model has no `[[{key}]]` entries")
                    } else {
                        format!("index {k} is out of range: the model has {n} `[[{key}]]`")
                    })
                })?
            }
        };
        if i == last {
            // an element of a numeric array (e.g. `contact[0].offset[1]`)
            if let toml::Value::Float(x) = entry {
                *x = value;
                break;
            }
            return Err(err("ends at a table or array entry, not at a number".into()));
        }
        here = entry;
    }
    // one line: toml's messages carry a trailing "in `table`" line
    let parse = |doc: toml::Value| {
        Model::deserialize(doc).map_err(|e| {
            e.to_string()
                .split_whitespace()
                .collect::<Vec<_>>()
                .join(" ")
        })
    };
    let m = match parse(doc.clone()) {
        Ok(m) => m,
        // an absent optional integer field was inserted as a float
        Err(first) if value.fract() == 0.0 && value.abs() <= 9.0e15 => {
            let mut d = doc;
            replace_leaf(&mut d, &segs, toml::Value::Integer(value as i64));
            parse(d).map_err(|_| err(first))?
        }
        Err(e) => return Err(err(e)),
    };
    m.validate()?;
    Ok(m)
}

/// Put `v` at the (existing) leaf of `segs` in `doc`.
fn replace_leaf(doc: &mut toml::Value, segs: &[(&str, Option<usize>)], v: toml::Value) {
    let mut here = doc;
    for (i, &(key, index)) in segs.iter().enumerate() {
        let Some(next) = here.get_mut(key) else {
            return;
        };
        here = match index {
            Some(k) => match next.get_mut(k) {
                Some(x) => x,
                None => return,
            },
            None => next,
        };
        if i == segs.len() - 1 {
            *here = v;
            return;
        }
    }
}

/// The number at `path` (None when absent or not a number).
pub fn get_number(model: &Model, path: &str) -> Option<f64> {
    let segs = segments(path).ok()?;
    let doc = toml::Value::try_from(model).ok()?;
    let mut here = &doc;
    for (key, index) in segs {
        here = here.get(key)?;
        if let Some(k) = index {
            here = here.get(k)?;
        }
    }
    match here {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model() -> Model {
        Model::from_toml_str(
            "[[material]]\nname='s'\ndensity=7800.0\nyoungs_modulus=2e11\npoisson_ratio=0.3\n\
             [[rotor]]\nmaterial='s'\n[[rotor.section]]\nlength=0.5\nouter_diameter=0.02\nn_elements=4\n\
             [[bearing]]\nnode=1\nkyy=1e7\nkzz=1e7\n[[bearing]]\nnode=5\nkyy=1e7\nkzz=1e7\n\
             [[unbalance]]\nnode=3\nmagnitude=1e-4\n[speed]\nrpm=3000.0\n",
            "<test>",
        )
        .unwrap()
    }

    #[test]
    fn sets_floats_integers_and_absent_optional_fields() {
        let m = model();
        let a = set_number(&m, "speed.rpm", 4500.0).unwrap();
        assert_eq!(a.speed.as_ref().unwrap().rpm, Some(4500.0));
        assert_eq!(get_number(&a, "speed.rpm"), Some(4500.0));
        let b = set_number(&m, "unbalance[0].magnitude", 2.5e-4).unwrap();
        assert_eq!(b.unbalances[0].magnitude, 2.5e-4);
        let c = set_number(&m, "rotor[0].section[0].n_elements", 6.0).unwrap();
        assert_eq!(c.rotors[0].sections[0].n_elements, 6);
        // everything else unchanged
        let mut back = c.clone();
        back.rotors[0].sections[0].n_elements = 4;
        assert_eq!(back, m);
        // an absent optional field of a present table
        let d = set_number(&m, "unbalance[0].phase_deg", 90.0).unwrap();
        assert_eq!(d.unbalances[0].phase_deg, 90.0);
    }

    #[test]
    fn errors_name_the_path_and_the_reason() {
        let m = model();
        let e = |p: &str, v: f64| set_number(&m, p, v).unwrap_err();
        let x = e("unbalance[3].magnitude", 1.0);
        assert_eq!(x.field, "unbalance[3].magnitude");
        assert!(x.reason.contains("out of range"), "{}", x.reason);
        assert!(e("speed.rmp", 1.0).reason.contains("unknown field"));
        assert!(e("rotor[0].material", 1.0).reason.contains("not a number"));
        assert!(e("rotor[0].section[0].n_elements", 2.5)
            .reason
            .contains("integer"));
        assert!(e("contact[0].clearance", 1e-3)
            .reason
            .contains("no `[[contact]]`"));
        assert!(e("speed", 1.0).reason.contains("not a number"));
        assert!(e("bearing[0]", 1.0).reason.contains("not at a number"));
        assert!(e("speed..rpm", 1.0).reason.contains("not a field name"));
        assert!(e("unbalance[x].magnitude", 1.0)
            .reason
            .contains("not an index"));
        // the model's own validation: a negative mass eccentricity product
        let v = e("unbalance[0].magnitude", -1.0);
        assert_eq!(v.field, "unbalance[0].magnitude");
    }
}
