//! No silent overwrite: `design`, `train`, `experiment`, `refit` and `export` refuse to replace a
//! previous run's files unless `--force` (one line naming the path and the flag); `--resume`
//! reuses an experiment's directory; two shards given one `--out` are refused.

use crate::common::{bin, ok, words};
use std::path::{Path, PathBuf};
use std::process::Command;

// run a command that must fail with one line naming `path` and `flag`; returns the line.
fn refused(c: &mut Command, path: &Path, flag: &str) -> String {
    let o = c.output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr).trim().to_string();
    assert_eq!(o.status.code(), Some(1), "{c:?}: {err}");
    assert_eq!(err.lines().count(), 1, "not one line: {err}");
    assert!(
        err.contains(&*path.to_string_lossy()) && err.contains(flag),
        "{err} does not name {} and {flag}",
        path.display()
    );
    err
}

// the text of every file in `paths`, to see that a refused run left them alone.
fn contents(paths: &[PathBuf]) -> Vec<Vec<u8>> {
    paths.iter().map(|p| std::fs::read(p).unwrap()).collect()
}

#[test]
fn design_refuses_to_replace_a_previous_result_unless_forced() {
    let dir = crate::common::scratch_dir("no_overwrite_design");
    let out = dir.join("r.json");
    let design = |extra: &[&str]| {
        let mut c = bin();
        c.args(["design", "--scenario", "flip-box", "--max-iter", "1"])
            .args(["--quiet", "--out"])
            .arg(&out)
            .args(extra);
        c
    };
    ok(&mut design(&[]));
    let files = vec![
        out.clone(),
        dir.join("r.episodes.csv"),
        dir.join("r.loss.png"),
    ];
    let before = contents(&files);
    refused(&mut design(&["--seed", "2"]), &out, "--force");
    assert_eq!(contents(&files), before, "a refused run changed the files");
    // the report files alone are previous outputs too.
    std::fs::remove_file(&out).unwrap();
    refused(&mut design(&[]), &files[1], "--force");
    ok(&mut design(&["--force", "--seed", "2"]));
    assert_ne!(contents(&files), before);
    #[cfg(feature = "rerun")]
    {
        let rrd = dir.join("old.rrd");
        std::fs::write(&rrd, b"a previous recording").unwrap();
        let other = dir.join("other.json");
        let mut c = bin();
        c.args(["design", "--scenario", "flip-box", "--max-iter", "1"])
            .args(["--quiet", "--no-report", "--out"])
            .arg(&other)
            .arg("--save")
            .arg(&rrd);
        refused(&mut c, &rrd, "--force");
        assert_eq!(std::fs::read(&rrd).unwrap(), b"a previous recording");
        assert!(!other.exists());
    }
}

// a one-task curves run of diffhand at one iteration into `out`.
fn curves(out: &Path, extra: &[&str]) -> Command {
    let mut c = bin();
    c.args(words("experiment curves --scenario flip-box --tasks 2"))
        .args(words("--max-iter 1 --methods diffhand --quiet --out"))
        .arg(out)
        .args(extra);
    c
}

#[test]
fn an_experiment_directory_is_reused_by_resume_or_force_only() {
    let dir = crate::common::scratch_dir("no_overwrite_experiment");
    let out = dir.join("curves");
    ok(&mut curves(&out, &[]));
    let results = out.join("results.json");
    let before = std::fs::read(&results).unwrap();
    let e = refused(&mut curves(&out, &[]), &results, "--force");
    assert!(e.contains("--resume"), "{e}");
    assert_eq!(std::fs::read(&results).unwrap(), before);
    ok(&mut curves(&out, &["--resume"]));
    ok(&mut curves(&out, &["--force"]));
    // merge, mapping and paper refuse a previous run's directory too.
    let merged = dir.join("merged");
    let merge = || {
        let mut c = bin();
        c.args(["experiment", "merge"])
            .arg(&out)
            .arg("--out")
            .arg(&merged);
        c
    };
    ok(&mut merge());
    refused(&mut merge(), &merged, "--force");
    ok(merge().arg("--force"));
    let mapping = dir.join("mapping");
    let sweep = || {
        let mut c = bin();
        c.args(words("experiment mapping --scenario flip-box --feature c"))
            .args(["--points", "2", "--out"])
            .arg(&mapping);
        c
    };
    ok(&mut sweep());
    refused(&mut sweep(), &mapping, "--force");
    ok(sweep().arg("--force"));
    let paper = dir.join("paper");
    std::fs::create_dir_all(&paper).unwrap();
    std::fs::write(paper.join("summary.md"), "# a previous paper run\n").unwrap();
    let e = refused(
        bin()
            .args(["experiment", "paper", "--curves-tasks", "1", "--out"])
            .arg(&paper),
        &paper,
        "--force",
    );
    assert!(e.contains("--resume"), "{e}");
}

