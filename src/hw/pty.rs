//! `gait emulate`'s pseudo-terminal: the emulator answers on its master
//! end, and a symbolic link to its slave end is the port robot mode opens.
//! The link never replaces what the user has at that path, nor a running
//! emulator's link, and only the link this emulator made is removed when it
//! stops.
//!
//! A running emulator's link is told from one a killed emulator left by the
//! process behind it (Linux's /proc): an emulator holds its pseudo-terminal's
//! slave open while it serves, so a live link's target is open in a process
//! whose command line is `gait emulate ... --link PATH`, PATH naming this
//! link. A killed emulator's pseudo-terminal is gone, or its number is
//! another's now (a shell's, or another emulator's at another link): no
//! such process, and the link is replaced as before. No lock file is
//! written, so none is left behind by a kill -9, and a reused process id
//! cannot pass for the emulator.

use std::fmt;
use std::io::{Read, Write};
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use serialport::{SerialPort, TTYPort};

use super::clock::Clock;
use super::emulator::Emulator;

/// Why the emulator could not serve.
#[derive(Debug)]
pub enum ServeError {
    /// Something that is not an emulator's link is at the link's path.
    LinkTaken { path: PathBuf, what: String },
    /// The link of an emulator still running, process `pid`, on `target`.
    LinkLive {
        path: PathBuf,
        pid: u32,
        target: PathBuf,
    },
    /// The pseudo-terminal or the link could not be made.
    Failed(String),
}

