//! Reading the user's input files with a size limit, and writing outputs so
//! that a failed write never leaves a half-written file, nor replaces one
//! the user did not ask to replace.

use std::fmt;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// Size limits of the input files, documented in the README. Each is far
/// above any real file of its kind and far below what would hurt: a gait
/// file of 1 MiB is some 20,000 phases.
pub mod limit {
    /// A `.gait` file.
    pub const GAIT: u64 = 1 << 20;
    /// A robot description (TOML), a world file.
    pub const TOML: u64 = 1 << 20;
    /// A URDF.
    pub const URDF: u64 = 8 << 20;
    /// A trace (CSV) or a baseline, a sweep's JSON lines.
    pub const DATA: u64 = 256 << 20;
}

/// Why an input could not be read or an output not written.
#[derive(Debug)]
pub enum FileError {
    Io(std::io::Error),
    /// Not a regular file (a directory, a device, a pipe).
    NotAFile,
    /// Larger than the limit, bytes.
    TooLarge(u64),
    /// The output exists, and replacing it was not asked for.
    Exists,
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FileError::Io(e) => e.fmt(f),
            FileError::NotAFile => f.write_str("not a regular file"),
            FileError::TooLarge(limit) => write!(f, "larger than the limit of {}", bytes(*limit)),
            FileError::Exists => f.write_str("already exists (not overwritten)"),
        }
    }
}

impl std::error::Error for FileError {}

impl From<std::io::Error> for FileError {
    fn from(e: std::io::Error) -> Self {
        FileError::Io(e)
    }
}

fn bytes(n: u64) -> String {
    if n >= 1 << 20 && n % (1 << 20) == 0 {
        format!("{} MiB", n >> 20)
    } else if n >= 1 << 10 && n % (1 << 10) == 0 {
        format!("{} KiB", n >> 10)
    } else {
        format!("{n} bytes")
    }
}

/// Reads a regular file of at most `limit` bytes. `/dev/zero`, a FIFO or a
/// directory is refused before anything is read; a file that grows past the
/// limit while it is read is refused once the limit is passed.
pub fn read_limited(path: &Path, limit: u64) -> Result<Vec<u8>, FileError> {
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(FileError::NotAFile);
    }
    if meta.len() > limit {
        return Err(FileError::TooLarge(limit));
    }
    let file = std::fs::File::open(path)?;
    let mut buf = Vec::with_capacity(meta.len() as usize);
    file.take(limit + 1).read_to_end(&mut buf)?;
    if buf.len() as u64 > limit {
        return Err(FileError::TooLarge(limit));
    }
    Ok(buf)
}

/// Bytes that are not UTF-8: where the valid text ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NotText {
    /// The offset of the first byte that is not UTF-8.
    pub at: usize,
}

impl fmt::Display for NotText {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "not a text file: invalid UTF-8 at byte {}", self.at)
    }
}

impl std::error::Error for NotText {}

/// A file's bytes as text: the one UTF-8 check of every input reader.
pub fn text_of(bytes: Vec<u8>) -> Result<String, NotText> {
    String::from_utf8(bytes).map_err(|e| NotText {
        at: e.utf8_error().valid_up_to(),
    })
}

/// Whether [`write_atomic`] may replace an existing file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Overwrite {
    /// Refuse with [`FileError::Exists`].
    No,
    Yes,
}

/// Writes `path` through a temporary file in the same folder and a rename:
/// readers see the old file or the new one, never half of one, and a failed
/// write leaves the old file whole.
pub fn write_atomic(
    path: &Path,
    overwrite: Overwrite,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), FileError> {
    let mut f = AtomicFile::create(path, overwrite)?;
    write(&mut f)?;
    f.commit()
}

/// An output written as it goes (a trace streamed through a long run) into
/// a temporary file beside `path`, which [`AtomicFile::commit`] renames to
/// `path`. Dropped without a commit, the temporary file is removed and
/// `path` is left as it was.
///
/// A `path` that is a symbolic link is written through it: the file it
/// points to is replaced, the link stays. A `path` that exists and is not a
/// regular file (`/dev/null`, a FIFO, a terminal) is written directly: a
/// rename would replace the device with a file (as root, `/dev/null`).
pub struct AtomicFile {
    path: PathBuf,
    /// The temporary file; `None` when writing straight into a device.
    tmp: Option<PathBuf>,
    overwrite: Overwrite,
    file: Option<std::io::BufWriter<std::fs::File>>,
}

