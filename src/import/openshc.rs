//! `gait import openshc`: OpenSHC's gaits (its `gait.yaml`) as a `.gait`
//! file. OpenSHC gives a gait as ratios: a step of `stance_phase +
//! swing_phase` units, each leg's swing starting `stance_phase / 2 −
//! offset_multiplier × phase_offset` units into it: a leg's offset moves
//! its step earlier (OpenSHC's readme, whose worked example of the wave
//! gait swings AR, CL, BL, AL, CR, BR; the ripple's comment agrees), and a `step_frequency` f such that
//! one swing lasts 1/f s. Its legs AR, BR, CR, CL, BL, AL (A front, C rear,
//! R right) are our legs 1 to 6.
//!
//! The step becomes phases in half-units: a phase starts wherever a leg
//! lifts or lands, lifting (`N`) the legs whose swing starts there and
//! putting down (`Nn`) those whose swing ends with it. The cycle starts
//! where a leg lifts and fewest swings are under way; a swing under way
//! there (the ripple always has one) crosses the cycle's end, put down
//! early in the next cycle, each swing whole.

use std::fmt::Write as _;

use yaml_rust2::{Yaml, YamlLoader};

/// OpenSHC's leg names, in our leg order (1 to 6).
pub const LEGS: [&str; 6] = ["AR", "BR", "CR", "CL", "BL", "AL"];

/// OpenSHC's default `step_frequency`, Hz (config/default.yaml).
pub const DEFAULT_STEP_FREQUENCY: f64 = 1.0;

/// One of OpenSHC's gaits, as its file gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct ShcGait {
    /// Its key in the file, e.g. `tripod_gait`.
    pub key: String,
    pub stance: u32,
    pub swing: u32,
    pub offset: u32,
    /// Per leg 1 to 6 (AR, BR, CR, CL, BL, AL).
    pub multiplier: [u32; 6],
}

/// The gaits of an OpenSHC gait file (`syropod: gait_parameters: NAME:
/// {stance_phase, swing_phase, phase_offset, offset_multiplier}`); an error
/// names the field.
pub fn parse(text: &str) -> Result<Vec<ShcGait>, String> {
    let docs = YamlLoader::load_from_str(text).map_err(|e| format!("not YAML: {e}"))?;
    let doc = docs.first().ok_or("empty: no YAML document")?;
    let params = &doc["syropod"]["gait_parameters"];
    let Yaml::Hash(gaits) = params else {
        return Err("field `syropod.gait_parameters`: missing, or not a map of gaits".into());
    };
    let mut out = Vec::new();
    for (key, g) in gaits {
        let key = key
            .as_str()
            .ok_or("field `syropod.gait_parameters`: a gait's name is not text")?
            .to_string();
        let at = |f: &str| format!("syropod.gait_parameters.{key}.{f}");
        let whole = |y: &Yaml, f: &str| -> Result<u32, String> {
            match y {
                Yaml::Integer(i) if (0..=1_000_000).contains(i) => Ok(*i as u32),
                Yaml::BadValue => Err(format!("field `{}`: missing", at(f))),
                other => Err(format!(
                    "field `{}`: {} is not a whole number from 0 to 1000000",
                    at(f),
                    shown(other)
                )),
            }
        };
        let stance = whole(&g["stance_phase"], "stance_phase")?;
        let swing = whole(&g["swing_phase"], "swing_phase")?;
        let offset = whole(&g["phase_offset"], "phase_offset")?;
        if swing == 0 {
            return Err(format!(
                "field `{}`: 0: a leg must swing",
                at("swing_phase")
            ));
        }
        if stance == 0 {
            return Err(format!(
                "field `{}`: 0: a leg must stand",
                at("stance_phase")
            ));
        }
        let m = &g["offset_multiplier"];
        if !matches!(m, Yaml::Hash(_)) {
            return Err(format!(
                "field `{}`: missing, or not a map of legs ({})",
                at("offset_multiplier"),
                LEGS.join(", ")
            ));
        }
        if let Yaml::Hash(h) = m {
            if let Some(extra) = h
                .keys()
                .filter_map(Yaml::as_str)
                .find(|k| !LEGS.contains(k))
            {
                return Err(format!(
                    "field `{}`: `{extra}` is not a leg of a hexapod ({})",
                    at("offset_multiplier"),
                    LEGS.join(", ")
                ));
            }
        }
        let mut multiplier = [0; 6];
        for (slot, leg) in multiplier.iter_mut().zip(LEGS) {
            *slot = whole(&m[leg], &format!("offset_multiplier.{leg}"))?;
        }
        out.push(ShcGait {
            key,
            stance,
            swing,
            offset,
            multiplier,
        });
    }
    if out.is_empty() {
        return Err("field `syropod.gait_parameters`: no gaits".into());
    }
    Ok(out)
}

