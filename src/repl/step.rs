//! The paused simulation of `:step`, `:phase` and `:back`. It goes on from
//! where the last run stopped (the end of the run, or where Ctrl-C stopped
//! it).
//!
//! The simulation cannot be copied or rewound (ODE's world has no
//! snapshot), so `:back` does not rewind it: the stepper keeps the state
//! shown at each of the last [`HISTORY`] periods (a ring of trace rows, a
//! few MB), and `:step`, `:phase` and `:back` within them only move a
//! cursor: no replay, the same cost at t = 10 s as at t = 10 h. The ring is
//! first filled from the last run's trace, so a `:back` just after a walk
//! simulates nothing either; the simulation is built (replaying the run to
//! where it stopped) only when a step goes past the rows known. A `:back`
//! further than the ring reaches replays from the start (runs are
//! deterministic, so the states are the same), and refills the ring there.

use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::engine::TraceRow;
use crate::hw::imu::ImuSpec;
use crate::lang::Program;
use crate::rig::{Config, Rig};
use crate::run::Segment;

/// Periods whose states `:back` returns to without a replay: a minute at
/// the usual 10 ms control period (about 600 bytes a period).
pub const HISTORY: usize = 6000;

/// A paused simulation for `:step`, `:phase` and `:back`: the last run's
/// program, robot and world (not the session's world now: `:world` after a
/// run does not change the run being stepped through).
pub struct Stepper {
    program: Program,
    robot: crate::robot::Robot,
    world: crate::world::World,
    /// The simulation, built when a step goes past the rows known. It may
    /// lag behind `end` while it replays up to it (Ctrl-C stopped that).
    rig: Option<Rig>,
    /// The states after the last `rows.len()` periods, oldest first: the
    /// one after n periods (that of period n - 1) for n in
    /// `end - rows.len() + 1 ..= end`.
    rows: VecDeque<TraceRow>,
    capacity: usize,
    /// Periods the rows reach.
    end: u64,
    /// Whether the run is over after `end` periods.
    over: bool,
    /// Periods shown: the state shown is that after `shown` periods
    /// (0: not started). `shown <= end`; below `end` after a `:back`.
    shown: u64,
    /// Periods at which a phase (or segment) began, in order: those in the
    /// ring, and the two before it (enough for any `:back` from in it).
    boundaries: VecDeque<u64>,
    key: (Segment, u16, u16),
    /// Control periods this stepper simulated (replays included).
    pub(super) simulated: u64,
}

fn key_of(row: &TraceRow) -> (Segment, u16, u16) {
    (row.segment, row.walk, row.phase)
}

impl Stepper {
    /// A stepper at the start of the run.
    pub(super) fn new(
        program: Program,
        robot: crate::robot::Robot,
        world: crate::world::World,
        capacity: usize,
    ) -> Result<Stepper, String> {
        let rig = rig_in(&program, &robot, &world, false).map_err(|e| e.to_string())?;
        let mut s = Stepper::empty(program, robot, world, capacity);
        s.rig = Some(rig);
        Ok(s)
    }

    /// A stepper where a run stopped after `periods` periods (`over`: at
    /// its end), from its `trace`: no simulation until a step goes past it.
    /// `None` when the trace does not hold every period (it was too long to
    /// keep whole).
    pub(super) fn from_run(
        program: Program,
        robot: crate::robot::Robot,
        world: crate::world::World,
        capacity: usize,
        trace: &[TraceRow],
        periods: u64,
        over: bool,
    ) -> Option<Stepper> {
        if trace.len() as u64 != periods {
            return None;
        }
        let mut s = Stepper::empty(program, robot, world, capacity);
        // Only the last `capacity` rows are kept; those before give their
        // phase starts.
        let kept = trace.len().saturating_sub(s.capacity);
        for row in &trace[..kept] {
            s.note(key_of(row));
        }
        for row in &trace[kept..] {
            s.record(*row);
        }
        s.shown = s.end;
        s.over = over;
        Some(s)
    }

    fn empty(
        program: Program,
        robot: crate::robot::Robot,
        world: crate::world::World,
        capacity: usize,
    ) -> Stepper {
        Stepper {
            program,
            robot,
            world,
            rig: None,
            rows: VecDeque::new(),
            capacity: capacity.max(1),
            end: 0,
            over: false,
            shown: 0,
            boundaries: VecDeque::from([0]),
            key: (Segment::Startup, 0, 0),
            simulated: 0,
        }
    }

    /// The state shown (`None` before the first period).
    pub(super) fn row(&self) -> Option<&TraceRow> {
        let first = self.end - self.rows.len() as u64;
        let i = self.shown.checked_sub(first + 1)?;
        self.rows.get(usize::try_from(i).ok()?)
    }

    /// Whether the state shown is the run's last.
    pub(super) fn at_end(&self) -> bool {
        self.over && self.shown == self.end
    }

    /// Periods the states kept reach.
    #[cfg(test)]
    pub(super) fn end(&self) -> u64 {
        self.end
    }

    /// Periods shown so far.
    pub(super) fn periods(&self) -> u64 {
        self.shown
    }

    /// The states and phase starts kept (bounded by the capacity).
    #[cfg(test)]
    pub(super) fn kept(&self) -> (usize, usize) {
        (self.rows.len(), self.boundaries.len())
    }

    /// Keeps the state after one more period, and notes it.
    fn record(&mut self, row: TraceRow) {
        let key = key_of(&row);
        self.rows.push_back(row);
        self.note(key);
    }