impl AtomicFile {
    pub fn create(path: &Path, overwrite: Overwrite) -> Result<AtomicFile, FileError> {
        if overwrite == Overwrite::No && std::fs::symlink_metadata(path).is_ok() {
            return Err(FileError::Exists);
        }
        let is_link = std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink());
        let path = match std::fs::canonicalize(path) {
            Ok(real) if is_link => real,
            _ => path.to_path_buf(),
        };
        if std::fs::metadata(&path).is_ok_and(|m| m.is_dir()) {
            return Err(FileError::Io(std::io::Error::new(
                std::io::ErrorKind::IsADirectory,
                "is a folder, not a file",
            )));
        }
        if std::fs::metadata(&path).is_ok_and(|m| !m.is_file()) {
            let file = std::fs::OpenOptions::new().write(true).open(&path)?;
            return Ok(AtomicFile {
                path,
                tmp: None,
                overwrite,
                file: Some(std::io::BufWriter::new(file)),
            });
        }
        let tmp = temporary_beside(&path);
        let file = std::fs::File::create(&tmp)?;
        Ok(AtomicFile {
            path,
            tmp: Some(tmp),
            overwrite,
            file: Some(std::io::BufWriter::new(file)),
        })
    }

    /// Flushes, syncs and renames the file into place (a device: flushes).
    pub fn commit(mut self) -> Result<(), FileError> {
        let file = self.file.take().expect("not yet committed");
        let Some(tmp) = self.tmp.clone() else {
            file.into_inner().map_err(|e| e.into_error())?;
            return Ok(());
        };
        let result = (|| {
            let file = file.into_inner().map_err(|e| e.into_error())?;
            file.sync_all()?;
            if self.overwrite == Overwrite::No && std::fs::symlink_metadata(&self.path).is_ok() {
                return Err(FileError::Exists);
            }
            std::fs::rename(&tmp, &self.path)?;
            Ok(())
        })();
        if result.is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
        result
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.file.as_mut().expect("not yet committed").write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file.as_mut().expect("not yet committed").flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if let (Some(_), Some(tmp)) = (self.file.take(), &self.tmp) {
            let _ = std::fs::remove_file(tmp);
        }
    }
}

/// Whether two paths name one file, however they are written (`./a`,
/// `sub/../a`, a symbolic link to it, a hard link to it); a path that does
/// not exist yet is compared by its folder and name.
pub fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            if (x.dev(), x.ino()) == (y.dev(), y.ino()) {
                return true;
            }
        }
    }
    fn real(p: &Path) -> Option<PathBuf> {
        if let Ok(r) = std::fs::canonicalize(p) {
            return Some(r);
        }
        let name = p.file_name()?;
        let dir = match p.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        Some(std::fs::canonicalize(dir).ok()?.join(name))
    }
    match (real(a), real(b)) {
        (Some(x), Some(y)) => x == y,
        _ => std::path::absolute(a).ok() == std::path::absolute(b).ok(),
    }
}

/// The files a command reads and writes, checked once before any work
/// (issue 21: one rule for every command). An output may not be an input
/// nor another output, compared as files ([`same_file`]); it may not be a
/// folder, and its folder must exist and take a new file. A device
/// (`/dev/null`) may be named by several outputs.
#[derive(Debug, Default)]
pub struct Io {
    inputs: Vec<(String, PathBuf)>,
    outputs: Vec<(String, PathBuf)>,
}

impl Io {
    pub fn new() -> Io {
        Io::default()
    }

    /// An input, described as messages name it (`the gait file`, `--world`).
    pub fn input(mut self, what: impl Into<String>, path: impl AsRef<Path>) -> Io {
        self.inputs.push((what.into(), path.as_ref().to_path_buf()));
        self
    }

    /// An input, if given.
    pub fn input_if(self, what: impl Into<String>, path: Option<&Path>) -> Io {
        match path {
            Some(p) => self.input(what, p),
            None => self,
        }
    }

    /// An output, if given, named by its option (`--trace`).
    pub fn output(mut self, flag: impl Into<String>, path: Option<&Path>) -> Io {
        if let Some(p) = path {
            self.outputs.push((flag.into(), p.to_path_buf()));
        }
        self
    }

    /// Every output against every input and every other output, then each
    /// where it would be written. The message names the options and paths.
    pub fn check(&self) -> Result<(), String> {
        let device = |p: &Path| std::fs::metadata(p).is_ok_and(|m| !m.is_file() && !m.is_dir());
        for (i, (flag, out)) in self.outputs.iter().enumerate() {
            if device(out) {
                continue;
            }
            if let Some((what, _)) = self.inputs.iter().find(|(_, i)| same_file(out, i)) {
                return Err(format!(
                    "{flag} {}: that is {what}, an input: writing it would destroy it; \
                     write elsewhere",
                    out.display()
                ));
            }
            if let Some((other, _)) = self.outputs[..i].iter().find(|(_, o)| same_file(out, o)) {
                return Err(format!(
                    "{other} and {flag} both name {}: one would overwrite the other",
                    out.display()
                ));
            }
            writable(out).map_err(|why| format!("{flag} {}: {why}", out.display()))?;
        }
        Ok(())
    }
}

