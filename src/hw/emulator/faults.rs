//! The faults `gait emulate --fault` injects: what, on which servo, from when.

/// What can be made to go wrong, and from when.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fault {
    pub kind: FaultKind,
    /// The servo it affects (`None`: every servo; unused for `disappear`).
    pub id: Option<u8>,
    /// Seconds after the first packet.
    pub after_s: f64,
    /// How late a `delay` answers, in milliseconds.
    pub delay_ms: u64,
}

/// A `delay` fault's lateness unless `ms=` says otherwise: past the client's
/// default timeout and all its retries (3 × 30 ms).
pub const DEFAULT_DELAY_MS: u64 = 200;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaultKind {
    /// Never answer.
    Drop,
    /// Answer with a wrong checksum.
    Corrupt,
    /// Answer with the last data byte missing (and a checksum to match).
    Short,
    /// Answer late (`ms=`, 200 by default): past the client's timeout and
    /// all its retries (a shorter delay lets a retry pick up the stale reply).
    Delay,
    /// Set an error bit in every status.
    Overload,
    Overheat,
    Voltage,
    /// Close the link: the port is gone.
    Disappear,
    /// Stop moving (a blocked joint), answering as usual, no error bit.
    Stuck,
}

impl Fault {
    /// `KIND[:id=N][:after=SECONDS][:ms=N]`, e.g. `overload:id=7:after=3`
    /// (`ms=` is a `delay`'s lateness).
    pub fn parse(spec: &str) -> Result<Fault, String> {
        let mut parts = spec.split(':');
        let kind = match parts.next().unwrap_or_default() {
            "drop" => FaultKind::Drop,
            "corrupt" => FaultKind::Corrupt,
            "short" => FaultKind::Short,
            "delay" => FaultKind::Delay,
            "overload" => FaultKind::Overload,
            "overheat" => FaultKind::Overheat,
            "voltage" => FaultKind::Voltage,
            "disappear" => FaultKind::Disappear,
            "stuck" => FaultKind::Stuck,
            other => {
                return Err(format!(
                    "unknown fault `{other}`: use drop, corrupt, short, delay, overload, overheat, voltage, disappear or stuck"
                ))
            }
        };
        let mut fault = Fault {
            kind,
            id: None,
            after_s: 0.0,
            delay_ms: DEFAULT_DELAY_MS,
        };
        for p in parts {
            match p.split_once('=') {
                Some(("id", _)) if kind == FaultKind::Disappear => {
                    return Err(format!(
                        "`{p}`: disappear closes the whole link, it takes no id"
                    ))
                }
                Some(("id", v)) => {
                    fault.id = Some(
                        v.parse()
                            .ok()
                            .filter(|id: &u8| *id <= 253)
                            .ok_or_else(|| format!("`{p}`: id must be 0 to 253"))?,
                    )
                }
                Some(("after", v)) => {
                    fault.after_s = v
                        .trim_end_matches('s')
                        .parse()
                        .ok()
                        .filter(|s: &f64| s.is_finite() && *s >= 0.0)
                        .ok_or_else(|| {
                            format!("`{p}`: after takes seconds, a finite number, 0 or more")
                        })?
                }
                Some(("ms", v)) if kind == FaultKind::Delay => {
                    fault.delay_ms = v
                        .parse()
                        .map_err(|_| format!("`{p}`: ms takes whole milliseconds"))?
                }
                _ => {
                    return Err(format!(
                        "`{p}`: expected id=N, after=SECONDS or (for delay) ms=N"
                    ))
                }
            }
        }
        Ok(fault)
    }

    /// Whether the fault's servo is on the bus: one of `servos`, or the
    /// IMU device at `imu` (a fault on an id nobody answers does nothing).
    pub fn check_id(&self, servos: &[u8], imu: Option<u8>) -> Result<(), String> {
        match self.id {
            Some(id) if !servos.contains(&id) && imu != Some(id) => {
                let imu = imu.map_or(String::new(), |i| format!("; the IMU is {i}"));
                Err(format!(
                    "the robot has no servo {id} (ids {}{imu})",
                    id_ranges(servos)
                ))
            }
            _ => Ok(()),
        }
    }
}

/// Ids as ranges, e.g. `1-18` or `1-6, 9, 11-12`.
pub(super) fn id_ranges(ids: &[u8]) -> String {
    let mut ids = ids.to_vec();
    ids.sort_unstable();
    ids.dedup();
    let mut runs: Vec<(u8, u8)> = Vec::new();
    for id in ids {
        match runs.last_mut() {
            Some((_, hi)) if u16::from(*hi) + 1 == u16::from(id) => *hi = id,
            _ => runs.push((id, id)),
        }
    }
    let text: Vec<String> = runs
        .iter()
        .map(|&(lo, hi)| {
            if lo == hi {
                lo.to_string()
            } else {
                format!("{lo}-{hi}")
            }
        })
        .collect();
    text.join(", ")
}