impl fmt::Display for ServeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ServeError::LinkTaken { path, what } => write!(
                f,
                "{}: already exists ({what}) and is not a link that `gait emulate` made; \
                 not replaced: remove it or choose another --link",
                path.display()
            ),
            ServeError::LinkLive { path, pid, target } => write!(
                f,
                "{}: the link of a running `gait emulate` (process {pid}, on {}); \
                 not replaced: stop that emulator or choose another --link",
                path.display(),
                target.display()
            ),
            ServeError::Failed(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for ServeError {}

/// Whether `target` is a pseudo-terminal's slave, which is what an
/// emulator's link points to (Linux `/dev/pts/N`, macOS `/dev/ttysNNN`).
fn is_pseudo_terminal(target: &Path) -> bool {
    let t = target.to_string_lossy();
    t.starts_with("/dev/pts/") || t.starts_with("/dev/ttys")
}

/// The process, not this one, of the `gait emulate` still serving on
/// `target` through the link at `link`: one that holds `target` open and
/// whose `--link` names `link` (the same file). `None` where there is no
/// /proc to look in.
fn live_emulator(link: &Path, target: &Path) -> Option<u32> {
    let file = |p: &Path| {
        std::fs::symlink_metadata(p)
            .ok()
            .map(|m| (m.dev(), m.ino()))
    };
    let this = file(link)?;
    let me = std::process::id();
    std::fs::read_dir("/proc")
        .ok()?
        .flatten()
        .find_map(|entry| {
            let pid: u32 = entry.file_name().to_str()?.parse().ok()?;
            let dir = entry.path();
            let holds = std::fs::read_dir(dir.join("fd"))
                .ok()?
                .flatten()
                .any(|fd| std::fs::read_link(fd.path()).is_ok_and(|t| t == target));
            (pid != me && holds && file(&emulator_link(&dir)?) == Some(this)).then_some(pid)
        })
}

/// The `--link` of the `gait emulate` whose /proc folder is `dir` (relative
/// to its working folder), or `None` for another command.
fn emulator_link(dir: &Path) -> Option<PathBuf> {
    use std::os::unix::ffi::OsStrExt;
    let cmdline = std::fs::read(dir.join("cmdline")).ok()?;
    let args: Vec<&[u8]> = cmdline.split(|b| *b == 0).collect();
    if !args.contains(&&b"emulate"[..]) {
        return None;
    }
    let link = args
        .windows(2)
        .find_map(|w| (w[0] == b"--link").then_some(w[1]))
        .or_else(|| args.iter().find_map(|a| a.strip_prefix(b"--link=")))?;
    let link = Path::new(std::ffi::OsStr::from_bytes(link));
    Some(std::fs::read_link(dir.join("cwd")).ok()?.join(link))
}

/// The link this emulator made: removed on drop if it is still ours.
#[derive(Debug)]
pub struct PtyLink {
    path: PathBuf,
    target: PathBuf,
}

impl PtyLink {
    /// Links `path` to `target`. A link an earlier emulator left there (to a
    /// pseudo-terminal) is replaced, unless that emulator still runs;
    /// anything else is refused, untouched.
    pub fn create(path: &Path, target: &Path) -> Result<PtyLink, ServeError> {
        let taken = |what: String| ServeError::LinkTaken {
            path: path.to_path_buf(),
            what,
        };
        match std::fs::symlink_metadata(path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(ServeError::Failed(format!("{}: {e}", path.display()))),
            Ok(meta) if meta.file_type().is_symlink() => {
                let old = std::fs::read_link(path).unwrap_or_default();
                if !is_pseudo_terminal(&old) {
                    return Err(taken(format!("a link to {}", old.display())));
                }
                if let Some(pid) = live_emulator(path, &old) {
                    return Err(ServeError::LinkLive {
                        path: path.to_path_buf(),
                        pid,
                        target: old,
                    });
                }
                // An earlier emulator's, left by a kill -9.
                let _ = std::fs::remove_file(path);
            }
            Ok(meta) if meta.is_dir() => return Err(taken("a folder".into())),
            Ok(meta) if meta.is_file() => return Err(taken("a file".into())),
            Ok(_) => return Err(taken("not a link".into())),
        }
        // Fails if something appeared at `path` since: never replaced.
        std::os::unix::fs::symlink(target, path).map_err(|e| {
            if e.kind() == std::io::ErrorKind::AlreadyExists {
                taken("made while the emulator started".into())
            } else {
                ServeError::Failed(format!("cannot create the link {}: {e}", path.display()))
            }
        })?;
        Ok(PtyLink {
            path: path.to_path_buf(),
            target: target.to_path_buf(),
        })
    }
}

impl Drop for PtyLink {
    fn drop(&mut self) {
        if std::fs::read_link(&self.path).is_ok_and(|t| t == self.target) {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

/// Serves the emulator on a new pseudo-terminal whose slave end is linked
/// at `link`, until `stop` is set or a `disappear` fault closes it.
/// `ready` is called once the link is in place, before the first byte.
pub fn serve(
    link: &Path,
    emulator: &mut Emulator,
    stop: &AtomicBool,
    clock: &dyn Clock,
    ready: impl FnOnce(),
) -> Result<(), ServeError> {
    let (mut master, slave) = TTYPort::pair()
        .map_err(|e| ServeError::Failed(format!("cannot make a pseudo-terminal: {e}")))?;
    let name = slave
        .name()
        .ok_or_else(|| ServeError::Failed("the pseudo-terminal has no name".into()))?;
    let made = PtyLink::create(link, Path::new(&name))?;
    ready();
    master
        .set_timeout(Duration::from_millis(5))
        .map_err(|e| ServeError::Failed(e.to_string()))?;
    let mut buf = Vec::with_capacity(4096);
    let mut out = Vec::with_capacity(4096);
    let mut chunk = [0u8; 1024];
    while !stop.load(Ordering::SeqCst) && !emulator.gone(clock.now()) {
        match master.read(&mut chunk) {
            Ok(n) => buf.extend_from_slice(&chunk[..n]),
            Err(e)
                if e.kind() == std::io::ErrorKind::TimedOut
                    || e.kind() == std::io::ErrorKind::WouldBlock => {}
            // No process has the slave open (between clients): keep serving.
            Err(_) => std::thread::sleep(Duration::from_millis(5)),
        }
        let wait = emulator.handle(clock.now(), &mut buf, &mut out);
        if !out.is_empty() {
            clock.sleep(wait);
            let _ = master.write_all(&out);
            let _ = master.flush();
            out.clear();
        }
    }
    drop(made);
    drop(slave);
    drop(master);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 10, bug 14: a file at the link's path was replaced by the link
    /// and gone when the emulator stopped. Now it is refused and kept.
    #[test]
    fn a_file_or_a_foreign_link_at_the_path_is_refused_and_kept() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("notes.txt");
        std::fs::write(&file, "keep me").unwrap();
        let e = PtyLink::create(&file, Path::new("/dev/pts/99")).unwrap_err();
        assert!(
            matches!(&e, ServeError::LinkTaken { what, .. } if what == "a file"),
            "{e}"
        );
        assert!(
            e.to_string().contains("notes.txt: already exists (a file)"),
            "{e}"
        );
        assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep me");
        let foreign = dir.path().join("foreign");
        std::os::unix::fs::symlink(&file, &foreign).unwrap();
        let e = PtyLink::create(&foreign, Path::new("/dev/pts/99")).unwrap_err();
        assert!(e.to_string().contains("(a link to "), "{e}");
        assert_eq!(std::fs::read_link(&foreign).unwrap(), file);
        let e = PtyLink::create(dir.path(), Path::new("/dev/pts/99")).unwrap_err();
        assert!(e.to_string().contains("(a folder)"), "{e}");
    }

    /// An earlier emulator's link is replaced; this one's is removed on
    /// drop, but not what someone put in its place meanwhile.
    #[test]
    fn only_the_link_it_made_is_removed() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bus");
        std::os::unix::fs::symlink("/dev/pts/98", &path).unwrap();
        let made = PtyLink::create(&path, Path::new("/dev/pts/99")).unwrap();
        assert_eq!(std::fs::read_link(&path).unwrap(), Path::new("/dev/pts/99"));
        drop(made);
        assert!(std::fs::symlink_metadata(&path).is_err(), "removed");
        let made = PtyLink::create(&path, Path::new("/dev/pts/99")).unwrap();
        std::fs::remove_file(&path).unwrap();
        std::fs::write(&path, "the user's").unwrap();
        drop(made);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "the user's");
    }
}
