//! The paper's performance measures (§2.3, eq. 17–18) and Table 2's columns,
//! accumulated every control period over a walk's time T, plus distance,
//! velocity, stability margin, energy and cost of transport.

use serde::{Deserialize, Serialize};

/// Running sums over one walk; no allocation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Accumulator {
    /// ∫ d_euc dt, m·s (eq. 18).
    area: f64,
    /// ∫ d_euc² dt, m²·s.
    square: f64,
    max: f64,
    time: f64,
    min_margin: f64,
}

impl Default for Accumulator {
    fn default() -> Self {
        Accumulator {
            area: 0.0,
            square: 0.0,
            max: 0.0,
            time: 0.0,
            min_margin: f64::INFINITY,
        }
    }
}

impl Accumulator {
    /// One control period of length `dt` with error `d_euc` (m) and static
    /// stability margin `margin` (m).
    pub fn sample(&mut self, d_euc: f64, margin: f64, dt: f64) {
        self.area += d_euc * dt;
        self.square += d_euc * d_euc * dt;
        self.max = self.max.max(d_euc);
        self.time += dt;
        self.min_margin = self.min_margin.min(margin);
    }

    /// Mean = e / T, mm.
    pub fn mean_mm(&self) -> f64 {
        if self.time > 0.0 {
            self.area / self.time * 1e3
        } else {
            0.0
        }
    }

    pub fn rms_mm(&self) -> f64 {
        if self.time > 0.0 {
            (self.square / self.time).sqrt() * 1e3
        } else {
            0.0
        }
    }

    /// e = ∫ d_euc dt, mm·s.
    pub fn area_mm_s(&self) -> f64 {
        self.area * 1e3
    }

    pub fn max_mm(&self) -> f64 {
        self.max * 1e3
    }

    pub fn min_margin_mm(&self) -> f64 {
        if self.min_margin.is_finite() {
            self.min_margin * 1e3
        } else {
            0.0
        }
    }
}

/// One row of Table 2, for one walk: what `gait run --json` prints per walk.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WalkMetrics {
    pub gait: String,
    /// The file the gait is defined in.
    pub file: String,
    pub cycles: u32,
    /// T: first phase start to last phase end, s.
    pub duration_s: f64,
    /// Trunk displacement along the heading, from the walk's start to the end
    /// of the settle hold after it, mm.
    pub distance_mm: f64,
    /// distance / T, mm/s.
    pub velocity_mm_s: f64,
    /// stride / cycle time, mm/s.
    pub nominal_velocity_mm_s: f64,
    pub mean_error_mm: f64,
    pub rms_error_mm: f64,
    pub area_mm_s: f64,
    pub max_error_mm: f64,
    /// Smallest static stability margin of the CoG over T (negative: outside).
    pub min_stability_margin_mm: f64,
    /// Trunk rotation about the vertical over the walk and its settle hold,
    /// counter-clockwise, degrees.
    pub turn_deg: f64,
    /// Σ∫|τ·ω| dt over the 18 joints during T, J.
    pub energy_j: f64,
    /// energy / (m g distance); 0 when the distance is not positive.
    /// Positive mechanical work of the joints over T, J.
    #[serde(default)]
    pub positive_work_j: f64,
    /// What the supply gave the servos over T, J: Σ∫max(I²R + τ·ω, 0) dt.
    #[serde(default)]
    pub electrical_energy_j: f64,
    /// Electrical energy over m·g·distance.
    pub cost_of_transport: f64,
    /// Control periods in which some leg's target was out of reach (clamped).
    pub clamped_periods: u32,
    /// Feet that lifted or touched down over the walk and its settle hold
    /// (debounced contacts, counted period by period).
    #[serde(default)]
    pub contact_changes: u32,
    /// Legs the program lifted: each explains two contact changes.
    #[serde(default)]
    pub swings: u32,
    /// Foot slip: the farthest a foot moved (horizontally) from where it
    /// landed while it stood on the ground, over the walk, mm.
    #[serde(default)]
    pub max_foot_slip_mm: f64,
    /// Each landing's horizontal distance from the foothold its swing
    /// planned: the largest and the mean over the walk's landings, mm.
    #[serde(default)]
    pub max_landing_error_mm: f64,
    #[serde(default)]
    pub mean_landing_error_mm: f64,
    /// The stance's drift: at the end of the settle hold, the farthest a
    /// foot stands (horizontally, in the trunk's frame) from its stance
    /// foothold, mm.
    #[serde(default)]
    pub stance_drift_mm: f64,
    /// The largest change of one joint's target from one control period to
    /// the next over the walk and its settle hold, degrees.
    #[serde(default)]
    pub max_target_step_deg: f64,
    /// Control periods in which some joint's target moved further than the
    /// servo turns in a period at its no-load speed.
    #[serde(default)]
    pub fast_target_periods: u32,
    pub balance: bool,
    pub fell: bool,
    /// The run stopped before the walk's settle hold ended (Ctrl-C, a
    /// fault, a fall): `duration_s` is then the time walked, not the planned
    /// T, and the velocity is over that time.
    #[serde(default)]
    pub interrupted: bool,
    /// Cycles walked: `cycles` when the walk ran to its end, else the
    /// fraction of them walked.
    #[serde(default)]
    pub cycles_walked: f64,
    /// The walk's own settings, as after its amount (`heading 45 deg,
    /// stride 20 mm`); absent when it has none.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub with: String,
    /// The `repeat` blocks around the walk, outermost first: which time
    /// round each is, of how many (`[[2, 4]]`); absent outside any.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub repetition: Vec<[u32; 2]>,
}

