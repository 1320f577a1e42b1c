//! A run killed with SIGKILL, or stopped by SIGINT or SIGTERM, resumes to
//! the same bytes.

use std::time::{Duration, Instant};

use aerate::io;

use crate::*;

/// A long input made of the fixture's three frames, repeated (the engine
/// does not care that it is not physical), so a run lasts long enough to
/// be killed in the middle.
fn long_input(name: &str, frames: i64) -> (TempDir, String) {
    // Its own folder per test: tests run in parallel.
    let dir = tmp(&format!("long-input-{name}"));
    for f in 1..=frames {
        let src = fixture().join(format!("ParticleData_Fluid_{}.bgeo", 39 + (f % 3)));
        std::fs::copy(src, dir.join(format!("w_{f:04}.bgeo"))).unwrap();
    }
    let pattern = format!("{}/w_####.bgeo", dir.display());
    (dir, pattern)
}

/// The arguments of a one-thread run of `input` into `dir`.
fn long_run_args(input: &str, dir: &Path) -> Vec<String> {
    [
        "run",
        "-q",
        "-i",
        input,
        "-o",
        &format!("{}/b_####.bgeo.gz", dir.display()),
        "--fps",
        "25",
        "--threads",
        "1",
    ]
    .map(str::to_owned)
    .to_vec()
}

/// Waits until `dir` holds `n` entries (at most 60 s): the run is under way.
fn wait_for_entries(dir: &Path, n: usize) {
    let start = Instant::now();
    while std::fs::read_dir(dir).unwrap().count() < n && start.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(2));
    }
}

