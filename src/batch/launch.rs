//! `--launcher "CMD ..."`: how a batch command starts its children past
//! one machine. Every child `gait run` is started as `CMD ... gait run ...`
//! (inside a Slurm allocation, `srun --exclusive -N1 -n1 -c1`), and a child
//! that the launcher lost (it printed no result: the node died, the step
//! was cancelled, the launcher failed) is started again, `--retries` times,
//! before it counts as failed with the last attempt's reason.

use std::path::{Path, PathBuf};

/// How many times a child the launcher lost is started again, unless
/// `--retries` says otherwise.
pub const DEFAULT_RETRIES: u32 = 2;

/// The launcher command, split into words as a shell would (quotes and
/// backslashes), and its program found on the PATH.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Launcher {
    /// As given on the command line, for messages.
    pub text: String,
    /// The program (as found: a path) and its arguments.
    pub program: PathBuf,
    pub args: Vec<String>,
}

impl Launcher {
    /// Splits `text` and finds its program. The error says what is wrong
    /// with it, for `--launcher`'s usage error.
    pub fn parse(text: &str) -> Result<Launcher, String> {
        let words = split(text).map_err(|e| format!("--launcher `{text}`: {e}"))?;
        let Some((first, rest)) = words.split_first() else {
            return Err(format!("--launcher `{text}`: no command in it"));
        };
        let program = find_program(first).ok_or_else(|| {
            if first.contains('/') {
                format!("--launcher `{text}`: `{first}` is not an executable file")
            } else {
                format!("--launcher `{text}`: `{first}` is not a program on the PATH")
            }
        })?;
        Ok(Launcher {
            text: text.to_string(),
            program,
            args: rest.to_vec(),
        })
    }
}

/// How a batch command starts its children: directly, or through a
/// launcher with retries.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Launch {
    pub launcher: Option<Launcher>,
    pub retries: u32,
}

impl Launch {
    /// Children started directly, as on one machine.
    pub const LOCAL: Launch = Launch {
        launcher: None,
        retries: 0,
    };

    /// `--launcher` and `--retries` as given.
    pub fn of(launcher: Option<&str>, retries: Option<u32>) -> Result<Launch, String> {
        Ok(Launch {
            launcher: launcher.map(Launcher::parse).transpose()?,
            retries: retries.unwrap_or(DEFAULT_RETRIES),
        })
    }
}

/// Words as the shell splits them: whitespace separates, '...' keeps
/// everything, "..." keeps everything but `\"`, `\\`, `\$` and `` \` ``,
/// and a backslash outside quotes keeps the next character. No variables,
/// globs or operators: the launcher is run, not a shell.
pub fn split(text: &str) -> Result<Vec<String>, String> {
    let mut words = Vec::new();
    let mut word: Option<String> = None;
    let mut chars = text.chars();
    while let Some(c) = chars.next() {
        match c {
            c if c.is_whitespace() => words.extend(word.take()),
            '\'' => {
                let w = word.get_or_insert_with(String::new);
                loop {
                    match chars.next() {
                        Some('\'') => break,
                        Some(c) => w.push(c),
                        None => return Err("a ' that is not closed".into()),
                    }
                }
            }
            '"' => {
                let w = word.get_or_insert_with(String::new);
                loop {
                    match chars.next() {
                        Some('"') => break,
                        Some('\\') => match chars.next() {
                            Some(c @ ('"' | '\\' | '$' | '`')) => w.push(c),
                            Some(c) => {
                                w.push('\\');
                                w.push(c);
                            }
                            None => return Err("a \" that is not closed".into()),
                        },
                        Some(c) => w.push(c),
                        None => return Err("a \" that is not closed".into()),
                    }
                }
            }
            '\\' => match chars.next() {
                Some(c) => word.get_or_insert_with(String::new).push(c),
                None => return Err("a \\ at the end, escaping nothing".into()),
            },
            c => word.get_or_insert_with(String::new).push(c),
        }
    }
    words.extend(word);
    Ok(words)
}

/// A word as the shell would quote it for `sh`: as it is when that is safe,
/// else in single quotes.
pub fn quote(word: &str) -> String {
    let safe = |c: char| c.is_ascii_alphanumeric() || "-_./=:,+@%^".contains(c);
    if !word.is_empty() && word.chars().all(safe) {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', r"'\''"))
    }
}

/// `name` as the shell finds it: a path if it has a `/`, else the first
/// executable file of that name in a folder of the PATH.
fn find_program(name: &str) -> Option<PathBuf> {
    if name.contains('/') {
        let p = Path::new(name);
        return is_executable(p).then(|| p.to_path_buf());
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|dir| dir.join(name))
        .find(|p| is_executable(p))
}

fn is_executable(p: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt;
    std::fs::metadata(p).is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_split_as_the_shell_splits_them() {
        let s = |t: &str| split(t).unwrap();
        assert_eq!(
            s("srun --exclusive -N1 -n1 -c1"),
            ["srun", "--exclusive", "-N1", "-n1", "-c1"]
        );
        assert_eq!(s("  a\t b  "), ["a", "b"]);
        assert_eq!(
            s(r#"ssh -o 'A B' "x \"y\" \z""#),
            ["ssh", "-o", "A B", r#"x "y" \z"#]
        );
        assert_eq!(s(r"a\ b c''d ''"), ["a b", "cd", ""]);
        assert!(s("").is_empty());
        assert!(split("a 'b").unwrap_err().contains("' that is not closed"));
        assert!(split("a \"b")
            .unwrap_err()
            .contains("\" that is not closed"));
        assert!(split("a \\").unwrap_err().contains("escaping nothing"));
    }

    #[test]
    fn quoting_gives_back_the_word() {
        for w in ["plain", "a b", "it's", "", "$HOME", "x=1,2"] {
            assert_eq!(split(&quote(w)).unwrap(), [w], "{w}");
        }
        assert_eq!(quote("gaits/tripod.gait"), "gaits/tripod.gait");
    }

    #[test]
    fn a_launcher_that_cannot_run_is_refused_by_name() {
        assert!(Launcher::parse("")
            .unwrap_err()
            .contains("no command in it"));
        assert!(Launcher::parse("no-such-launcher-here -n1")
            .unwrap_err()
            .contains("`no-such-launcher-here` is not a program on the PATH"));
        assert!(Launcher::parse("/no/such/srun")
            .unwrap_err()
            .contains("`/no/such/srun` is not an executable file"));
        assert!(Launcher::parse("sh -c 'x")
            .unwrap_err()
            .contains("' that is not closed"));
        let l = Launcher::parse("env A=1").unwrap();
        assert!(l.program.ends_with("env"), "{l:?}");
        assert_eq!(l.args, ["A=1"]);
    }
}