fn shown(y: &Yaml) -> String {
    match y {
        Yaml::Real(r) => r.clone(),
        Yaml::Integer(i) => i.to_string(),
        Yaml::String(s) => format!("\"{s}\""),
        Yaml::Boolean(b) => b.to_string(),
        _ => "this value".into(),
    }
}

/// One phase: the legs (1 to 6) that lift and that are put down, and its
/// length in half-units.
#[derive(Debug, Clone, PartialEq)]
pub struct Slot {
    pub lift: Vec<u8>,
    pub place: Vec<u8>,
    pub halves: u32,
}

/// The cycle: its phases, and the legs whose swing crosses its end.
#[derive(Debug, Clone, PartialEq)]
pub struct Cycle {
    pub phases: Vec<Slot>,
    pub carried: Vec<u8>,
}

/// The gait's step as phases (see the module's documentation).
pub fn cycle(g: &ShcGait) -> Cycle {
    // Half-units, so that stance / 2 is whole and the shortest swing is two
    // (a lift and a landing).
    let n = 2 * (g.stance + g.swing);
    let w = 2 * g.swing;
    let start: Vec<u32> = g
        .multiplier
        .iter()
        .map(|&m| {
            let (n64, m64, o64) = (u64::from(n), u64::from(m), u64::from(g.offset));
            let back = (2 * (m64 % n64) * (o64 % n64)) % n64;
            ((u64::from(g.stance) + n64 - back) % n64) as u32
        })
        .collect();
    // Swings under way at boundary r (started before it, not ended).
    let crossing = |r: u32| -> Vec<usize> {
        (0..6)
            .filter(|&i| {
                let into = (r + n - start[i]) % n;
                into > 0 && into < w
            })
            .collect()
    };
    // A boundary where a leg lifts, with the fewest swings under way (the
    // earliest of those).
    let r = start
        .iter()
        .copied()
        .min_by_key(|&s| (crossing(s).len(), s))
        .unwrap_or(0);
    let mut lift_at = vec![Vec::new(); n as usize];
    let mut place_at = vec![Vec::new(); n as usize];
    for (i, &s) in start.iter().enumerate() {
        let a = (s + n - r) % n;
        lift_at[a as usize].push(i as u8 + 1);
        // The last half-unit of the swing, in the next cycle if it crosses.
        place_at[((a + w - 1) % n) as usize].push(i as u8 + 1);
    }
    let mut phases: Vec<Slot> = Vec::new();
    for t in 0..n as usize {
        if lift_at[t].is_empty() && place_at[t].is_empty() {
            if let Some(last) = phases.last_mut() {
                last.halves += 1;
            }
            continue;
        }
        phases.push(Slot {
            lift: lift_at[t].clone(),
            place: place_at[t].clone(),
            halves: 1,
        });
    }
    let carried = crossing(r).iter().map(|&i| i as u8 + 1).collect();
    Cycle { phases, carried }
}

/// The gait's name in gaitscript: the key without OpenSHC's `_gait`.
pub fn name_of(key: &str) -> String {
    let base = key.strip_suffix("_gait").unwrap_or(key);
    let mut name: String = base
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if name.is_empty() || name.starts_with(|c: char| c.is_ascii_digit()) {
        name.insert(0, 'g');
    }
    name
}

/// What the import is asked for.
#[derive(Debug, Clone)]
pub struct ImportOptions {
    /// OpenSHC's `step_frequency`, Hz: a swing lasts 1 / f s.
    pub step_frequency: f64,
    /// The stride written into each gait, m.
    pub stride: f64,
    /// OpenSHC's `swing_height`, the clearance written, m.
    pub clearance: f64,
    pub cycles: u32,
}

