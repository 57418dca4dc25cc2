//! Overrides of a case from the command line (`--set KEY=VALUE`) and the list of keys
//! they can name, with suggestions for a key that does not exist.

use super::*;

impl Case {
    /// Apply one `KEY=VALUE` override, `KEY` a dotted field path (`particle.velocity_m_s`).
    ///
    /// The case is turned into a JSON value, the field is replaced, and the result is read
    /// back into a case, so that every field can be set. A value is read as the type of the
    /// field it replaces (number, text, true/false); enum variants are written by name
    /// (`mesh.symmetry=full`), and the fields of an enum variant are reached through it
    /// (`target.gap_um`).
    pub fn set(&mut self, assignment: &str) -> Result<(), CaseError> {
        let bad = |message: String| CaseError::BadOverride {
            assignment: assignment.into(),
            message,
        };
        let (key, raw) = assignment
            .split_once('=')
            .ok_or_else(|| bad("expected KEY=VALUE".into()))?;
        let (key, raw) = (key.trim(), raw.trim());
        let mut root = serde_json::to_value(&*self).map_err(|e| bad(e.to_string()))?;
        let unknown = || CaseError::UnknownKey {
            key: key.into(),
            suggestions: suggestions(&serde_json::to_value(&*self).unwrap_or_default(), key),
        };
        let mut node = &mut root;
        for part in key.split('.') {
            // Step through an externally tagged enum variant (`{"RigidWall": {..}}`) transparently.
            let through_variant = matches!(&*node, serde_json::Value::Object(map)
                if !map.contains_key(part) && map.len() == 1 && map.keys().all(|k| k.starts_with(|c: char| c.is_ascii_uppercase())));
            if through_variant {
                let here = node;
                node = here
                    .as_object_mut()
                    .and_then(|m| m.values_mut().next())
                    .ok_or_else(unknown)?;
            }
            let here = node;
            node = here
                .as_object_mut()
                .and_then(|m| m.get_mut(part))
                .ok_or_else(unknown)?;
        }
        let value = match node {
            serde_json::Value::String(_) => serde_json::Value::String(raw.trim_matches('"').into()),
            serde_json::Value::Number(_) | serde_json::Value::Bool(_) | serde_json::Value::Null => {
                serde_json::from_str(raw)
                    .map_err(|_| bad(format!("'{raw}' is not a valid value for {key}")))?
            }
            _ => {
                serde_json::from_str(raw).unwrap_or_else(|_| serde_json::Value::String(raw.into()))
            }
        };
        *node = value;
        *self = serde_json::from_value(root).map_err(|e| bad(e.to_string()))?;
        Ok(())
    }

    /// Every settable key of the case (dotted paths to leaves).
    pub fn keys(&self) -> Vec<String> {
        let mut out = BTreeSet::new();
        leaves(
            &serde_json::to_value(self).unwrap_or_default(),
            String::new(),
            &mut out,
        );
        out.into_iter().collect()
    }
}

fn leaves(v: &serde_json::Value, prefix: String, out: &mut BTreeSet<String>) {
    match v {
        serde_json::Value::Object(map) => {
            let variant = map.len() == 1
                && map
                    .keys()
                    .all(|k| k.starts_with(|c: char| c.is_ascii_uppercase()));
            for (k, child) in map {
                let path = if variant {
                    prefix.clone()
                } else if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                leaves(child, path, out);
            }
        }
        _ => {
            out.insert(prefix);
        }
    }
}

/// Up to five valid keys nearest (Levenshtein) to `key`.
fn suggestions(root: &serde_json::Value, key: &str) -> String {
    let mut all = BTreeSet::new();
    leaves(root, String::new(), &mut all);
    let mut scored: Vec<(usize, String)> =
        all.into_iter().map(|k| (levenshtein(&k, key), k)).collect();
    scored.sort();
    scored
        .into_iter()
        .take(5)
        .map(|(_, k)| k)
        .collect::<Vec<_>>()
        .join(", ")
}

fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}
