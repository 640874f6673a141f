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
}

impl Pacer {
    pub fn new(period: Duration) -> Pacer {
        Pacer {
            period,
            start: None,
            overruns: 0,
            worst_overrun: Duration::ZERO,
        }
    }

    /// The end of a period's work at `now`: the sleep until the period ends
    /// (the first period ends a whole period after the first call).
    pub fn tick(&mut self, now: Duration) -> Duration {
        let end = self.start.unwrap_or(now) + self.period;
        if now > end {
            self.overruns += 1;
            self.worst_overrun = self.worst_overrun.max(now - end);
            self.start = Some(now);
            return Duration::ZERO;
        }
        self.start = Some(end);
        end - now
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
}
