//! `gait sweep`'s fingerprint and `--plan`: what decides a sweep's
//! results, and the sbatch array script for its shards.

use std::path::Path;

use super::common::{plural, print};
use crate::batch::child;
use crate::{errln, Error};

/// What decides a sweep's results, for its fingerprint and its plan.
pub(super) struct SweepSource<'a> {
    pub(super) file: &'a Path,
    pub(super) axes: &'a [crate::batch::sweep::Axis],
    pub(super) set: &'a [String],
    pub(super) robot: Option<&'a Path>,
    pub(super) world: Option<&'a Path>,
    pub(super) imu_sim: bool,
}

impl SweepSource<'_> {
    /// The sweep's fingerprint: the texts of the gait file, the robot and
    /// the world, every variant's settings, the `--set`s and `--imu`.
    pub(super) fn fingerprint(&self) -> Result<String, Error> {
        let read = |p: &Path| std::fs::read(p).map_err(|e| Error::file(p, e.into()));
        let text = read(self.file)?;
        let robot = self.robot.map(read).transpose()?.unwrap_or_default();
        let world = self.world.map(read).transpose()?.unwrap_or_default();
        let axes: Vec<String> = self.axes.iter().map(axis_arg).collect();
        let (axes, set) = (axes.join("\n"), self.set.join("\n"));
        let imu: &[u8] = if self.imu_sim { b"sim" } else { b"none" };
        Ok(crate::batch::sweep::fingerprint(&[
            &text,
            &robot,
            &world,
            axes.as_bytes(),
            set.as_bytes(),
            imu,
        ]))
    }

    /// `gait sweep`'s arguments for this sweep, but `--shard`, `--jobs`
    /// and `--json` (a range given as its list of values: the same variants).
    fn args(&self) -> Vec<std::ffi::OsString> {
        let mut a: Vec<std::ffi::OsString> = vec![self.file.into()];
        for axis in self.axes {
            a.extend(["--vary".into(), axis_arg(axis).into()]);
        }
        for s in self.set {
            a.extend(["--set".into(), s.into()]);
        }
        for (flag, p) in [("--robot", self.robot), ("--world", self.world)] {
            if let Some(p) = p {
                a.extend([flag.into(), p.into()]);
            }
        }
        if self.imu_sim {
            a.extend(["--imu".into(), "sim".into()]);
        }
        a
    }
}

/// `NAME=V1,V2,...`: an axis as `--vary` takes it.
fn axis_arg(a: &crate::batch::sweep::Axis) -> String {
    format!("{}={}", a.name, a.values.join(","))
}

/// `--plan N`: the sbatch script on stdout, the count on stderr.
fn print_plan(
    source: &SweepSource<'_>,
    id: &str,
    shards: usize,
    variants: usize,
    cpus: usize,
) -> Result<(), Error> {
    let exe = child::this_binary()?;
    let dir = std::env::current_dir().map_err(|e| Error::file(Path::new("."), e.into()))?;
    let stem = source
        .file
        .file_stem()
        .map_or("sweep".into(), |s| s.to_string_lossy());
    let prefix = format!("{stem}-{}", &id[..8]);
    let args = source.args();
    let script = crate::batch::plan::Plan {
        exe: &exe,
        dir: &dir,
        args: &args,
        shards,
        variants,
        cpus,
        prefix: &prefix,
    }
    .script();
    print(&script)?;
    errln!(
        "{}: {} in {} ({} CPU{} a task): sbatch the script, then gait compare {prefix}-*.jsonl",
        source.file.display(),
        plural(variants, "variant"),
        plural(shards, "shard"),
        cpus,
        if cpus == 1 { "" } else { "s" }
    );
    Ok(())
}

/// `--plan N`, once the variants are checked: N at most their count (a
/// shard of none would write no line, which the merge refuses as empty).
pub(super) fn plan(
    source: &SweepSource<'_>,
    id: &str,
    shards: usize,
    variants: usize,
    jobs: usize,
) -> Result<(), Error> {
    if shards > variants {
        return Err(Error::Usage(format!(
            "--plan {shards}: the sweep has {}: give at most that many shards",
            plural(variants, "variant")
        )));
    }
    print_plan(source, id, shards, variants, jobs)
}