/// The numeric metrics of a walk by their JSON names: what `--minimize` and
/// `--subject-to` take.
pub const NUMERIC: &[&str] = &[
    "cost_of_transport",
    "electrical_energy_j",
    "energy_j",
    "positive_work_j",
    "mean_error_mm",
    "rms_error_mm",
    "area_mm_s",
    "max_error_mm",
    "min_stability_margin_mm",
    "velocity_mm_s",
    "nominal_velocity_mm_s",
    "distance_mm",
    "turn_deg",
    "duration_s",
    "max_foot_slip_mm",
    "contact_changes",
    "clamped_periods",
    "max_landing_error_mm",
    "mean_landing_error_mm",
    "stance_drift_mm",
    "max_target_step_deg",
    "fast_target_periods",
];

impl WalkMetrics {
    /// A numeric metric by its JSON name ([`NUMERIC`]).
    pub fn number(&self, name: &str) -> Option<f64> {
        Some(match name {
            "cost_of_transport" => self.cost_of_transport,
            "electrical_energy_j" => self.electrical_energy_j,
            "energy_j" => self.energy_j,
            "positive_work_j" => self.positive_work_j,
            "mean_error_mm" => self.mean_error_mm,
            "rms_error_mm" => self.rms_error_mm,
            "area_mm_s" => self.area_mm_s,
            "max_error_mm" => self.max_error_mm,
            "min_stability_margin_mm" => self.min_stability_margin_mm,
            "velocity_mm_s" => self.velocity_mm_s,
            "nominal_velocity_mm_s" => self.nominal_velocity_mm_s,
            "distance_mm" => self.distance_mm,
            "turn_deg" => self.turn_deg,
            "duration_s" => self.duration_s,
            "max_foot_slip_mm" => self.max_foot_slip_mm,
            "contact_changes" => f64::from(self.contact_changes),
            "clamped_periods" => f64::from(self.clamped_periods),
            "max_landing_error_mm" => self.max_landing_error_mm,
            "mean_landing_error_mm" => self.mean_landing_error_mm,
            "stance_drift_mm" => self.stance_drift_mm,
            "max_target_step_deg" => self.max_target_step_deg,
            "fast_target_periods" => f64::from(self.fast_target_periods),
            _ => return None,
        })
    }
}

/// How many times more often a walk's debounced contacts may change than its
/// swings explain (a lift and a touchdown each) before the feet count as
/// chattering. Every shipped gait changes exactly twice per swing (1.00); the
/// AX-12's factory compliance, 1.10; a bounce at touchdown (two more changes)
/// on every other swing is 1.5. Past the balance gains' stable range the
/// tripod reaches 1.63 (kx = ky = 0.18, margin −108 mm) and 7.8 (kx 0.2,
/// ky 0.3, margin −303 mm): there the error and the margin are measured
/// against a support polygon that flickers, and say more about the contact
/// detection than about the balance.
pub const CHATTER_RATIO: f64 = 1.5;

impl WalkMetrics {
    /// The walk's name in a table: `tripod x5`, `tripod x2.37 of 300
    /// interrupted`, `tripod x5 FELL`; with its own settings and its
    /// repetitions, `tripod x5 heading 45 deg [2/4]`.
    pub fn label(&self) -> String {
        let fell = if self.fell { " FELL" } else { "" };
        let mut extra = String::new();
        if !self.with.is_empty() {
            extra += &format!(" {}", self.with);
        }
        if !self.repetition.is_empty() {
            let rounds: Vec<String> = self
                .repetition
                .iter()
                .map(|[i, n]| format!("{i}/{n}"))
                .collect();
            extra += &format!(" [{}]", rounds.join(" "));
        }
        if self.interrupted && !self.fell {
            format!(
                "{} x{:.2} of {}{extra} interrupted",
                self.gait, self.cycles_walked, self.cycles
            )
        } else {
            format!("{} x{}{extra}{fell}", self.gait, self.cycles)
        }
    }

