//! `gait sweep --plan N`: a sweep as a Slurm array job of N shards, one
//! array task a shard, as a script ready for `sbatch`. Each task writes
//! its shard's JSON lines to `PREFIX-I.jsonl.part` and renames it to
//! `PREFIX-I.jsonl` when the sweep ends, so that `gait compare
//! PREFIX-*.jsonl` never takes a shard still running (or killed) for a
//! whole one: it names it as missing.

use std::ffi::OsString;
use std::path::Path;

use super::launch::quote;

/// What the script is made of.
pub struct Plan<'a> {
    /// The `gait` binary (an absolute path: the nodes must see it there).
    pub exe: &'a Path,
    /// The folder the tasks run in (`--chdir`): the one the plan was made
    /// in, so that the sweep's relative paths mean the same.
    pub dir: &'a Path,
    /// `gait sweep`'s arguments but `--shard`, `--jobs` and `--json`.
    pub args: &'a [OsString],
    pub shards: usize,
    pub variants: usize,
    /// Each task's CPUs, and the children it runs at a time.
    pub cpus: usize,
    /// The outputs' names: `PREFIX-I.jsonl` for shard I.
    pub prefix: &'a str,
}

impl Plan<'_> {
    /// The sbatch script.
    pub fn script(&self) -> String {
        let q = |s: &std::ffi::OsStr| quote(&s.to_string_lossy());
        let n = self.shards;
        let per = self.variants.div_ceil(n);
        let mut cmd = q(self.exe.as_os_str()) + " sweep";
        for a in self.args {
            cmd += " ";
            cmd += &q(a);
        }
        let prefix = quote(self.prefix);
        format!(
            "#!/bin/sh\n\
             # `gait sweep --plan {n}`: {variants} variants in {n} shards (at most {per} each),\n\
             # one array task a shard, {cpus} child run(s) at a time in each.\n\
             # Submit:  sbatch THIS-FILE\n\
             # Merge:   gait compare {prefix}-*.jsonl   (when every task is done)\n\
             #SBATCH --job-name={job}\n\
             #SBATCH --array=0-{last}\n\
             #SBATCH --ntasks=1\n\
             #SBATCH --cpus-per-task={cpus}\n\
             #SBATCH --chdir={dir}\n\
             #SBATCH --output={prefix}-%a.log\n\
             set -u\n\
             out={prefix}-\"$SLURM_ARRAY_TASK_ID\".jsonl\n\
             status=0\n\
             {cmd} --shard \"$SLURM_ARRAY_TASK_ID/{n}\" --jobs \"${{SLURM_CPUS_PER_TASK:-{cpus}}}\" --json \\\n    \
             > \"$out.part\" || status=$?\n\
             # Every variant's line, failed ones too; a shard cut short is named by the merge.\n\
             mv \"$out.part\" \"$out\"\n\
             exit \"$status\"\n",
            variants = self.variants,
            cpus = self.cpus,
            job = quote(&format!("gait-sweep-{}", self.prefix)),
            last = n - 1,
            dir = q(self.dir.as_os_str()),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_script_runs_each_shard_and_names_its_output() {
        let args: Vec<OsString> = ["gaits/tripod.gait", "--vary", "kx=0.1,0.2", "--set", "a b"]
            .iter()
            .map(OsString::from)
            .collect();
        let s = Plan {
            exe: Path::new("/opt/gait/bin/gait"),
            dir: Path::new("/home/me/walks"),
            args: &args,
            shards: 4,
            variants: 10,
            cpus: 2,
            prefix: "tripod-0123abcd",
        }
        .script();
        assert!(s.starts_with("#!/bin/sh\n"), "{s}");
        assert!(
            s.contains("10 variants in 4 shards (at most 3 each)"),
            "{s}"
        );
        assert!(s.contains("\n#SBATCH --array=0-3\n"), "{s}");
        assert!(s.contains("\n#SBATCH --cpus-per-task=2\n"), "{s}");
        assert!(s.contains("\n#SBATCH --chdir=/home/me/walks\n"), "{s}");
        assert!(
            s.contains(
                "/opt/gait/bin/gait sweep gaits/tripod.gait --vary kx=0.1,0.2 --set 'a b' \
                 --shard \"$SLURM_ARRAY_TASK_ID/4\" --jobs \"${SLURM_CPUS_PER_TASK:-2}\" --json"
            ),
            "{s}"
        );
        assert!(
            s.contains("mv \"$out.part\" \"$out\"\nexit \"$status\"\n"),
            "{s}"
        );
        assert!(s.contains("gait compare tripod-0123abcd-*.jsonl"), "{s}");
    }
}