#[test]
fn a_run_killed_with_sigkill_resumes_to_identical_outputs() {
    let (_input_dir, input) = long_input("sigkill", 150);
    let clean = tmp("clean");
    let args = |dir: &Path| long_run_args(&input, dir);
    run_ok(&args(&clean).iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(files(&clean).len(), 150);

    let killed = tmp("killed");
    let mut child = bin().args(args(&killed)).spawn().unwrap();
    wait_for_entries(&killed, 12);
    child.kill().unwrap(); // SIGKILL on Unix
    child.wait().unwrap();
    let partial = files(&killed).len();
    assert!(
        partial > 0 && partial < 150,
        "the run must be cut in the middle, it wrote {partial} of 150 frames"
    );
    // Every frame that exists is whole (a half-written one would not parse).
    for n in files(&killed) {
        io::read(&killed.join(&n)).unwrap_or_else(|e| panic!("{e}"));
    }
    let mut resumed = args(&killed);
    resumed.push("--resume".into());
    run_ok(&resumed.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(files(&killed), files(&clean));
    for n in files(&clean) {
        assert_eq!(
            std::fs::read(killed.join(&n)).unwrap(),
            std::fs::read(clean.join(&n)).unwrap(),
            "{n} differs after resume"
        );
    }
    // No temporary files are left.
    assert!(
        std::fs::read_dir(&killed).unwrap().all(|e| !e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .contains(".tmp-"))
    );
    // Resuming a finished run is a no-op that says so (without -q);
    // changed settings are refused.
    let loud: Vec<&str> = resumed
        .iter()
        .map(String::as_str)
        .filter(|a| *a != "-q")
        .collect();
    let again = run_ok(&loud);
    let said = String::from_utf8_lossy(&again.stderr);
    assert!(said.contains("written already"), "{said}");
    let mut changed = resumed.clone();
    changed.extend(["--seed".into(), "7".into()]);
    let e = run_err(&changed.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(e.contains("changed since the checkpoint"), "{e}");
    // ...and it says which.
    assert!(e.contains("seed 7 (was"), "{e}");
}

#[cfg(unix)]
#[test]
fn sigint_and_sigterm_stop_between_frames_and_leave_no_temporary() {
    let (_input_dir, input) = long_input("signals", 150);
    let args = |dir: &Path| long_run_args(&input, dir);
    let clean = tmp("signal-clean");
    run_ok(&args(&clean).iter().map(String::as_str).collect::<Vec<_>>());
    for signal in ["INT", "TERM"] {
        let out = tmp(&format!("signal-{signal}"));
        let child = bin()
            .args(args(&out))
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        wait_for_entries(&out, 12);
        let killed = std::process::Command::new("kill")
            .args([format!("-{signal}"), child.id().to_string()])
            .status()
            .unwrap();
        assert!(killed.success());
        let done = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&done.stderr);
        assert_eq!(done.status.code(), Some(130), "SIG{signal}: {err}");
        assert!(
            err.contains("interrupted") && err.contains("--resume"),
            "{err}"
        );
        let partial = files(&out).len();
        assert!(
            partial > 0 && partial < 150,
            "SIG{signal}: {partial} frames"
        );
        // Nothing half-written, nothing temporary.
        let names: Vec<String> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert!(names.iter().all(|n| !n.contains(".tmp-")), "{names:?}");
        for n in files(&out) {
            io::read(&out.join(&n)).unwrap_or_else(|e| panic!("{n}: {e}"));
        }
        let mut resumed = args(&out);
        resumed.push("--resume".into());
        run_ok(&resumed.iter().map(String::as_str).collect::<Vec<_>>());
        for n in files(&clean) {
            assert_eq!(
                std::fs::read(out.join(&n)).unwrap(),
                std::fs::read(clean.join(&n)).unwrap(),
                "SIG{signal}: {n} differs after resume"
            );
        }
    }
}

#[test]
fn a_resume_refuses_input_frames_that_changed() {
    let dir = tmp("resume-changed");
    for f in [39, 40, 41] {
        std::fs::copy(
            fixture().join(format!("ParticleData_Fluid_{f}.bgeo")),
            dir.join(format!("w_{f}.bgeo")),
        )
        .unwrap();
    }
    let i = format!("{}/w_{{}}.bgeo", dir.display());
    let o = format!("{}/out/b_####.bgeo", dir.display());
    run_ok(&["run", "-q", "-i", &i, "-o", &o]);
    // Frame 40 is replaced by another frame's file: the bubbles saved were
    // made from the old one.
    let original = std::fs::read(dir.join("w_40.bgeo")).unwrap();
    std::fs::copy(dir.join("w_41.bgeo"), dir.join("w_40.bgeo")).unwrap();
    let e = run_err(&["run", "-q", "-i", &i, "-o", &o, "--resume"]);
    assert!(e.contains("frame 40") && e.contains("changed"), "{e}");
    assert!(e.contains("hint:"), "{e}");
    // Put back as it was, the resume goes on (nothing is left to do).
    std::fs::write(dir.join("w_40.bgeo"), original).unwrap();
    run_ok(&["run", "-q", "-i", &i, "-o", &o, "--resume"]);
}

#[test]
fn a_checkpoint_of_another_aerate_is_named_not_called_damaged() {
    let dir = tmp("resume-version");
    let i = format!("{}/ParticleData_Fluid_{{}}.bgeo", fixture().display());
    let o = format!("{}/b_####.bgeo", dir.display());
    run_ok(&["run", "-q", "-i", &i, "-o", &o]);
    let checkpoint = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.to_string_lossy().ends_with(".aerate-resume"))
        .expect("a checkpoint");
    // The magic's version, as the aerate before v4 (its XXH3 fingerprint)
    // wrote it: refused, with the way out.
    let mut bytes = std::fs::read(&checkpoint).unwrap();
    assert!(bytes.starts_with(b"aerate-resume-v4"));
    let ours = bytes[15];
    bytes[15] = b'3';
    std::fs::write(&checkpoint, &bytes).unwrap();
    let e = run_err(&["run", "-q", "-i", &i, "-o", &o, "--resume"]);
    assert!(
        e.contains("format v3") && e.contains("another version of aerate"),
        "{e}"
    );
    assert!(
        !e.contains("damaged") && e.contains("without --resume"),
        "{e}"
    );
    // Damaged elsewhere, it is damaged.
    bytes[15] = ours;
    let at = bytes.len() / 2;
    bytes[at] ^= 0x40;
    std::fs::write(&checkpoint, &bytes).unwrap();
    let e = run_err(&["run", "-q", "-i", &i, "-o", &o, "--resume"]);
    assert!(e.contains("damaged checkpoint"), "{e}");
}

#[test]
fn two_outputs_in_one_folder_keep_two_checkpoints() {
    // `b_####.vtk` and `b_####.ply` side by side are two runs: each resumes
    // from its own checkpoint.
    let dir = tmp("two-checkpoints");
    let i = format!("{}/ParticleData_Fluid_{{}}.bgeo", fixture().display());
    for ext in ["vtk", "ply"] {
        let o = format!("{}/b_####.{ext}", dir.display());
        run_ok(&["run", "-q", "-i", &i, "-o", &o]);
    }
    for ext in ["vtk", "ply"] {
        let o = format!("{}/b_####.{ext}", dir.display());
        run_ok(&["run", "-q", "-i", &i, "-o", &o, "--resume"]);
    }
    let hidden = std::fs::read_dir(&dir)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .ends_with(".aerate-resume")
        })
        .count();
    assert_eq!(hidden, 2);
}