    /// Notes one more period and whether a phase begins there, and forgets
    /// what `:back` can no longer need.
    fn note(&mut self, key: (Segment, u16, u16)) {
        self.end += 1;
        if key != self.key {
            self.key = key;
            self.boundaries.push_back(self.end - 1);
        }
        self.prune();
    }

    /// Forgets the states and the phase starts past the capacity.
    fn prune(&mut self) {
        while self.rows.len() > self.capacity {
            self.rows.pop_front();
        }
        let first = self.end - self.rows.len() as u64;
        while self.boundaries.len() > 2 && self.boundaries[2] < first {
            self.boundaries.pop_front();
        }
    }

    /// Simulates one period past `end` (building the simulation and
    /// replaying up to `end` first if need be); whether Ctrl-C stopped it.
    fn extend(&mut self, stop: &AtomicBool) -> Result<bool, String> {
        if self.rig.is_none() {
            let rig = rig_in(&self.program, &self.robot, &self.world, false)
                .map_err(|e| e.to_string())?;
            self.rig = Some(rig);
        }
        let Some(rig) = self.rig.as_mut() else {
            return Ok(false);
        };
        while rig.engine.periods() < self.end && !rig.engine.finished() {
            if stop.swap(false, Ordering::SeqCst) {
                return Ok(true);
            }
            rig.period();
            self.simulated += 1;
        }
        if stop.swap(false, Ordering::SeqCst) {
            return Ok(true);
        }
        if rig.engine.periods() < self.end || rig.engine.finished() {
            // The replay ended before the rows did: it cannot go on.
            self.over = true;
            return Ok(false);
        }
        rig.period();
        self.simulated += 1;
        let row = rig.engine.last().copied();
        let finished = rig.engine.finished();
        match row {
            Some(row) => self.record(row),
            None => return Err("the simulation gave no state for its period".into()),
        }
        self.over = finished;
        Ok(false)
    }

    /// Goes on until `periods` periods are shown, the run ends, or Ctrl-C
    /// sets `stop`; whether it was stopped.
    pub(super) fn advance_to(&mut self, periods: u64, stop: &AtomicBool) -> Result<bool, String> {
        self.shown = self.shown.max(periods.min(self.end));
        while self.shown < periods && !self.over {
            let stopped = self.extend(stop)?;
            self.shown = self.end;
            if stopped {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// On to the next phase boundary; whether Ctrl-C stopped it.
    pub(super) fn next_phase(&mut self, stop: &AtomicBool) -> Result<bool, String> {
        let known = self
            .boundaries
            .iter()
            .copied()
            .find(|&b| b >= self.shown && b < self.end);
        if let Some(b) = known {
            self.shown = b + 1;
            return Ok(false);
        }
        self.shown = self.end;
        let last = self.boundaries.back().copied();
        while !self.over && self.boundaries.back().copied() == last {
            let stopped = self.extend(stop)?;
            self.shown = self.end;
            if stopped {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// Back to where the current phase began; if we are at that very period
    /// already, to where the phase before it began. The state shown after n
    /// periods is that of period n - 1. Within the ring this moves the
    /// cursor; further back it replays from the start.
    pub(super) fn back(&mut self, stop: &AtomicBool) -> Result<bool, String> {
        let shown = self.shown.saturating_sub(1);
        let before = |b: u64| self.boundaries.iter().rev().copied().find(|&x| x <= b);
        let start = before(shown).unwrap_or(0);
        let target = if start == shown {
            before(start.saturating_sub(1))
                .filter(|_| start > 0)
                .unwrap_or(0)
        } else {
            start
        };
        let first = self.end - self.rows.len() as u64;
        if target >= first && target < self.end {
            self.shown = target + 1;
            return Ok(false);
        }
        let simulated = self.simulated;
        *self = Stepper::new(
            self.program.clone(),
            self.robot.clone(),
            self.world.clone(),
            self.capacity,
        )?;
        self.simulated = simulated;
        self.advance_to(target + 1, stop)
    }
}

/// The run of `program` in `world`, as the REPL walks it: the model, or
/// the model beside a plant when the world asks for one.
pub(super) fn rig_in(
    program: &Program,
    robot: &crate::robot::Robot,
    world: &crate::world::World,
    trace: bool,
) -> Result<Rig, crate::Error> {
    let mut config = Config::new(world.clone(), false, false, None, ImuSpec::None, false)?;
    config.trace = trace;
    Rig::build(program, robot, &config)
}

/// The state shown in a line: time, segment, phase, feet, error.
pub(super) fn state_line(s: &Stepper) -> String {
    let Some(r) = s.row() else {
        return "not started\n".into();
    };
    let contacts: String = r
        .contacts
        .iter()
        .map(|&c| if c { '1' } else { '0' })
        .collect();
    let mut line = format!(
        "t = {:.3} s, {}{}, feet {contacts}, {}",
        r.t,
        r.segment,
        if r.segment == Segment::Walk {
            format!(" {} phase {}", r.walk, r.phase)
        } else {
            String::new()
        },
        d_euc(r)
    );
    if s.at_end() {
        line += " (end of the run)";
    }
    line.push('\n');
    line
}

/// `d_euc 3.21 mm`, or why there is none yet.
pub(super) fn d_euc(r: &TraceRow) -> String {
    if r.d_euc.is_finite() {
        format!("d_euc {:.2} mm", r.d_euc * 1e3)
    } else {
        "no support polygon yet (d_euc not defined)".into()
    }
}