/// Whether a new file can be written at `path`: not a folder, in a folder
/// that exists and takes a file (tried with a temporary file, removed).
fn writable(path: &Path) -> Result<(), String> {
    if std::fs::metadata(path).is_ok_and(|m| m.is_dir()) {
        return Err("is a folder, not a file".into());
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        return Err(format!("the folder {} does not exist", dir.display()));
    }
    let probe = temporary_beside(path);
    match std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
    {
        Ok(_) => {
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
        // Our own temporary from an earlier call: the folder takes files.
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Ok(()),
        Err(e) => Err(format!("cannot write in {}: {e}", dir.display())),
    }
}

fn temporary_beside(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_hard_link_is_the_same_file() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a.jsonl"), dir.path().join("b.jsonl"));
        std::fs::write(&a, "{}").unwrap();
        std::fs::hard_link(&a, &b).unwrap();
        assert!(super::same_file(&a, &b));
        assert!(!super::same_file(&a, &dir.path().join("c.jsonl")));
    }

    use super::*;

    /// Text passes whole; the first byte that is not UTF-8 is named.
    #[test]
    fn text_of_names_the_first_bad_byte() {
        assert_eq!(text_of("héllo".as_bytes().to_vec()).unwrap(), "héllo");
        let e = text_of(b"ab\xffcd".to_vec()).unwrap_err();
        assert_eq!(e, NotText { at: 2 });
        assert_eq!(e.to_string(), "not a text file: invalid UTF-8 at byte 2");
    }

    /// A FIFO stays a FIFO, and what is written reaches its reader; a
    /// symbolic link stays a link, and the file it points to is replaced.
    /// (A FIFO in a temporary folder stands for /dev/null: a rename over
    /// it, the old bug, would replace only the test's own FIFO.)
    #[test]
    fn a_device_is_written_into_and_a_link_through() {
        use std::os::unix::fs::FileTypeExt;
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("fifo");
        let made = std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap();
        assert!(made.success());
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
        };
        write_atomic(&fifo, Overwrite::Yes, |w| w.write_all(b"through the pipe")).unwrap();
        assert_eq!(reader.join().unwrap(), "through the pipe");
        assert!(std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo());
        let mut left: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        left.sort();
        assert_eq!(left, ["fifo"], "no temporary left behind");

        let target = dir.path().join("target.txt");
        std::fs::write(&target, "old").unwrap();
        let link = dir.path().join("link.txt");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        write_atomic(&link, Overwrite::Yes, |w| w.write_all(b"new")).unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "new");

        // A folder is refused at once, before anything is written.
        assert!(AtomicFile::create(dir.path(), Overwrite::Yes).is_err());
    }

    #[test]
    fn one_file_however_it_is_named() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("sub")).unwrap();
        let a = dir.path().join("a.csv");
        std::fs::write(&a, "x").unwrap();
        let link = dir.path().join("link.html");
        std::os::unix::fs::symlink(&a, &link).unwrap();
        assert!(same_file(&a, &dir.path().join("sub/../a.csv")));
        assert!(same_file(&a, &link));
        assert!(same_file(
            &dir.path().join("new.html"),
            &dir.path().join("sub/../new.html")
        ));
        assert!(!same_file(&a, &dir.path().join("b.csv")));
    }

    #[test]
    fn a_device_and_a_folder_are_not_files() {
        assert!(matches!(
            read_limited(Path::new("/dev/zero"), limit::GAIT),
            Err(FileError::NotAFile)
        ));
        assert!(matches!(
            read_limited(Path::new("/"), limit::GAIT),
            Err(FileError::NotAFile)
        ));
    }

    #[test]
    fn a_file_past_the_limit_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("big.gait");
        std::fs::write(&p, vec![b'#'; 11]).unwrap();
        assert!(matches!(read_limited(&p, 10), Err(FileError::TooLarge(10))));
        assert_eq!(read_limited(&p, 11).unwrap().len(), 11);
    }

    #[test]
    fn an_existing_file_is_kept_unless_overwriting_is_asked() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.txt");
        std::fs::write(&p, "old").unwrap();
        let e = write_atomic(&p, Overwrite::No, |w| w.write_all(b"new"));
        assert!(matches!(e, Err(FileError::Exists)));
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "old");
        write_atomic(&p, Overwrite::Yes, |w| w.write_all(b"new")).unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "new");
    }

    #[test]
    fn a_failed_write_leaves_the_old_file_and_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.txt");
        std::fs::write(&p, "old").unwrap();
        let e = write_atomic(&p, Overwrite::Yes, |w| {
            w.write_all(b"half")?;
            Err(std::io::Error::other("disk full"))
        });
        assert!(matches!(e, Err(FileError::Io(_))));
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
