//! An overlay merged into the robot file the import makes, and which of
//! the errors in what they make together are the overlay's.

/// `base` with `overlay`'s tables merged in, key by key. An array is
/// replaced whole (the servo map), but `[[legs]]` entries that each have a
/// `number` merge into the leg of that number.
pub fn merge(base: &mut toml::Value, overlay: &toml::Value) {
    match (base, overlay) {
        (toml::Value::Table(b), toml::Value::Table(o)) => {
            for (k, v) in o {
                match b.get_mut(k) {
                    Some(existing) if existing.is_table() && v.is_table() => merge(existing, v),
                    // [[legs]] entries with a `number` merge into that leg's.
                    Some(toml::Value::Array(legs)) if k == "legs" && numbered(v) => {
                        for entry in v.as_array().into_iter().flatten() {
                            let n = entry.get("number");
                            match legs.iter_mut().find(|l| l.get("number") == n) {
                                Some(leg) => merge(leg, entry),
                                None => legs.push(entry.clone()),
                            }
                        }
                    }
                    _ => {
                        b.insert(k.clone(), v.clone());
                    }
                }
            }
        }
        (b, o) => *b = o.clone(),
    }
}

/// Whether the error at `field` of the robot file that `merge` made of
/// `import` and `overlay` (`merged`) is the overlay's: a value the overlay
/// gives, or a field inside a table or array that is the overlay's alone
/// (one the import has not, or an array it replaced whole). Then the field
/// as the overlay has it (its own `[[legs]]` entry's index), else `None`.
pub fn overlay_field(
    import: &toml::Value,
    overlay: &toml::Value,
    merged: &toml::Value,
    field: &str,
) -> Option<String> {
    if field.is_empty() {
        return None;
    }
    let mut out: Vec<String> = Vec::new();
    let (mut o, mut i, mut m) = (Some(overlay), Some(import), Some(merged));
    // The node reached is the overlay's alone: everything under it is too.
    let mut owned = false;
    let parts: Vec<&str> = field.split('.').collect();
    for (k, part) in parts.iter().enumerate() {
        let (name, index) = match part.split_once('[') {
            Some((n, rest)) => (n, rest.trim_end_matches(']').parse::<usize>().ok()),
            None => (*part, None),
        };
        let Some(ov) = o.and_then(|o| o.get(name)) else {
            // A field the overlay's own table lacks (one serde misses).
            if owned {
                out.extend(parts[k..].iter().map(|p| p.to_string()));
                return Some(out.join("."));
            }
            return None;
        };
        let iv = i.and_then(|i| i.get(name));
        let mv = m.and_then(|m| m.get(name));
        let merges = k == 0 && name == "legs" && numbered(ov) && iv.is_some_and(|v| v.is_array());
        owned |= iv.is_none() || !(ov.is_table() || merges);
        match index {
            Some(n) if merges => {
                // legs[n] of the merged file: the overlay's entry of its number.
                let entry = mv.and_then(|v| v.get(n));
                let number = entry.and_then(|e| e.get("number"));
                let ours = ov
                    .as_array()?
                    .iter()
                    .position(|e| e.get("number") == number)?;
                out.push(format!("{name}[{ours}]"));
                o = ov.get(ours);
                let theirs = iv
                    .and_then(|v| v.as_array())
                    .and_then(|a| a.iter().find(|e| e.get("number") == number));
                owned |= theirs.is_none();
                i = theirs;
                m = entry;
            }
            Some(n) => {
                out.push(format!("{name}[{n}]"));
                o = ov.get(n);
                i = None;
                m = mv.and_then(|v| v.get(n));
            }
            None => {
                out.push(name.to_string());
                o = Some(ov);
                i = iv;
                m = mv;
            }
        }
        if o.is_none() {
            return owned.then(|| out.join("."));
        }
    }
    owned.then(|| out.join("."))
}

/// An array of tables that each have a `number`.
fn numbered(v: &toml::Value) -> bool {
    v.as_array().is_some_and(|a| {
        a.iter()
            .all(|e| e.get("number").is_some_and(toml::Value::is_integer))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `overlay_field` on the import's `[stance]` and two legs, merged
    /// with `overlay`.
    fn blamed(overlay: &str, field: &str) -> Option<String> {
        let import: toml::Value = "[stance]\ntrunk_height_m = 0.09\nfoot_reach_m = 0.1\n\n\
             [[legs]]\nnumber = 1\nyaw_deg = 0.0\n\n[[legs]]\nnumber = 2\nyaw_deg = 0.0\n"
            .parse()
            .unwrap();
        let overlay: toml::Value = overlay.parse().unwrap();
        let mut merged = import.clone();
        merge(&mut merged, &overlay);
        overlay_field(&import, &overlay, &merged, field)
    }

    #[test]
    fn an_error_is_the_overlays_where_it_gives_the_field_or_its_table_alone() {
        // A value it gives, and a key of its own in a table it merges into.
        let stance = "[stance]\ntrunk_height_m = -1.0\nbogus = 1\n";
        assert_eq!(
            blamed(stance, "stance.trunk_height_m").as_deref(),
            Some("stance.trunk_height_m")
        );
        assert_eq!(
            blamed(stance, "stance.bogus").as_deref(),
            Some("stance.bogus")
        );
        // The table it merges into, and a field it does not give: the import's.
        assert_eq!(blamed(stance, "stance"), None);
        assert_eq!(blamed(stance, "stance.foot_reach_m"), None);
        // A numbered [[legs]] entry is the leg of its number: merged legs[1]
        // is the overlay's legs[0].
        let leg = "[[legs]]\nnumber = 2\ntibia = { mass_kg = 0.2 }\n";
        assert_eq!(
            blamed(leg, "legs[1].tibia.width_m").as_deref(),
            Some("legs[0].tibia.width_m")
        );
        assert_eq!(blamed(leg, "legs[0].yaw_deg"), None);
        assert_eq!(blamed(leg, "legs[1]"), None);
        // Legs without numbers replace the import's whole: all the overlay's.
        let whole = "[[legs]]\nyaw_deg = 0.0\n";
        assert_eq!(
            blamed(whole, "legs[0].number").as_deref(),
            Some("legs[0].number")
        );
        assert_eq!(blamed(whole, ""), None);
    }
}
