//! Pacing robot mode's loop to the control period.

use std::time::Duration;

/// Paces a loop to a fixed period: called when a period's work is done, it
/// returns how long to sleep until the period's end, and counts the periods
/// whose work ran past it. A late period is followed at once by the next,
/// which gets a whole period: the loop never hurries to catch up. Times are
/// a [`super::clock::Clock`]'s, so a test can pace without sleeping.
#[derive(Debug, Clone)]
pub struct Pacer {
    period: Duration,
    /// When the current period started (None before the first).
    start: Option<Duration>,
    pub overruns: u64,
    pub worst_overrun: Duration,
    /// How late the last period's work ended past its due time (zero when
    /// it ended in time).
    pub last_late: Duration,
}

impl Pacer {
    pub fn new(period: Duration) -> Pacer {
        Pacer {
            period,
            start: None,
            overruns: 0,
            worst_overrun: Duration::ZERO,
            last_late: Duration::ZERO,
        }
    }

    /// The end of a period's work at `now`: the sleep until the period ends
    /// (the first period ends a whole period after the first call).
    pub fn tick(&mut self, now: Duration) -> Duration {
        let end = self.start.unwrap_or(now) + self.period;
        if now > end {
            self.overruns += 1;
            self.last_late = now - end;
            self.worst_overrun = self.worst_overrun.max(self.last_late);
            self.start = Some(now);
            return Duration::ZERO;
        }
        self.last_late = Duration::ZERO;
        self.start = Some(end);
        end - now
    }
}

impl Pacer {
    /// The end of a period's work: sleeps on `clock` until the period is
    /// due, and records how late the next one starts in `lateness` (the
    /// sleep's overshoot, or the overrun of a period with no time to sleep).
    pub fn pace(&mut self, clock: &dyn super::clock::Clock, lateness: &mut Lateness) {
        let now = clock.now();
        let sleep = self.tick(now);
        clock.sleep(sleep);
        let late = if sleep.is_zero() {
            self.last_late
        } else {
            clock.now().saturating_sub(now + sleep)
        };
        lateness.record(late);
    }
}

/// How late each control period started, as a histogram of 10 µs bins up
/// to [`Lateness::SPAN`] (a period later than that counts in the last bin,
/// and the largest is kept exactly): the median, the 99th percentile and
/// the largest, in bounded memory however long the walk.
#[derive(Debug, Clone)]
pub struct Lateness {
    bins: Vec<u64>,
    count: u64,
    max: Duration,
}

impl Default for Lateness {
    fn default() -> Lateness {
        Lateness {
            bins: vec![0; (Self::SPAN.as_micros() / Self::BIN.as_micros()) as usize + 1],
            count: 0,
            max: Duration::ZERO,
        }
    }
}

impl Lateness {
    pub const BIN: Duration = Duration::from_micros(10);
    pub const SPAN: Duration = Duration::from_millis(50);

    pub fn record(&mut self, late: Duration) {
        let k = (late.as_micros() / Self::BIN.as_micros()) as usize;
        let last = self.bins.len() - 1;
        self.bins[k.min(last)] += 1;
        self.count += 1;
        self.max = self.max.max(late);
    }

    pub fn count(&self) -> u64 {
        self.count
    }

    /// The `q` quantile (0 to 1), to the bin's upper edge (the largest for
    /// the last bin): within 10 µs above the true value.
    pub fn quantile(&self, q: f64) -> Duration {
        if self.count == 0 {
            return Duration::ZERO;
        }
        let rank = ((q * self.count as f64).ceil() as u64).clamp(1, self.count);
        let mut seen = 0;
        for (k, n) in self.bins.iter().enumerate() {
            seen += n;
            if seen >= rank {
                return if k == self.bins.len() - 1 {
                    self.max
                } else {
                    (Self::BIN * (k as u32 + 1)).min(self.max)
                };
            }
        }
        self.max
    }

    pub fn max(&self) -> Duration {
        self.max
    }
}

/// The summary, as `--json` and `--stats` give it: milliseconds.
impl serde::Serialize for Lateness {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let ms = |d: Duration| d.as_secs_f64() * 1e3;
        let mut st = s.serialize_struct("Lateness", 4)?;
        st.serialize_field("periods", &self.count)?;
        st.serialize_field("median_ms", &ms(self.quantile(0.5)))?;
        st.serialize_field("p99_ms", &ms(self.quantile(0.99)))?;
        st.serialize_field("max_ms", &ms(self.max))?;
        st.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pacer_sleeps_to_each_periods_end_and_counts_late_ones() {
        let ms = Duration::from_millis;
        let t0 = ms(1000);
        let mut p = Pacer::new(ms(10));
        assert_eq!(p.tick(t0), ms(10), "the first period ends at t0 + 10");
        // 3 ms of work: sleep the other 7, to t0 + 20.
        assert_eq!(p.tick(t0 + ms(13)), ms(7));
        // 14 ms of work ends 4 ms past t0 + 30: counted, no sleep, and the
        // next period runs from now, t0 + 34, to t0 + 44.
        assert_eq!(p.tick(t0 + ms(34)), Duration::ZERO);
        assert_eq!((p.overruns, p.worst_overrun), (1, ms(4)));
        assert_eq!(p.tick(t0 + ms(39)), ms(5));
        assert_eq!(p.tick(t0 + ms(56)), Duration::ZERO, "2 ms late");
        assert_eq!((p.overruns, p.worst_overrun), (2, ms(4)));
        // Work always under the period: never late.
        let mut q = Pacer::new(ms(10));
        let mut now = t0 + q.tick(t0);
        for _ in 0..100 {
            now += ms(6);
            now += q.tick(now);
        }
        assert_eq!(q.overruns, 0);
    }

    /// The quantiles come out of the histogram within a bin; a lateness
    /// past its span is the largest, exactly.
    #[test]
    fn lateness_quantiles_are_within_a_bin() {
        let mut l = Lateness::default();
        assert_eq!(l.quantile(0.5), Duration::ZERO, "nothing recorded");
        // 98 periods 0.1 ms late, one 2 ms, one 80 ms (past the span).
        for _ in 0..98 {
            l.record(Duration::from_micros(100));
        }
        l.record(Duration::from_millis(2));
        l.record(Duration::from_millis(80));
        assert_eq!(l.count(), 100);
        assert_eq!(l.quantile(0.5), Duration::from_micros(110));
        assert_eq!(l.quantile(0.99), Duration::from_micros(2010));
        assert_eq!(l.quantile(1.0), Duration::from_millis(80));
        assert_eq!(l.max(), Duration::from_millis(80));
    }
}
