//! `--realtime`: the control loop's thread in a real-time scheduling class
//! and the process's memory locked, so that a busy machine (a compiler, a
//! browser, the kernel's own work) delays a control period less. Both need
//! privileges (root, CAP_SYS_NICE and CAP_IPC_LOCK, or the limits
//! `ulimit -r` and `ulimit -l` raise); where the system refuses, robot mode
//! says why and goes on, or with `--realtime=require` stops (exit 2).

use thread_priority::{
    set_thread_priority_and_policy, thread_native_id, RealtimeThreadSchedulePolicy, ThreadPriority,
    ThreadSchedulePolicy,
};

/// `--realtime[=try|require]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Realtime {
    /// Ask; where refused, say why and go on.
    Try,
    /// Ask; where refused, stop before anything moves.
    Require,
}

/// The SCHED_FIFO priority asked for, of 1 to 99: above every ordinary
/// thread, below the kernel's own real-time threads (the watchdogs at 99)
/// and an IRQ thread's default 50, so the serial port's interrupts still
/// come first.
pub const PRIORITY: u8 = 40;

/// What was granted, for the message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Granted {
    pub memory_locked: Result<(), String>,
    pub scheduling: Result<(), String>,
}

impl Granted {
    pub fn all(&self) -> bool {
        self.memory_locked.is_ok() && self.scheduling.is_ok()
    }

    /// One line for stderr.
    pub fn describe(&self) -> String {
        let part = |r: &Result<(), String>, ok: &str, what: &str| match r {
            Ok(()) => ok.to_string(),
            Err(e) => format!("{what} refused ({e})"),
        };
        format!(
            "realtime: {}; {}",
            part(
                &self.scheduling,
                &format!("control thread in SCHED_FIFO at priority {PRIORITY}"),
                "SCHED_FIFO"
            ),
            part(&self.memory_locked, "memory locked", "locking memory"),
        )
    }
}

/// Asks for both, for the calling thread (the one that runs the control
/// loop) and the whole process's memory, now and to come.
pub fn apply() -> Granted {
    use nix::sys::mman::{mlockall, MlockAllFlags};
    let memory_locked = mlockall(MlockAllFlags::MCL_CURRENT | MlockAllFlags::MCL_FUTURE)
        .map_err(|e| format!("{e}: needs CAP_IPC_LOCK or a larger `ulimit -l`"));
    let priority = ThreadPriority::Crossplatform(
        PRIORITY
            .try_into()
            .expect("40 is a priority thread-priority takes"),
    );
    let scheduling = set_thread_priority_and_policy(
        thread_native_id(),
        priority,
        ThreadSchedulePolicy::Realtime(RealtimeThreadSchedulePolicy::Fifo),
    )
    .map_err(|e| {
        let why = match e {
            thread_priority::Error::OS(code) => std::io::Error::from_raw_os_error(code).to_string(),
            other => format!("{other:?}"),
        };
        format!("{why}: needs CAP_SYS_NICE or a `ulimit -r` of {PRIORITY} or more")
    });
    Granted {
        memory_locked,
        scheduling,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The message says what was granted and what was refused, and why.
    #[test]
    fn the_message_names_what_was_refused() {
        let g = Granted {
            memory_locked: Ok(()),
            scheduling: Err("EPERM: needs CAP_SYS_NICE".into()),
        };
        assert!(!g.all());
        assert_eq!(
            g.describe(),
            "realtime: SCHED_FIFO refused (EPERM: needs CAP_SYS_NICE); memory locked"
        );
    }
}