/// A pool with a cavity (a ball of air) whose chimney to the surface is open
/// at frames 1 and 2 and closed from frame 3: its air is trapped at frame 3
/// and stays enclosed after.
fn cavity_cache(dir: &Path) -> String {
    use aerate::io::{Format, PointCloud};
    let s = 0.02f32;
    for f in 1..=8 {
        let mut c = PointCloud::default();
        for i in 0..30 {
            for j in 0..20 {
                for k in 0..30 {
                    let p = [i as f32 + 0.5, j as f32 + 0.5, k as f32 + 0.5].map(|x| x * s);
                    let (dx, dy, dz) = (p[0] - 0.3, p[1] - 0.2, p[2] - 0.3);
                    let ball = dx * dx + dy * dy + dz * dz < 0.1 * 0.1;
                    let chimney = f <= 2 && dy > 0.0 && dx * dx + dz * dz < 0.05 * 0.05;
                    if !(ball || chimney) {
                        c.positions.push(p);
                    }
                }
            }
        }
        let n = c.positions.len();
        c.push_float("v", 3, vec![0.0; 3 * n]);
        io::write(&dir.join(format!("w_{f:04}.csv")), Format::Csv, &c).unwrap();
    }
    format!("{}/w_####.csv", dir.display())
}

#[test]
fn a_resumed_run_does_not_trap_a_pocket_again() {
    let input_dir = tmp("cavity-input");
    let input = cavity_cache(&input_dir);
    let args = |dir: &Path| {
        vec![
            "run".to_owned(),
            "-q".into(),
            "-i".into(),
            input.clone(),
            "-o".into(),
            format!("{}/b_####.bgeo", dir.display()),
            "--bounds".into(),
            "0,0,0,0.6,0.6,0.6".into(),
            "--stats".into(),
            format!("{}/stats.csv", dir.display()),
        ]
    };
    let clean = tmp("cavity-clean");
    run_ok(&args(&clean).iter().map(String::as_str).collect::<Vec<_>>());
    // Births at frame 3 alone: the pocket stays closed after.
    let stats = std::fs::read_to_string(clean.join("stats.csv")).unwrap();
    let emitted: Vec<u64> = stats
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(2).unwrap().parse().unwrap())
        .collect();
    assert!(emitted[2] > 0, "{emitted:?}");
    assert_eq!(emitted.iter().sum::<u64>(), emitted[2], "{emitted:?}");
    // Stopped by a damaged frame 6, then resumed with it mended.
    let cut = tmp("cavity-cut");
    let six = input_dir.join("w_0006.csv");
    let good = std::fs::read(&six).unwrap();
    std::fs::write(&six, b"x,y,z\n1,2\n").unwrap();
    let out = bin().args(args(&cut)).output().unwrap();
    assert!(!out.status.success());
    assert_eq!(
        files(&cut).iter().filter(|f| f.ends_with(".bgeo")).count(),
        5
    );
    std::fs::write(&six, good).unwrap();
    let mut resume = args(&cut);
    resume.push("--resume".into());
    run_ok(&resume.iter().map(String::as_str).collect::<Vec<_>>());
    for f in 1..=8 {
        let name = format!("b_{f:04}.bgeo");
        assert_eq!(
            std::fs::read(clean.join(&name)).unwrap(),
            std::fs::read(cut.join(&name)).unwrap(),
            "{name} differs after the resume"
        );
    }
}

#[test]
fn a_one_file_usd_stage_killed_midway_resumes_to_the_same_bytes() {
    // `-o bubbles.usda`: its frames go to a hidden folder beside it as the
    // run goes, and are joined at the end; a run killed midway leaves no
    // stage, and its resume joins the same bytes as a clean run.
    let (_input_dir, input) = long_input("usd", 150);
    let args = |dir: &Path| {
        let mut a = long_run_args(&input, dir);
        a[5] = format!("{}/bubbles.usda", dir.display());
        a
    };
    let clean = tmp("usd-clean");
    run_ok(&args(&clean).iter().map(String::as_str).collect::<Vec<_>>());
    let stage = std::fs::read_to_string(clean.join("bubbles.usda")).unwrap();
    assert!(stage.contains("    startTimeCode = 1\n    timeCodesPerSecond = 25.0"));
    assert!(stage.contains("    endTimeCode = 150\n"));
    assert!(stage.contains("    point3f[] points.timeSamples = {\n        1: ["));
    assert!(stage.contains("\n        150: ["));
    let killed = tmp("usd-killed");
    let frames = killed.join(".bubbles.usda.frames");
    let mut child = bin().args(args(&killed)).spawn().unwrap();
    let start = Instant::now();
    while !frames.exists() && start.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(2));
    }
    wait_for_entries(&frames, 12);
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        !killed.join("bubbles.usda").exists(),
        "the run was cut before its end"
    );
    let mut resumed = args(&killed);
    resumed.push("--resume".into());
    run_ok(&resumed.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(
        std::fs::read_to_string(killed.join("bubbles.usda")).unwrap(),
        stage
    );
    // Nothing of the join is left beside the stage and its frames.
    let mut left: Vec<String> = std::fs::read_dir(&killed)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    left.sort();
    assert_eq!(left, [".bubbles.usda.frames", "bubbles.usda"], "{left:?}");
}
