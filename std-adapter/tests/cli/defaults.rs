//! The defaults that follow from the water: taken from the whole sequence,
//! the same for a part of a run as for the whole, and warnings
//! when a setting makes no voxel, or far too many, trap air.

use aerate::io::{self, Format, PointCloud};

use crate::*;

/// The number after `label` in aerate run's opening lines.
fn reported(stderr: &str, label: &str) -> f32 {
    let at = stderr
        .find(label)
        .unwrap_or_else(|| panic!("no `{label}` in:\n{stderr}"));
    let rest = &stderr[at + label.len()..];
    let end = rest.find([' ', ',', '\n']).unwrap_or(rest.len());
    rest[..end]
        .parse()
        .unwrap_or_else(|_| panic!("`{label}` in:\n{stderr}"))
}

/// A sequence whose first frames are a lattice of 0.04 m that then settles
/// to 0.8 of its volume (as SPH fills start), with a pocket of air under a
/// slab, written as CSV frames 1..=8.
fn settling_cache(dir: &std::path::Path) -> String {
    for f in 1..=8 {
        let squeeze = if f <= 2 { 1.0 } else { 0.8f32.cbrt() };
        let mut c = PointCloud::default();
        let mut v = Vec::new();
        for i in 0..30 {
            for k in 0..20 {
                for j in (0..5).chain(9..16) {
                    let p = [i as f32, j as f32, k as f32].map(|x| x * 0.04 * squeeze);
                    c.positions.push(p);
                    v.extend([0.0f32, -0.01 * f as f32, 0.0]);
                }
            }
        }
        c.push_float("v", 3, v);
        io::write(&dir.join(format!("w_{f:04}.csv")), Format::Csv, &c).unwrap();
    }
    format!("{}/w_####.csv", dir.display())
}