/// The `.gait` text for `gaits` from `source` (named in its header).
pub fn gait_file(source: &str, gaits: &[ShcGait], o: &ImportOptions) -> String {
    let mut s = format!(
        "# Imported by `gait import openshc` from {source}.\n\
         # OpenSHC's legs AR, BR, CR, CL, BL, AL are legs 1-6; a step of stance_phase +\n\
         # swing_phase units, leg i's swing starting stance_phase / 2 - offset_multiplier[i]\n\
         # x phase_offset units into it (mod the step); step_frequency {} Hz: a swing lasts {} s.\n",
        o.step_frequency,
        trim(1.0 / o.step_frequency)
    );
    for g in gaits {
        let name = name_of(&g.key);
        let c = cycle(g);
        // A half-unit: half of a unit of 1 / (f · swing_phase) s.
        let half = 1.0 / (o.step_frequency * f64::from(g.swing)) / 2.0;
        let m: Vec<String> = LEGS
            .iter()
            .zip(g.multiplier)
            .map(|(l, m)| format!("{l} {m}"))
            .collect();
        let _ = write!(
            s,
            "\n# {}: stance_phase {}, swing_phase {}, phase_offset {}; offset_multiplier {}.\n\
             # Cycle {} s, so {} mm a cycle is {} mm/s.\n",
            g.key,
            g.stance,
            g.swing,
            g.phase_offset_text(),
            m.join(", "),
            trim(half * f64::from(2 * (g.stance + g.swing))),
            trim(o.stride * 1e3),
            trim(o.stride * 1e3 / (half * f64::from(2 * (g.stance + g.swing))))
        );
        for &leg in &c.carried {
            let _ = writeln!(
                s,
                "# Leg {leg} ({})'s swing crosses the end of the cycle: lifted late in it, put down \
                 early in the next.",
                LEGS[usize::from(leg) - 1]
            );
        }
        let _ = writeln!(s, "gait {name} {{");
        let _ = writeln!(s, "    stride     {} mm", trim(o.stride * 1e3));
        let _ = writeln!(s, "    heading    90 deg");
        let _ = writeln!(s, "    clearance  {} mm", trim(o.clearance * 1e3));
        let _ = writeln!(s);
        for p in &c.phases {
            let mut legs: Vec<(u8, bool)> = p
                .lift
                .iter()
                .map(|&l| (l, false))
                .chain(p.place.iter().map(|&l| (l, true)))
                .collect();
            legs.sort();
            let list: Vec<String> = legs
                .iter()
                .map(|&(l, n)| if n { format!("{l}n") } else { l.to_string() })
                .collect();
            let _ = writeln!(
                s,
                "    phase {:<16} for {} s",
                list.join("-"),
                trim(half * f64::from(p.halves))
            );
        }
        let _ = writeln!(s, "}}");
    }
    s += "\n";
    for g in gaits {
        let _ = writeln!(s, "walk {} {} cycles", name_of(&g.key), o.cycles);
    }
    s
}

impl ShcGait {
    fn phase_offset_text(&self) -> String {
        self.offset.to_string()
    }
}

/// A number without trailing zeros: 0.5, 2, 0.125.
fn trim(v: f64) -> String {
    let s = format!("{:.6}", v);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    const TRIPOD: &str = "syropod:\n  gait_parameters:\n    tripod_gait:\n      stance_phase: 2\n      swing_phase: 2\n      phase_offset: 2\n      offset_multiplier: {AR: 0, BR: 1, CR: 0, CL: 1, BL: 0, AL: 1}\n";

    #[test]
    fn the_tripod_is_two_groups_each_swinging_half_the_step() {
        let g = &parse(TRIPOD).unwrap()[0];
        assert_eq!((g.stance, g.swing, g.offset), (2, 2, 2));
        let c = cycle(g);
        assert!(c.carried.is_empty());
        // AR, CR, BL (1, 3, 5) lift together, land as AL, BR, CL (6, 2, 4) lift.
        let legs: Vec<(Vec<u8>, Vec<u8>, u32)> = c
            .phases
            .iter()
            .map(|p| (p.lift.clone(), p.place.clone(), p.halves))
            .collect();
        assert_eq!(
            legs,
            vec![
                (vec![1, 3, 5], vec![], 3),
                (vec![], vec![1, 3, 5], 1),
                (vec![2, 4, 6], vec![], 3),
                (vec![], vec![2, 4, 6], 1),
            ]
        );
    }

    /// OpenSHC's readme: the wave gait's offsets "give a swing order of AR,
    /// CL, BL, AL, CR, BR", legs 1, 4, 5, 6, 3, 2.
    #[test]
    fn the_wave_swings_in_the_readmes_order() {
        let wave = "syropod:\n  gait_parameters:\n    wave_gait:\n      stance_phase: 10\n      swing_phase: 2\n      phase_offset: 2\n      offset_multiplier: {AR: 2, BR: 3, CR: 4, CL: 1, BL: 0, AL: 5}\n";
        let c = cycle(&parse(wave).unwrap()[0]);
        let order: Vec<u8> = c.phases.iter().flat_map(|p| p.lift.clone()).collect();
        assert_eq!(order, vec![1, 4, 5, 6, 3, 2]);
    }

    #[test]
    fn bad_files_name_the_field() {
        let e = |t: &str| parse(t).unwrap_err();
        assert!(e("a: [").starts_with("not YAML"), "{}", e("a: ["));
        assert!(e("x: 1").contains("`syropod.gait_parameters`: missing"));
        let no_swing = TRIPOD.replace("      swing_phase: 2\n", "");
        assert!(e(&no_swing).contains("`syropod.gait_parameters.tripod_gait.swing_phase`: missing"));
        let half = TRIPOD.replace("stance_phase: 2", "stance_phase: 2.5");
        assert!(
            e(&half).contains("2.5 is not a whole number"),
            "{}",
            e(&half)
        );
        let leg = TRIPOD.replace("AL: 1", "DL: 1");
        assert!(
            e(&leg).contains("`DL` is not a leg of a hexapod"),
            "{}",
            e(&leg)
        );
        let stand = TRIPOD.replace("stance_phase: 2", "stance_phase: 0");
        assert!(e(&stand).contains("a leg must stand"));
        let zero = TRIPOD.replace("swing_phase: 2", "swing_phase: 0");
        assert!(e(&zero).contains("a leg must swing"));
    }
}