#[test]
fn two_shards_given_one_out_are_refused() {
    let dir = crate::common::scratch_dir("no_overwrite_shards");
    let out = dir.join("shards");
    ok(&mut curves(&out, &["--shard", "0/2"]));
    let results = out.join("results.json");
    let before = std::fs::read(&results).unwrap();
    // the other shard into the same directory.
    let e = refused(&mut curves(&out, &["--shard", "1/2"]), &results, "--out");
    assert!(e.contains("shard 0/2") && e.contains("shard 1/2"), "{e}");
    // the same shard of another experiment (another seed).
    let e = refused(
        &mut curves(&out, &["--shard", "0/2", "--seed", "4", "--resume"]),
        &results,
        "--out",
    );
    assert!(e.contains("seed"), "{e}");
    assert_eq!(std::fs::read(&results).unwrap(), before);
    // the same shard while another run writes there (its lock, held by a live process: this one).
    let lock = out.join(task2morph::experiment::LOCK_FILE);
    std::fs::write(&lock, std::process::id().to_string()).unwrap();
    let e = refused(
        &mut curves(&out, &["--shard", "0/2", "--resume"]),
        &out,
        "--out",
    );
    assert!(e.contains("another run"), "{e}");
    // a lock left by a killed run is taken over; a finished run leaves none.
    std::fs::write(&lock, "4294967290").unwrap();
    ok(&mut curves(&out, &["--shard", "0/2", "--resume"]));
    assert!(!lock.exists());
}

#[test]
fn refit_and_export_refuse_to_replace_their_outputs_unless_forced() {
    let dir = crate::common::scratch_dir("no_overwrite_refit_export");
    let model = dir.join("ensemble.json");
    let log = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models/flip_box.online.train.csv");
    let refit = || {
        let mut c = bin();
        c.args(["refit", "--scenario", "flip-box", "--from"])
            .arg(&log)
            .args(words("--members 1 --max-epochs 2 --hidden 4 --out"))
            .arg(&model);
        c
    };
    ok(&mut refit());
    let before = std::fs::read(&model).unwrap();
    refused(&mut refit(), &model, "--force");
    assert_eq!(std::fs::read(&model).unwrap(), before);
    ok(refit().arg("--force"));
    let export_dir = dir.join("export");
    let export = || {
        let mut c = bin();
        c.args(["export", "--morph", "1,1,1,1,1,1,1,1,1", "--out"])
            .arg(&export_dir);
        c
    };
    ok(&mut export());
    refused(&mut export(), &export_dir, "--force");
    ok(export().arg("--force"));
}

#[test]
fn train_refuses_to_replace_a_model_and_its_log_unless_forced() {
    let dir = crate::common::scratch_dir("no_overwrite_train");
    let model = dir.join("m.json");
    let train = || {
        let mut c = bin();
        c.args(words(
            "train --scenario flip-box --tasks 1 --max-iter 1 --quiet --out",
        ))
        .arg(&model);
        c
    };
    ok(&mut train());
    let files = vec![
        model.clone(),
        dir.join("m.train.csv"),
        dir.join("m.train.png"),
    ];
    let before = contents(&files);
    refused(&mut train(), &model, "--force");
    std::fs::remove_file(&model).unwrap();
    // the log alone is a previous run's output too.
    refused(&mut train(), &files[1], "--force");
    assert_eq!(contents(&files[1..]), before[1..]);
    ok(train().arg("--force"));
    assert!(model.exists());
}

#[test]
fn output_paths_are_checked_before_the_work_the_same_way_everywhere() {
    let dir = crate::common::scratch_dir("no_overwrite_paths");
    let design = |out: &Path, extra: &[&str]| {
        let mut c = bin();
        c.args(["design", "--scenario", "flip-box", "--max-iter", "1"])
            .args(["--quiet", "--out"])
            .arg(out)
            .args(extra);
        c
    };
    // a directory in a file's place: refused at once, with --force too, naming the directory.
    let rdir = dir.join("rdir");
    std::fs::create_dir_all(&rdir).unwrap();
    for extra in [&[][..], &["--force"]] {
        let e = refused(&mut design(&rdir, extra), &rdir, "--out");
        assert!(
            e.contains("is a directory") && !e.contains("overwrites it"),
            "{e}"
        );
    }
    let slash = PathBuf::from(format!("{}/fresh/", dir.display()));
    let e = refused(&mut design(&slash, &[]), &dir.join("fresh"), "--out");
    assert!(e.contains("is a directory"), "{e}");
    assert!(!dir.join("fresh").exists(), "a refused run made a folder");
    // train and refit say the same about a directory.
    let e = refused(
        bin()
            .args(words("train --scenario flip-box --tasks 1 --out"))
            .arg(&rdir),
        &rdir,
        "--out",
    );
    assert!(e.contains("is a directory"), "{e}");
    // export's --out is a directory: a file there is refused.
    let file = dir.join("a_file");
    std::fs::write(&file, b"x").unwrap();
    let e = refused(
        bin()
            .args(words("export --morph 1,1,1,1,1,1,1,1,1 --out"))
            .arg(&file),
        &file,
        "--out",
    );
    assert!(e.contains("is a file"), "{e}");
    #[cfg(feature = "rerun")]
    {
        // the recording and the result in one file: refused, nothing made.
        let same = dir.join("new").join("s.json");
        let e = refused(
            &mut design(&same, &["--no-report", "--save", same.to_str().unwrap()]),
            &same,
            "--save",
        );
        assert!(e.contains("same file"), "{e}");
        assert!(!dir.join("new").exists(), "a refused run made a folder");
        // --save into a missing folder is made as --out's is, and named in "wrote ...".
        let rrd = dir.join("recordings").join("x.rrd");
        let o = ok(&mut design(
            &dir.join("runs").join("r.json"),
            &["--no-report", "--save", rrd.to_str().unwrap()],
        ));
        assert!(rrd.is_file());
        let line = String::from_utf8_lossy(&o.stderr);
        assert!(line.contains("x.rrd"), "{line}");
    }
}
