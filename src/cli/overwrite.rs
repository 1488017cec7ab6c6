//! No silent overwrite: a command checks its output paths before its work ([`check_outputs`])
//! and refuses to replace the files a previous run wrote unless `--force` is given
//! (docs/testing.md, "Reliability"). `experiment --resume` and
//! `paper --resume` reuse their directory on purpose and skip this check.

use std::path::Path;

/// Checks the output files of a command before its work, the same way for every subcommand;
/// `outputs` pairs each file with what names it (`--out`, `--save`, "the episode table").
/// Refuses, in this order: a directory (or a path ending in a separator) in a file's place,
/// even with `force`; two outputs that are the same file; an existing file, unless `force`
/// ([`refuse_existing`]); a file that cannot be written ([`crate::fs::check_writable`]). Creates
/// nothing: the missing folders are made when the files are written.
pub(crate) fn check_outputs(outputs: &[(&str, &Path)], force: bool) -> anyhow::Result<()> {
    for (name, path) in outputs {
        let separator = path
            .as_os_str()
            .to_string_lossy()
            .ends_with(std::path::is_separator);
        if path.is_dir() || separator {
            anyhow::bail!(
                "{name} {} is a directory: give a file path (--force does not replace a directory)",
                path.display()
            );
        }
    }
    let same = |a: &Path, b: &Path| same_file(a) == same_file(b);
    for (i, (a, pa)) in outputs.iter().enumerate() {
        if let Some((b, _)) = outputs[i + 1..].iter().find(|(_, pb)| same(pa, pb)) {
            anyhow::bail!(
                "{a} and {b} are the same file {}: one would overwrite the other",
                pa.display()
            );
        }
    }
    let paths: Vec<&Path> = outputs.iter().map(|(_, p)| *p).collect();
    refuse_existing(&paths, force)?;
    for (name, path) in outputs {
        crate::fs::check_writable(path)
            .map_err(|e| anyhow::anyhow!("cannot write {name} {}: {e}", path.display()))?;
    }
    Ok(())
}

/// Checks an output directory (`export --out`) before the work: a file in its place is
/// refused, even with `force`; a directory holding one of `names` (a previous run's files) is
/// refused unless `force`.
pub fn check_output_dir(name: &str, dir: &Path, names: &[&str], force: bool) -> anyhow::Result<()> {
    if dir.exists() && !dir.is_dir() {
        anyhow::bail!("{name} {} is a file, not a directory", dir.display());
    }
    refuse_previous_run(dir, names, force, false)
}

// `path` as a comparable absolute path: its folder canonical when it exists.
fn same_file(path: &Path) -> std::path::PathBuf {
    let abs = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    match (abs.parent().map(std::fs::canonicalize), abs.file_name()) {
        (Some(Ok(dir)), Some(name)) => dir.join(name),
        _ => abs,
    }
}

/// Refuses, unless `force`, when one of `paths` already exists: the one-line error names the
/// first existing path and `--force`.
pub(crate) fn refuse_existing(paths: &[&Path], force: bool) -> anyhow::Result<()> {
    if force {
        return Ok(());
    }
    if let Some(p) = paths.iter().find(|p| p.exists()) {
        anyhow::bail!(
            "{} already exists (a previous run's output): --force overwrites it",
            p.display()
        );
    }
    Ok(())
}

/// Refuses, unless `force`, when the output directory `dir` holds one of `names` (a previous
/// run's files); `resume_hint` adds how to continue that run instead.
pub(crate) fn refuse_previous_run(
    dir: &Path,
    names: &[&str],
    force: bool,
    resume_hint: bool,
) -> anyhow::Result<()> {
    if force {
        return Ok(());
    }
    if let Some(p) = names.iter().map(|n| dir.join(n)).find(|p| p.exists()) {
        let resume = if resume_hint {
            ", --resume continues that run"
        } else {
            ""
        };
        anyhow::bail!(
            "{} holds a previous run's {}: --force overwrites it{resume}",
            dir.display(),
            p.file_name().unwrap_or_default().to_string_lossy()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{check_outputs, refuse_existing, refuse_previous_run};

    #[test]
    fn existing_outputs_are_refused_unless_forced() {
        let dir = std::env::temp_dir().join(format!("t2m_overwrite_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (old, new) = (dir.join("old.json"), dir.join("new.json"));
        std::fs::write(&old, b"{}").unwrap();
        refuse_existing(&[&new], false).unwrap();
        let e = refuse_existing(&[&new, &old], false)
            .unwrap_err()
            .to_string();
        assert!(e.contains("old.json") && e.contains("--force"), "{e}");
        refuse_existing(&[&old], true).unwrap();
        refuse_previous_run(&dir, &["results.json"], false, true).unwrap();
        let e = refuse_previous_run(&dir, &["results.json", "old.json"], false, true)
            .unwrap_err()
            .to_string();
        assert!(e.contains("old.json") && e.contains("--resume"), "{e}");
        refuse_previous_run(&dir, &["old.json"], true, false).unwrap();
        // a directory in a file's place is refused even with --force, twice the same file too.
        let e = check_outputs(&[("--out", &dir)], true)
            .unwrap_err()
            .to_string();
        assert!(e.contains("--out") && e.contains("is a directory"), "{e}");
        let again = dir.join(".").join("new.json");
        let e = check_outputs(&[("--out", &new), ("--save", &again)], true)
            .unwrap_err()
            .to_string();
        assert!(e.contains("--out and --save are the same file"), "{e}");
        check_outputs(&[("--out", &new), ("--save", &dir.join("n.rrd"))], false).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