#[test]
fn a_part_of_a_run_picks_the_defaults_of_the_whole_run() {
    let dir = tmp("defaults-part");
    let input = settling_cache(&dir);
    let run = |frames: &str| {
        let out = bin()
            .args([
                "run",
                "-i",
                &input,
                "-o",
                &format!("{}/o{frames}/b_####.bgeo", dir.display()),
            ])
            .args(["--fps", "24", "--frames", frames])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let (whole, part) = (run("1-8"), run("5-8"));
    let spacing = reported(&whole, "particle spacing ");
    assert_eq!(
        spacing,
        reported(&part, "particle spacing "),
        "{whole}\n{part}"
    );
    assert_eq!(
        reported(&whole, "cell size "),
        reported(&part, "cell size ")
    );
    // Measured on the first frame of the whole sequence (the lattice).
    assert!((spacing - 0.04).abs() < 1e-4, "{spacing}");
}

#[test]
fn a_cell_size_alone_keeps_the_radii_of_the_spacing() {
    let dir = tmp("defaults-cell");
    let input = settling_cache(&dir);
    let o = format!("{}/b_####.bgeo", dir.display());
    let out = bin()
        .args(["run", "-i", &input, "-o", &o, "--cell-size", "0.1"])
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{e}");
    let spacing = reported(&e, "particle spacing ");
    assert_eq!(reported(&e, "cell size "), 0.1);
    assert_eq!(reported(&e, "radii "), spacing / 4.0, "{e}");
    assert_eq!(reported(&e, " to "), spacing, "{e}");
}

#[test]
fn a_cell_size_that_traps_no_air_is_named() {
    let dir = tmp("defaults-warn");
    let input = settling_cache(&dir);
    let warn = |cell: &str| {
        let o = format!("{}/c{cell}/b_####.bgeo", dir.display());
        let out = bin()
            .args(["run", "-q", "-i", &input, "-o", &o, "--cell-size", cell])
            .output()
            .unwrap();
        assert!(out.status.success());
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let huge = warn("5");
    assert!(huge.contains("no bubble was born"), "{huge}");
    assert!(huge.contains("hint:"), "{huge}");
    let fine = warn("0.07");
    assert!(!fine.contains("warning"), "{fine}");
}

#[test]
fn derive_velocity_says_when_it_keeps_the_files_velocities() {
    let dir = tmp("derive-note");
    let o = format!("{}/b_####.bgeo", dir.display());
    let out = bin()
        .args([
            "run",
            "-i",
            &fixture_pattern(),
            "-o",
            &o,
            "--derive-velocity",
        ])
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{e}");
    assert!(e.contains("--derive-velocity keeps them"), "{e}");
}

/// A pour written by code: a pool at rest and a column of water falling
/// along -`up` (`up` 1: y, 2: z) from frame 1, sampled at `fps`.
fn pour_cache(dir: &std::path::Path, up: usize, fps: f32) -> String {
    for f in 1..=4 {
        let t = f as f32 / fps;
        let mut c = PointCloud::default();
        let mut v = Vec::new();
        for i in 0..20 {
            for j in 0..20 {
                for k in 0..4 {
                    let mut p = [i as f32 * 0.04, j as f32 * 0.04, 0.0];
                    p[up] = k as f32 * 0.04;
                    p[3 - up] = j as f32 * 0.04;
                    c.positions.push(p);
                    v.extend([0.0f32; 3]);
                }
            }
        }
        for n in 0..300 {
            let mut p = [0.4, 0.4, 0.4];
            p[up] = 1.0 + n as f32 * 0.01 - 0.5 * 9.81 * t * t;
            c.positions.push(p);
            let mut vel = [0.0f32; 3];
            vel[up] = -9.81 * t;
            v.extend(vel);
        }
        c.push_float("v", 3, v);
        io::write(&dir.join(format!("w_{f:04}.csv")), Format::Csv, &c).unwrap();
    }
    format!("{}/w_####.csv", dir.display())
}

#[test]
fn the_up_axis_and_the_frame_rate_are_checked_against_the_fall() {
    let run = |input: &str, extra: &[&str]| {
        let dir = tmp("gravity-out");
        let o = format!("{}/b_####.bgeo", dir.display());
        let mut args = vec!["run", "-i", input, "-o", &o];
        args.extend_from_slice(extra);
        let out = bin().args(&args).output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    for fps in [24.0f32, 48.0] {
        let f = format!("{fps}");
        let (dy, dz) = (tmp(&format!("pour-y-{fps}")), tmp(&format!("pour-z-{fps}")));
        let y = pour_cache(&dy, 1, fps);
        let z = pour_cache(&dz, 2, fps);
        // The right flags: said, no warning.
        let ok = run(&y, &["--fps", &f]);
        assert!(ok.contains("water falls along -Y at 9.8"), "{ok}");
        assert!(
            !ok.contains("the up axis is") && !ok.contains("it would be 9.81"),
            "{ok}"
        );
        let ok = run(&z, &["--fps", &f, "--up", "z"]);
        assert!(ok.contains("water falls along -Z"), "{ok}");
        assert!(
            !ok.contains("the up axis is") && !ok.contains("it would be 9.81"),
            "{ok}"
        );
        // A Z-up cache with the default up axis: warned, never overridden.
        let wrong = run(&z, &["--fps", &f]);
        assert!(
            wrong.contains("but the up axis is Y (the default)"),
            "{wrong}"
        );
        assert!(wrong.contains("--up z"), "{wrong}");
        assert!(wrong.contains("up Y"), "{wrong}");
    }
    // A 48 fps cache read at 24 fps falls at half of g.
    let d48 = tmp("pour-y-48-again");
    let y48 = pour_cache(&d48, 1, 48.0);
    let slow = run(&y48, &["--fps", "24"]);
    assert!(slow.contains("at 48 fps it would be 9.81"), "{slow}");
    // 25 against 20 and 30 is told too (15%); 24 against 25 is not.
    let d25 = tmp("pour-y-25");
    let y25 = pour_cache(&d25, 1, 25.0);
    for (fps, warned) in [("20", true), ("30", true), ("24", false), ("25", false)] {
        let e = run(&y25, &["--fps", fps]);
        assert_eq!(
            e.contains("at 25 fps it would be 9.81"),
            warned,
            "--fps {fps}: {e}"
        );
    }
    // Centimetres given for metres: a hundredth of g, a units slip.
    let cm = run(&y25, &["--fps", "25", "--scale", "0.01"]);
    assert!(
        cm.contains("0.01x g, as if the units were off; at --scale 1 it would be 9.8"),
        "{cm}"
    );
    assert!(cm.contains("--scale 1 would make it 9.8"), "{cm}");
    assert!(!cm.contains("fps it would be"), "{cm}");
}

#[test]
fn the_dam_break_of_sph_a_falls_along_minus_y() {
    let Some(dir) = shared() else { return };
    let input = format!("{}/ParticleData_Fluid_{{}}.bgeo", dir.display());
    let out = tmp("gravity-sph-a");
    let o = format!("{}/b_####.bgeo", out.display());
    let run = bin()
        .args(["run", "-i", &input, "-o", &o, "--frames", "1-3"])
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{e}");
    // At 24 fps (the default) the column falls at 9.4 m/s^2: 25 fps, the
    // rate the cache was written at (its README), would make it 9.81. Close
    // enough for no warning; Y is up.
    assert!(e.contains("water falls along -Y at 9."), "{e}");
    assert!(e.contains("25 fps would make it 9.81"), "{e}");
    assert!(!e.contains("the up axis is"), "{e}");
}

#[test]
fn a_bubble_cap_that_bites_says_how_much_air_it_dropped() {
    // The fixture traps pockets of air; a cap of 5 bubbles drops most of
    // their births, and the run says so with the air's share. An unbitten
    // cap says nothing.
    let dir = tmp("cap-warn");
    let run = |cap: &str| {
        let o = format!("{}/m{cap}/b_####.bgeo", dir.display());
        let out = bin()
            .args(["run", "-q", "-i", &fixture_pattern(), "-o", &o])
            .args(["--max-bubbles", cap])
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&out.stderr).into_owned();
        assert!(out.status.success(), "{e}");
        e
    };
    let capped = run("5");
    assert!(
        capped.contains("--max-bubbles 5 was reached at"),
        "{capped}"
    );
    assert!(capped.contains("m^3 of air was not born ("), "{capped}");
    assert!(capped.contains("hint: raise --max-bubbles"), "{capped}");
    let free = run("1000000");
    assert!(!free.contains("--max-bubbles"), "{free}");
    // Sub-millimetre radii in the fixture's 8 cm pockets: a voxel's air
    // needs about 128,000 bubbles, so a budget of 20,000 bites at once,
    // and the run says how much of the air it dropped.
    let o = format!("{}/fine/b_####.bgeo", dir.display());
    let out = bin()
        .args(["run", "-q", "-i", &fixture_pattern(), "-o", &o])
        .args([
            "--radius-distribution",
            "spectrum",
            "--radius-min",
            "0.0001",
        ])
        .args(["--radius-max", "0.005", "--max-bubbles", "20000"])
        .args(["--separate", "false"])
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{e}");
    assert!(e.contains("--max-bubbles 20000 was reached at"), "{e}");
    let share: f64 = e
        .split("m^3 of air was not born (")
        .nth(1)
        .and_then(|t| t.split('%').next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("a share in {e}"));
    assert!(share > 50.0, "{e}");
}

/// A FLIP-like Z-up pour in `dir`, frames `frames` at 24 fps: a pool at rest
/// on a 4 cm lattice and a jet falling along -Z from 1 m/s, with no ids, one
/// more pool particle each frame, and the particles in reverse order. With
/// `falls` false the jet keeps its 1 m/s.
fn flip_cache(dir: &std::path::Path, frames: &[i64], falls: bool) -> String {
    for &f in frames {
        let t = f as f32 / 24.0;
        let mut c = PointCloud::default();
        let mut v = Vec::new();
        for i in 0..(400 + f as usize) {
            let z = (i / 400) as f32 * 0.16 + (i / 100 % 4) as f32 * 0.04;
            c.positions
                .push([(i % 10) as f32 * 0.04, (i / 10 % 10) as f32 * 0.04, z]);
            v.extend([0.0f32; 3]);
        }
        for n in 0..200 {
            let g = if falls { 9.81 } else { 0.0 };
            let fall = t + 0.5 * g * t * t;
            let z = 0.6 + (n / 4) as f32 * 0.04 - fall;
            c.positions.push([
                0.16 + (n % 2) as f32 * 0.04,
                0.16 + (n / 2 % 2) as f32 * 0.04,
                z,
            ]);
            v.extend([0.0, 0.0, -1.0 - g * t]);
        }
        c.positions.reverse();
        let mut rev: Vec<[f32; 3]> = v.chunks(3).map(|x| [x[0], x[1], x[2]]).collect();
        rev.reverse();
        c.push_float("v", 3, rev.concat());
        io::write(&dir.join(format!("w_{f:04}.csv")), Format::Csv, &c).unwrap();
    }
    format!("{}/w_####.csv", dir.display())
}

#[test]
fn a_flip_cache_with_no_ids_and_a_growing_count_shows_its_up_axis() {
    let run = |name: &str, frames: &[i64], falls: bool| {
        let dir = tmp(name);
        let input = flip_cache(&dir, frames, falls);
        let o = format!("{}/out/b_####.bgeo", dir.display());
        let out = bin()
            .args(["run", "-i", &input, "-o", &o])
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&out.stderr).into_owned();
        assert!(out.status.success(), "{e}");
        e
    };
    // Consecutive frames: the axis and the frame rate.
    let e = run("flip-every", &[1, 2, 3], true);
    assert!(e.contains("but the up axis is Y (the default)"), "{e}");
    assert!(e.contains("hint: --up z"), "{e}");
    assert!(e.contains("water falls along -Z at 9.8"), "{e}");
    assert!(!e.contains("it would be 9.81"), "{e}");
    // Every 4th frame: the axis, and the frame rate said to be unchecked.
    let e = run("flip-gapped", &[1, 5, 9], true);
    assert!(e.contains("hint: --up z"), "{e}");
    assert!(
        e.contains("frame rate not checked: followed by their motion over 0.167 s"),
        "{e}"
    );
    // A first frame the same as the second (a pour that starts from rest):
    // the fall is seen further on.
    let dir = tmp("flip-late");
    let input = flip_cache(&dir, &[2, 3, 4, 5, 6], true);
    std::fs::copy(dir.join("w_0002.csv"), dir.join("w_0001.csv")).unwrap();
    let o = format!("{}/out/b_####.bgeo", dir.display());
    let out = bin()
        .args(["run", "-i", &input, "-o", &o])
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("(frames 2 and 3; 24 fps would make it 9.81)"),
        "{e}"
    );
    assert!(
        e.contains("between frames 2 and 3), but the up axis is Y"),
        "{e}"
    );
    // A jet at a steady speed shows no fall: said, not guessed.
    let e = run("flip-steady", &[1, 2, 3], false);
    assert!(
        e.contains("up axis and frame rate not checked: no water falls freely between the first two frames, nor between the pairs tried further on"),
        "{e}"
    );
    assert!(!e.contains("falls along"), "{e}");
}

#[test]
fn render_takes_the_up_axis_the_water_falls_along() {
    // A Z-up pour drawn without --up: drawn Z up, and said; --up still wins.
    let dz = tmp("render-z");
    let z = pour_cache(&dz, 2, 24.0);
    let pictures = dz.join("pictures");
    let render = |extra: &[&str]| {
        let out = bin()
            .args([
                "render",
                &z,
                "-o",
                pictures.to_str().unwrap(),
                "--size",
                "64",
            ])
            .args(extra)
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&out.stderr).into_owned();
        assert!(out.status.success(), "{extra:?}: {e}");
        e
    };
    let e = render(&[]);
    assert!(e.contains("up Z: the water falls along -Z"), "{e}");
    let e = render(&["--up", "y"]);
    assert!(!e.contains("falls along"), "{e}");
}
