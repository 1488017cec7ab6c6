//! No silent overwrite: a command refuses to replace the files a previous run wrote unless
//! `--force` is given (docs/testing.md, "Reliability"). `experiment --resume` and
//! `paper --resume` reuse their directory on purpose and skip this check.

use std::path::Path;

/// Refuses, unless `force`, when one of `paths` already exists: the one-line error names the
/// first existing path and `--force`.
pub fn refuse_existing(paths: &[&Path], force: bool) -> anyhow::Result<()> {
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
pub fn refuse_previous_run(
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
    use super::{refuse_existing, refuse_previous_run};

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
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
