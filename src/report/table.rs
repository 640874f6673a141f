//! Table 2, one row per walk, as text or as the documented JSON.

use crate::metrics::{WalkMetrics, PAPER_TABLE_2};

/// The plant's own measures, a row per walk, under the model's Table 2.
pub fn plant_table(walks: &[crate::run::PlantWalk]) -> String {
    let names: Vec<String> = walks
        .iter()
        .map(|w| {
            if w.fell {
                format!("{} FELL", w.gait)
            } else {
                w.gait.clone()
            }
        })
        .collect();
    // Wide enough for the longest name (a sweep's variants are long).
    let width = names.iter().map(|n| n.chars().count()).fold(22, usize::max);
    let mut s = format!(
        "{:<width$} {:>9} {:>8} {:>8} {:>10} {:>9} {:>13}\n",
        "plant", "mean mm", "RMS mm", "max mm", "margin mm", "distance", "max tilt deg"
    );
    for (w, name) in walks.iter().zip(&names) {
        s.push_str(&format!(
            "{name:<width$} {:>9.2} {:>8.2} {:>8.2} {:>10.1} {:>9.1} {:>13.2}\n",
            w.mean_error_mm,
            w.rms_error_mm,
            w.max_error_mm,
            w.min_stability_margin_mm,
            w.distance_mm,
            w.max_tilt_deg
        ));
    }
    s
}

/// The paper's row for a gait name, if it is one of Table 2's.
pub fn paper_row(gait: &str) -> Option<(f64, f64, f64, f64, f64)> {
    PAPER_TABLE_2
        .iter()
        .find(|r| r.0 == gait)
        .map(|r| (r.1, r.2, r.3, r.4, r.5))
}

/// Table 2's layout, plus distance, duration, stability margin and turn; with
/// `paper`, the paper's measured row under each of its three gaits.
pub fn table(walks: &[WalkMetrics], paper: bool) -> String {
    let names: Vec<String> = walks.iter().map(WalkMetrics::label).collect();
    // Wide enough for the longest name (a sweep's variants are long).
    let width = names.iter().map(|n| n.chars().count()).fold(22, usize::max);
    let mut out = format!(
        "{:<width$} {:>9} {:>8} {:>11} {:>8} {:>15} {:>10} {:>8} {:>10} {:>9}\n",
        "walk",
        "mean mm",
        "RMS mm",
        "area mm·s",
        "max mm",
        "velocity mm/s",
        "distance",
        "T s",
        "margin mm",
        "turn deg"
    );
    for (w, name) in walks.iter().zip(&names) {
        out += &format!(
            "{:<width$} {:>9.2} {:>8.2} {:>11.1} {:>8.2} {:>7.2} ({:>5.2}) {:>10.1} {:>8.1} {:>10.1} {:>9.1}\n",
            name,
            w.mean_error_mm,
            w.rms_error_mm,
            w.area_mm_s,
            w.max_error_mm,
            w.velocity_mm_s,
            w.nominal_velocity_mm_s,
            w.distance_mm,
            w.duration_s,
            w.min_stability_margin_mm,
            w.turn_deg
        );
        if paper {
            if let Some((mean, rms, area, max, v)) = paper_row(&w.gait) {
                out += &format!(
                    "{:<width$} {:>9.2} {:>8.2} {:>11.1} {:>8.2} {:>7.2}\n",
                    "  paper (real robot)", mean, rms, area, max, v
                );
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    // Issue 10, bug 11: the table had no turn column though `walk … deg` exists.
    #[test]
    fn the_table_ends_with_the_turn_in_degrees() {
        let mut w = WalkMetrics::stored_before_contacts_were_counted();
        w.turn_deg = -32.46;
        let t = table(&[w], false);
        let lines: Vec<&str> = t.lines().collect();
        assert!(lines[0].ends_with("margin mm  turn deg"), "{t}");
        assert!(lines[1].ends_with("      50.0     -32.5"), "{t}");
        assert_eq!(lines[0].len(), lines[1].len() + "·".len() - 1, "{t}");
    }
}