    /// Whether the feet chattered (see [`CHATTER_RATIO`]).
    pub fn chattered(&self) -> bool {
        f64::from(self.contact_changes) > CHATTER_RATIO * 2.0 * f64::from(self.swings)
    }

    /// The warning for a walk whose feet chattered.
    pub fn chatter_warning(&self) -> Option<String> {
        self.chattered().then(|| {
            format!(
                "warning: the feet chattered in the walk of `{}`: their contacts changed {} times, where its {} \
                 swings explain {} (a lift and a touchdown each), so the error and the margin were measured \
                 against a flickering support polygon",
                self.gait,
                self.contact_changes,
                self.swings,
                2 * self.swings
            )
        })
    }
}

impl WalkMetrics {
    /// The warning for a walk whose joint targets moved faster than the
    /// servos turn.
    pub fn speed_warning(&self) -> Option<String> {
        (self.fast_target_periods > 0).then(|| {
            format!(
                "warning: in the walk of `{}`, joint targets moved faster than the servo turns (at its no-load \
                 speed) in {} control periods, by up to {:.1} deg in one period: the servos lag their targets there",
                self.gait, self.fast_target_periods, self.max_target_step_deg
            )
        })
    }
}

#[cfg(test)]
impl WalkMetrics {
    /// A tripod-like walk as an older `--json` stored it (no contact
    /// counts): 150 mm in 15 s, every error 1 mm, margin 50 mm.
    pub fn stored_before_contacts_were_counted() -> WalkMetrics {
        serde_json::from_str(
            r#"{"gait":"g","file":"f","cycles":5,"duration_s":15.0,"distance_mm":150.0,
                "velocity_mm_s":10.0,"nominal_velocity_mm_s":10.0,"mean_error_mm":1.0,
                "rms_error_mm":1.0,"area_mm_s":1.0,"max_error_mm":1.0,
                "min_stability_margin_mm":50.0,"turn_deg":0.0,"energy_j":1.0,
                "cost_of_transport":1.0,"clamped_periods":0,"balance":true,"fell":false}"#,
        )
        .expect("a walk as stored")
    }
}

/// Table 2 as the paper printed it (measured on the real robot).
pub const PAPER_TABLE_2: [(&str, f64, f64, f64, f64, f64); 3] = [
    ("tripod", 3.62, 4.98, 60.4, 12.62, 10.0),
    ("quadruped", 2.02, 2.90, 64.41, 8.38, 5.0),
    ("pentapod", 5.10, 7.01, 241.49, 19.92, 3.33),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chatter_is_more_than_three_contact_changes_per_swing_on_average() {
        let mut w = WalkMetrics::stored_before_contacts_were_counted();
        // A walk stored before contacts were counted: nothing to say.
        assert_eq!((w.contact_changes, w.swings), (0, 0));
        assert!(!w.chattered());
        w.swings = 30;
        w.contact_changes = 90;
        assert!(!w.chattered(), "1.5 × 2 per swing is still allowed");
        w.contact_changes = 91;
        let warning = w.chatter_warning().unwrap();
        assert!(
            warning.contains("changed 91 times, where its 30 swings explain 60"),
            "{warning}"
        );
    }

    #[test]
    fn constant_error_gives_equal_mean_rms_and_max() {
        let mut a = Accumulator::default();
        for _ in 0..100 {
            a.sample(0.004, 0.02, 0.01);
        }
        // T = 1 s, d = 4 mm: e = 4 mm·s, mean = RMS = max = 4 mm.
        assert!((a.area_mm_s() - 4.0).abs() < 1e-9);
        assert!((a.mean_mm() - 4.0).abs() < 1e-9);
        assert!((a.rms_mm() - 4.0).abs() < 1e-9);
        assert!((a.max_mm() - 4.0).abs() < 1e-12);
        assert!((a.min_margin_mm() - 20.0).abs() < 1e-12);
    }

    #[test]
    fn rms_weighs_large_errors_more_than_the_mean() {
        let mut a = Accumulator::default();
        a.sample(0.0, 0.0, 0.5);
        a.sample(0.002, 0.0, 0.5);
        // mean 1 mm, RMS sqrt(0.5 · 4) = 1.414 mm.
        assert!((a.mean_mm() - 1.0).abs() < 1e-9);
        assert!((a.rms_mm() - 2f64.sqrt()).abs() < 1e-9);
    }
}
