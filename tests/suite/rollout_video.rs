//! `design --video`: the best rollout as a looping animated GIF (issue 35 §3), run as the README
//! types it, decoded frame by frame: the asked size, one frame per 1/25 s of the rollout, the
//! finger visible and moving; an existing file kept without `--force`; a bad size one line.

use crate::common::{bin, scratch_dir, words};

// the frames of a GIF as RGBA, and its size.
fn decode(path: &std::path::Path) -> (u16, u16, Vec<Vec<u8>>) {
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut d = options
        .read_info(std::fs::File::open(path).unwrap())
        .unwrap();
    let (w, h) = (d.width(), d.height());
    let mut frames = Vec::new();
    while let Some(f) = d.read_next_frame().unwrap() {
        assert_eq!((f.width, f.height), (w, h), "every frame is whole");
        assert_eq!(f.delay, 4, "25 frames per second");
        frames.push(f.buffer.to_vec());
    }
    (w, h, frames)
}

// pixels of `rgba` that differ from its top-left (background) pixel by more than a little.
fn drawn_pixels(rgba: &[u8]) -> usize {
    let bg = &rgba[..3];
    rgba.chunks_exact(4)
        .filter(|p| p[..3].iter().zip(bg).any(|(a, b)| a.abs_diff(*b) > 24))
        .count()
}

#[test]
fn the_readme_video_line_writes_a_moving_looping_gif() {
    let dir = scratch_dir("video");
    let line = "design --scenario flip-box --max-iter 5 --out short.json --video rollout.gif";
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    assert!(
        readme.contains(&format!("task2morph {line}\n")),
        "the README's line"
    );
    let o = bin().current_dir(&dir).args(words(line)).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let said = String::from_utf8_lossy(&o.stderr);
    assert!(said.contains("the video rollout.gif"), "{said}");
    let (w, h, frames) = decode(&dir.join("rollout.gif"));
    assert_eq!((w, h), (640, 400), "the default size");
    // Flip Box: 150 steps of 5 ms = 0.75 s, one frame per 40 ms from 0 and the last state.
    let result: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("short.json")).unwrap()).unwrap();
    assert!(result["best_loss"].as_f64().unwrap().is_finite());
    assert_eq!(
        frames.len(),
        20,
        "frames at 0, 0.04, ..., 0.72 s and 0.75 s"
    );
    assert!(said.contains("20 frames"), "{said}");
    let area = usize::from(w) * usize::from(h);
    for (k, f) in frames.iter().enumerate() {
        let drawn = drawn_pixels(f);
        assert!(
            drawn > area / 20 && drawn < area * 9 / 10,
            "frame {k}: {drawn} of {area} pixels drawn"
        );
    }
    let moved = frames[0]
        .chunks_exact(4)
        .zip(frames.last().unwrap().chunks_exact(4))
        .filter(|(a, b)| a != b)
        .count();
    assert!(moved > 200, "the finger moves: {moved} pixels changed");
    // The same line again keeps the first run's files.
    let o = bin().current_dir(&dir).args(words(line)).output().unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("--force"), "{e}");
}

#[test]
fn a_bad_video_size_is_one_line_naming_it() {
    let dir = scratch_dir("video_bad");
    for (size, says) in [("640", "WIDTHxHEIGHT"), ("8x8", "outside 16..=4096")] {
        let o = bin()
            .current_dir(&dir)
            .args(words(
                "design --scenario flip-box --max-iter 1 --out r.json --video v.gif",
            ))
            .args(["--video-size", size])
            .output()
            .unwrap();
        assert!(!o.status.success());
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(
            e.contains("--video-size") && e.contains(says),
            "{size}: {e}"
        );
        assert!(!dir.join("r.json").exists() && !dir.join("v.gif").exists());
    }
    let o = bin()
        .current_dir(&dir)
        .args(words(
            "design --scenario flip-box --max-iter 1 --out r.json --video-size 320x200",
        ))
        .output()
        .unwrap();
    assert!(!o.status.success(), "--video-size needs --video");
}
