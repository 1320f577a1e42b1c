//! `aerate run` on the fixture and on sph-a: outputs, formats, threads, scales.

use std::path::Path;

use aerate::io::{self, Format};

use crate::*;

#[test]
fn run_on_the_fixture_writes_every_frame_with_bubbles() {
    let out = tmp("fixture");
    let o = format!("{}/b_####.bgeo", out.display());
    let stats = out.join("stats.csv");
    run_ok(&[
        "run",
        "-q",
        "-i",
        &fixture_pattern(),
        "-o",
        &o,
        "--fps",
        "25",
        "--stats",
        stats.to_str().unwrap(),
    ]);
    assert_eq!(
        files(&out),
        ["b_0039.bgeo", "b_0040.bgeo", "b_0041.bgeo", "stats.csv"]
    );
    let mut ids = std::collections::HashSet::new();
    for f in ["b_0039.bgeo", "b_0040.bgeo", "b_0041.bgeo"] {
        let (format, c) = io::read(&out.join(f)).unwrap();
        assert_eq!(format, Format::Bgeo { gzip: false });
        assert!(!c.is_empty(), "{f}: the overturning wave traps air");
        for name in ["v", "pscale", "id", "age"] {
            assert!(c.attribute(name).is_some(), "{f}: {name}");
        }
        for p in &c.positions {
            assert!(
                p[0].abs() <= 2.0 && (0.0..=3.0).contains(&p[1]) && p[2].abs() <= 0.75,
                "{f}: {p:?} outside the tank"
            );
        }
        if let Some((_, v)) = c.ints(&["id"]) {
            ids.extend(v.iter().copied());
        }
    }
    let rows = std::fs::read_to_string(&stats).unwrap();
    assert_eq!(rows.lines().count(), 4, "{rows}");
    assert!(rows.starts_with("frame,time_s,emitted"));
    assert!(ids.len() > 10);
}

#[test]
fn run_writes_every_output_format_and_reads_it_back() {
    // Each format the README lists as writable, through `aerate run` (the
    // bubble attributes must all fit the format), then read back whole.
    let out = tmp("formats");
    for ext in ["bgeo", "bgeo.gz", "vtk", "ply", "pdc", "bin", "csv", "xyz"] {
        let o = format!("{}/{}/b_####.{ext}", out.display(), ext.replace('.', "-"));
        run_ok(&[
            "run",
            "-q",
            "-i",
            &fixture_pattern(),
            "-o",
            &o,
            "--fps",
            "25",
        ]);
        let f = o.replace("####", "0041");
        let (_, c) = io::read(Path::new(&f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(!c.is_empty(), "{f}: bubbles");
    }
}

#[test]
fn run_on_the_whole_dam_break_puts_bubbles_where_the_wave_folds() {
    let Some(dir) = shared() else { return };
    let out = tmp("sph-a");
    let o = format!("{}/b_####.csv", out.display());
    let stats = out.join("s.csv");
    let input = format!("{}/ParticleData_Fluid_{{}}.bgeo", dir.display());
    run_ok(&[
        "run",
        "-q",
        "-i",
        &input,
        "-o",
        &o,
        "--fps",
        "25",
        "--stats",
        stats.to_str().unwrap(),
    ]);
    assert_eq!(files(&out).len(), 85);
    let text = std::fs::read_to_string(&stats).unwrap();
    let column = |name: &str| {
        text.lines()
            .next()
            .unwrap()
            .split(',')
            .position(|c| c == name)
            .unwrap()
    };
    let emitted = column("emitted");
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 84);
    // The collapsing column runs along the floor, with no air under water,
    // until it hits the far wall near frame 22.
    let early: f64 = rows[..18].iter().map(|r| r[emitted]).sum();
    assert_eq!(early, 0.0, "no bubbles before the wave breaks");
    let total: f64 = rows.iter().map(|r| r[emitted]).sum();
    assert!(total > 200.0, "emitted {total}");
    // New bubbles (age 0) appear near the far wall, where the wave climbs and falls back.
    let (mut n, mut x) = (0.0, 0.0);
    for f in 22..=45 {
        let (_, c) = io::read(&out.join(format!("b_{f:04}.csv"))).unwrap();
        let Some(a) = c.attribute("age") else {
            continue;
        };
        let io::Values::Float(age) = &a.values else {
            panic!("age is float")
        };
        for (p, age) in c.positions.iter().zip(age) {
            if *age == 0.0 {
                n += 1.0;
                x += f64::from(p[0]);
            }
        }
    }
    assert!(
        n > 50.0 && x / n > 1.0,
        "{n} new bubbles at mean x {}",
        x / n
    );
    // Bubbles rise to the surface and burst there: after lives of 1 to 10 s
    // for these 1 to 4 cm bubbles, or at once when a crowd pushes one wholly
    // out of the water. Those left float at the particles' surface (the top
    // particle over them plus half a spacing): the median is within half a
    // spacing of it and nearly all within two (median 1.3 and 1.1 cm, 99.4%
    // and 100% within two, on frames 70 and 84; the water still sloshes by
    // a few cm a frame). `tests/integration/surface.rs` holds the rise to
    // within half a spacing on still pools, at 24, 48 and 96 fps.
    let burst: f64 = rows.iter().map(|r| r[column("burst")]).sum();
    assert!(burst > 100.0, "burst {burst}");
    let s = 0.04f32;
    for f in [70, 84] {
        let (_, water) = io::read(&dir.join(format!("ParticleData_Fluid_{f}.bgeo"))).unwrap();
        let (_, bubbles) = io::read(&out.join(format!("b_{f:04}.csv"))).unwrap();
        assert!(bubbles.len() > 100, "frame {f}: {} bubbles", bubbles.len());
        let mut depth: Vec<f32> = bubbles
            .positions
            .iter()
            .map(|b| {
                let top = water
                    .positions
                    .iter()
                    .filter(|w| (w[0] - b[0]).powi(2) + (w[2] - b[2]).powi(2) < s * s)
                    .map(|w| w[1])
                    .fold(f32::NEG_INFINITY, f32::max);
                (b[1] - (top + 0.5 * s)).abs()
            })
            .collect();
        depth.sort_by(f32::total_cmp);
        let median = depth[depth.len() / 2];
        let near = depth.iter().filter(|&&d| d <= 2.0 * s).count();
        assert!(
            median <= 0.5 * s,
            "frame {f}: median {median} m from the surface"
        );
        assert!(
            near as f64 >= 0.9 * depth.len() as f64,
            "frame {f}: {near} of {} bubbles within 2 spacings of the surface",
            depth.len()
        );
    }
}

#[test]
fn one_and_two_threads_write_identical_bytes() {
    let input = match shared() {
        Some(d) => format!("{}/ParticleData_Fluid_{{}}.bgeo", d.display()),
        None => fixture_pattern(),
    };
    let (a, b) = (tmp("t1"), tmp("t2"));
    for (dir, t) in [(&a, "1"), (&b, "2")] {
        run_ok(&[
            "run",
            "-q",
            "-i",
            &input,
            "-o",
            &format!("{}/b_####.bgeo", dir.display()),
            "--fps",
            "25",
            "--threads",
            t,
            "--frames",
            "20-60",
        ]);
    }
    let names = files(&a);
    assert!(!names.is_empty());
    assert_eq!(names, files(&b));
    for n in &names {
        assert_eq!(
            std::fs::read(a.join(n)).unwrap(),
            std::fs::read(b.join(n)).unwrap(),
            "{n} differs"
        );
    }
}

#[test]
fn centimetre_and_kilometre_scenes_need_no_tuning() {
    let counts: Vec<usize> = [1.0f32, 100.0, 0.001]
        .iter()
        .map(|&k| {
            let dir = tmp(&format!("scale-{k}"));
            for f in [39, 40, 41] {
                let (_, mut c) =
                    io::read(&fixture().join(format!("ParticleData_Fluid_{f}.bgeo"))).unwrap();
                aerate::water::transform_cloud(&mut c, k, None);
                io::write(
                    &dir.join(format!("w_{f}.bgeo")),
                    Format::Bgeo { gzip: false },
                    &c,
                )
                .unwrap();
            }
            run_ok(&[
                "run",
                "-q",
                "-i",
                &format!("{}/w_{{}}.bgeo", dir.display()),
                "-o",
                &format!("{}/o/b_####.bgeo", dir.display()),
                "--fps",
                "25",
                "--stats",
                &format!("{}/stats.csv", dir.display()),
            ]);
            // Births follow from the geometry and the spacing alone. How
            // long bubbles then last at the surface does not: the lives are
            // physical (a bubble of 0.04 mm bursts in milliseconds).
            let text = std::fs::read_to_string(dir.join("stats.csv")).unwrap();
            let column = text
                .lines()
                .next()
                .unwrap()
                .split(',')
                .position(|c| c == "emitted")
                .unwrap();
            text.lines()
                .skip(1)
                .map(|l| l.split(',').nth(column).unwrap().parse::<usize>().unwrap())
                .sum::<usize>()
        })
        .collect();
    assert!(counts[0] > 10, "{counts:?}");
    for &n in &counts[1..] {
        assert!(
            (n as f64 - counts[0] as f64).abs() <= 0.1 * counts[0] as f64,
            "{counts:?}"
        );
    }
}

#[test]
fn a_frame_too_sparse_for_trapped_air_is_said_and_bounds_mend_it() {
    // The fixture with one particle flung 2 km to the side: the automatic
    // container takes it in, the air test's box is too sparse, and the run
    // says so; a container around the water finds the pockets again.
    let dir = tmp("sparse-air");
    for f in [39, 40, 41] {
        let (_, mut c) = io::read(&fixture().join(format!("ParticleData_Fluid_{f}.bgeo"))).unwrap();
        let mut p = c.positions[0];
        p[0] += 2000.0;
        c.positions.push(p);
        for a in &mut c.attributes {
            // The stray particle repeats the last one's attributes.
            let n = a.components;
            match &mut a.values {
                io::Values::Float(v) => v.extend_from_within(v.len() - n..),
                io::Values::Int(v) => v.extend_from_within(v.len() - n..),
            }
        }
        c.check().unwrap();
        io::write(
            &dir.join(format!("w_{f}.bgeo")),
            Format::Bgeo { gzip: false },
            &c,
        )
        .unwrap();
    }
    let input = format!("{}/w_{{}}.bgeo", dir.display());
    let out = run_ok(&[
        "run",
        "-q",
        "-i",
        &input,
        "-o",
        &format!("{}/a/b_####.bgeo", dir.display()),
        "--fps",
        "25",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("trapped air was not looked for at 3 of 3 frames") && err.contains("--bounds"),
        "{err}"
    );
    let out = run_ok(&[
        "run",
        "-i",
        &input,
        "-o",
        &format!("{}/b/b_####.bgeo", dir.display()),
        "--fps",
        "25",
        "--bounds",
        "-2,0,-0.8,2,3,0.8",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("not looked for"), "{err}");
}

#[test]
fn the_papers_rules_are_a_flag_away() {
    let count = |extra: &[&str]| {
        let out = tmp(&format!("rules-{}", extra.len()));
        let o = format!("{}/b_####.bgeo", out.display());
        let mut args = vec!["run", "-q", "-i", "", "-o", &o, "--fps", "25"];
        let input = fixture_pattern();
        args[3] = &input;
        args.extend_from_slice(extra);
        run_ok(&args);
        let stats: usize = ["b_0039.bgeo", "b_0040.bgeo", "b_0041.bgeo"]
            .iter()
            .map(|f| io::read(&out.join(f)).unwrap().1.len())
            .sum();
        stats
    };
    let ours = count(&[]);
    let paper = count(&[
        "--emission",
        "paper",
        "--walls-are-water",
        "false",
        "--burst-in-surface-water",
        "false",
    ]);
    assert!(ours > 0 && paper > 0);
    assert_ne!(ours, paper, "the switches change the outcome");
}

#[test]
fn render_draws_a_z_up_scene_with_its_water_at_the_bottom() {
    // A shallow pool in a Blender-style scene: z up, 1 m by 1 m, 0.2 m deep.
    let dir = tmp("render-up");
    let mut c = io::PointCloud::default();
    for i in 0..25 {
        for j in 0..25 {
            for k in 0..5 {
                c.positions
                    .push([i as f32 * 0.04, j as f32 * 0.04, k as f32 * 0.04]);
            }
        }
    }
    io::write(
        &dir.join("w_0001.ply"),
        Format::Ply {
            encoding: io::ply::Encoding::BinaryLittleEndian,
        },
        &c,
    )
    .unwrap();
    let water = format!("{}/w_####.ply", dir.display());
    // Water pixels in the top and bottom halves of the side view (left panel).
    let halves = |up: &str| -> (usize, usize) {
        let out = dir.join(format!("pics-{up}"));
        run_ok(&[
            "render",
            &water,
            "-o",
            out.to_str().unwrap(),
            "--up",
            up,
            "--size",
            "100",
        ]);
        let decoder = png::Decoder::new(std::io::BufReader::new(
            std::fs::File::open(out.join("frame_0001.png")).unwrap(),
        ));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        let (w, h) = (info.width as usize, info.height as usize);
        let bytes = info.line_size / w;
        let (mut top, mut bottom) = (0, 0);
        for y in 25..h - 10 {
            for x in 10..w / 2 - 10 {
                let p = &buf[y * info.line_size + x * bytes..][..3];
                // Water is drawn blue: blue well above red.
                if p[2] > 100 && u16::from(p[2]) > u16::from(p[0]) + 60 {
                    if y < h / 2 { top += 1 } else { bottom += 1 }
                }
            }
        }
        (top, bottom)
    };
    let (top, bottom) = halves("z");
    assert!(
        bottom > 100 && top * 20 < bottom,
        "z up: {top} above, {bottom} below"
    );
    // Read as y up, the side view shows the 1 m depth axis as height.
    let (top_y, _) = halves("y");
    assert!(top_y > 100, "y up: {top_y} above");
}

#[test]
fn convert_keeps_split_velocities_as_vectors_and_sizes_points_for_houdini() {
    // A PLY as Blender (and aerate) write it: vx vy vz and radius scalars.
    let dir = tmp("convert-vectors");
    let mut c = io::PointCloud {
        positions: vec![[0.0, 1.0, 2.0], [3.0, 4.0, 5.0]],
        ..Default::default()
    };
    c.push_float("vx", 1, vec![0.5, -1.0]);
    c.push_float("vy", 1, vec![0.25, 2.0]);
    c.push_float("vz", 1, vec![-6.5, 0.0]);
    c.push_float("radius", 1, vec![0.01, 0.02]);
    let ply = dir.join("in.ply");
    io::write(
        &ply,
        Format::Ply {
            encoding: io::ply::Encoding::BinaryLittleEndian,
        },
        &c,
    )
    .unwrap();
    for (out, velocity) in [
        ("o.bgeo", "v"),
        ("o.vtk", "velocity"),
        ("o.bin", "velocity"),
        ("o.pdc", "velocity"),
    ] {
        let o = dir.join(out);
        run_ok(&["convert", ply.to_str().unwrap(), o.to_str().unwrap()]);
        let (_, back) = io::read(&o).unwrap();
        let a = back
            .attribute(velocity)
            .unwrap_or_else(|| panic!("{out}: no {velocity}"));
        assert_eq!(a.components, 3, "{out}");
        assert!(back.attribute("vx").is_none(), "{out}: split scalars left");
        let v = aerate::water::velocity_of(&back).unwrap();
        assert_eq!(v[0], [0.5, 0.25, -6.5], "{out}");
    }
    let (_, bgeo) = io::read(&dir.join("o.bgeo")).unwrap();
    assert!(
        bgeo.attribute("pscale").is_some(),
        "Houdini sizes points by pscale"
    );
}

/// The fixture's frames as a Mantaflow cache, the way Blender writes one:
/// `pp_####.uni` and `pVel_####.uni`, gzip, positions in the cells of a
/// 160 x 120 x 60 grid over the domain (-2, 0, -0.75) to (2, 3, 0.75) m,
/// velocities in cells per time unit at 2.5 units a second.
fn mantaflow_cache(dir: &Path) {
    use std::io::Write;
    let (min, cell, units) = ([-2.0f32, 0.0, -0.75], 0.025f32, 2.5f32);
    let gz = |bytes: &[u8]| {
        let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        e.write_all(bytes).unwrap();
        e.finish().unwrap()
    };
    for f in 39..=41 {
        let (_, c) = io::read(&fixture().join(format!("ParticleData_Fluid_{f}.bgeo"))).unwrap();
        let (_, v) = c.vec3(&["velocity", "v"]).unwrap();
        let (mut sys, mut vel) = (Vec::new(), Vec::new());
        for (i, (p, v)) in c.positions.iter().zip(&v).enumerate() {
            for a in 0..3 {
                sys.extend_from_slice(&((p[a] - min[a]) / cell).to_le_bytes());
                vel.extend_from_slice(&(v[a] / cell / units).to_le_bytes());
            }
            sys.extend_from_slice(&((i % 3) as i32).to_le_bytes());
        }
        let n = c.len() as i32;
        let res = [160, 120, 60];
        let pp = io::uni::encode_raw(io::uni::SYSTEM, res, n, 0, 16, &sys);
        let pv = io::uni::encode_raw(io::uni::DATA, res, n, 1, 12, &vel);
        std::fs::write(dir.join(format!("pp_{f:04}.uni")), gz(&pp)).unwrap();
        std::fs::write(dir.join(format!("pVel_{f:04}.uni")), gz(&pv)).unwrap();
    }
}

#[test]
fn a_mantaflow_cache_runs_in_its_domain_as_the_same_water_in_metres() {
    let dir = tmp("mantaflow");
    mantaflow_cache(&dir);
    let uni = format!("{}/pp_####.uni", dir.display());
    let domain = "-2,0,-0.75,2,3,0.75";
    // Without its domain, the run says what to give.
    let e = run_err(&[
        "run",
        "-q",
        "-i",
        &uni,
        "-o",
        &format!("{}/x/b_####.bgeo", dir.display()),
    ]);
    assert!(
        e.contains("frame 39") && e.contains("--uni-domain x0,y0,z0,x1,y1,z1"),
        "{e}"
    );
    // The cache read back: the fixture's water, in metres and m/s.
    let (format, c) = io::read(&dir.join("pp_0040.uni")).unwrap();
    assert_eq!(format, Format::Uni);
    let mut world = c.clone();
    io::uni::to_world(
        &mut world,
        &io::uni::Domain {
            min: [-2.0, 0.0, -0.75],
            max: [2.0, 3.0, 0.75],
            time_units_per_second: 2.5,
        },
    );
    let (_, orig) = io::read(&fixture().join("ParticleData_Fluid_40.bgeo")).unwrap();
    let (_, ov) = orig.vec3(&["velocity", "v"]).unwrap();
    let (_, wv) = world.vec3(&["velocity"]).unwrap();
    for ((p, q), (v, w)) in orig
        .positions
        .iter()
        .zip(&world.positions)
        .zip(ov.iter().zip(&wv))
    {
        for a in 0..3 {
            assert!((p[a] - q[a]).abs() < 1e-5, "{p:?} vs {q:?}");
            assert!(
                (v[a] - w[a]).abs() < 1e-4 * (1.0 + v[a].abs()),
                "{v:?} vs {w:?}"
            );
        }
    }
    assert_eq!(c.ints(&["flag"]).unwrap().1[..3], [0, 1, 2]);
    // A run on the cache writes what a run on those metres writes.
    for f in 39..=41 {
        let (_, mut c) = io::read(&dir.join(format!("pp_{f:04}.uni"))).unwrap();
        io::uni::to_world(
            &mut c,
            &io::uni::Domain {
                min: [-2.0, 0.0, -0.75],
                max: [2.0, 3.0, 0.75],
                time_units_per_second: 2.5,
            },
        );
        io::write(
            &dir.join(format!("m_{f:04}.bgeo")),
            Format::Bgeo { gzip: false },
            &c,
        )
        .unwrap();
    }
    let out = |name: &str| format!("{}/{name}/b_####.bgeo", dir.display());
    run_ok(&[
        "run",
        "-q",
        "-i",
        &uni,
        "--uni-domain",
        domain,
        "--fps",
        "25",
        "-o",
        &out("u"),
    ]);
    let metres = format!("{}/m_####.bgeo", dir.display());
    run_ok(&["run", "-q", "-i", &metres, "--fps", "25", "-o", &out("m")]);
    let names = files(&dir.join("u"));
    assert_eq!(names, ["b_0039.bgeo", "b_0040.bgeo", "b_0041.bgeo"]);
    assert_eq!(names, files(&dir.join("m")));
    let mut bubbles = 0;
    for n in &names {
        let (u, m) = (
            std::fs::read(dir.join("u").join(n)).unwrap(),
            std::fs::read(dir.join("m").join(n)).unwrap(),
        );
        assert!(u == m, "{n} differs");
        bubbles += io::read(&dir.join("u").join(n)).unwrap().1.len();
    }
    assert!(bubbles > 0, "the frames make bubbles");
    // inspect reads the cache too (in domain units).
    let o = run_ok(&["inspect", &uni]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("Mantaflow") && text.contains("velocity"),
        "{text}"
    );
    // Writing .uni is refused, not half done.
    let e = run_err(&[
        "convert",
        &dir.join("m_0039.bgeo").to_string_lossy(),
        &dir.join("w.uni").to_string_lossy(),
    ]);
    assert!(e.contains(".uni"), "{e}");
}

#[test]
fn inspect_and_run_measure_the_same_spacing() {
    // One measure for both, on the whole sequence's first frame, even when
    // inspect is asked for later frames.
    let i = fixture_pattern();
    let dir = tmp("same-spacing");
    let o = format!("{}/b_####.bgeo", dir.display());
    let run = run_ok(&["run", "-i", &i, "-o", &o, "--fps", "25"]);
    let said = String::from_utf8_lossy(&run.stderr);
    let from_run = said
        .lines()
        .find_map(|l| l.trim().strip_prefix("particle spacing "))
        .and_then(|l| l.split_whitespace().next())
        .expect("the run prints its spacing")
        .to_owned();
    for frames in [None, Some("40-41")] {
        let mut args = vec!["inspect", i.as_str()];
        if let Some(f) = frames {
            args.extend(["--frames", f]);
        }
        let out = run_ok(&args);
        let text = String::from_utf8_lossy(&out.stdout);
        let from_inspect = text
            .lines()
            .find_map(|l| l.strip_prefix("spacing:"))
            .and_then(|l| l.split_whitespace().next())
            .expect("inspect prints the spacing");
        assert_eq!(from_inspect, from_run, "{frames:?}: {text}");
        assert!(text.contains("as aerate run measures it"), "{text}");
    }
}

#[test]
fn entrainment_says_when_it_sees_no_jet_and_turns_off_on_derived_velocities() {
    let d = tmp("entrain");
    let out = d.0.join("b_####.bgeo");
    let stats = d.0.join("s.csv");
    let args = [
        "run",
        "-i",
        &fixture_pattern(),
        "-o",
        out.to_str().unwrap(),
        "--fps",
        "25",
        "--entrainment",
        "plunging",
        "--stats",
        stats.to_str().unwrap(),
    ];
    let o = run_ok(&args);
    let err = String::from_utf8_lossy(&o.stderr);
    // The summary says what the source did.
    assert!(err.contains("entrained below the grid;"), "{err}");
    // No water plunges 50 m/s faster than the pool: said, with a hint.
    let mut fast = args.to_vec();
    fast.extend(["--entrain-onset", "50"]);
    let o = run_ok(&fast);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("found no jet in 3 frames"), "{err}");
    assert!(err.contains("hint: a jet is seen when"), "{err}");
    // Every frame's air is in the stats, in m^3.
    let csv = std::fs::read_to_string(&stats).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for name in [
        "air_subgrid",
        "air_pockets",
        "air_alive",
        "air_released",
        "air_escaped",
        "air_capped",
    ] {
        assert!(header.contains(&name), "{name} in {header:?}");
    }
    let mut derived = args.to_vec();
    derived.push("--derive-velocity");
    let o = run_ok(&derived);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--entrainment plunging is off"), "{err}");
    assert!(!err.contains("found no jet"), "{err}");
}

#[test]
fn a_usda_output_is_a_points_stage_a_frame_with_the_runs_axis_units_and_rate() {
    // The same run in BGEO and in USD: each frame's stage holds as many
    // points as the BGEO frame, ids equal, and says Z up, 0.5 m a unit,
    // 25 fps and its frame.
    let dir = tmp("usda");
    let (input, z) = (
        fixture_pattern(),
        ["--fps", "25", "--up", "z", "--scale", "0.5"],
    );
    for name in ["bgeo/b_####.bgeo", "usd/b_####.usda"] {
        let o = format!("{}/{name}", dir.display());
        run_ok(&[&["run", "-q", "-i", &input, "-o", &o][..], &z].concat());
    }
    let mut points = 0;
    for frame in 39..=41 {
        let (_, b) = io::read(&dir.join(format!("bgeo/b_{frame:04}.bgeo"))).unwrap();
        let usd = std::fs::read_to_string(dir.join(format!("usd/b_{frame:04}.usda"))).unwrap();
        for line in [
            "    upAxis = \"Z\"".to_owned(),
            "    metersPerUnit = 0.5".to_owned(),
            "    timeCodesPerSecond = 25.0".to_owned(),
            format!("    startTimeCode = {frame}"),
            format!("    endTimeCode = {frame}"),
            "def Points \"bubbles\"".to_owned(),
        ] {
            assert!(usd.lines().any(|l| l == line), "{line} in frame {frame}");
        }
        let ids = match &b.attribute("id").unwrap().values {
            io::Values::Int(v) => v.iter().map(i64::to_string).collect::<Vec<_>>().join(", "),
            io::Values::Float(_) => panic!("int ids"),
        };
        assert!(
            usd.lines()
                .any(|l| l == format!("    int64[] ids = [{ids}]")),
            "frame {frame}'s ids"
        );
        points += b.len();
    }
    assert!(points > 0, "the fixture's run made bubbles");
    // And read back: inspect lists its points' attributes.
    let seen = run_ok(&["inspect", &format!("{}/usd/b_0041.usda", dir.display())]);
    let said = String::from_utf8_lossy(&seen.stdout);
    assert!(
        said.contains("velocity (float x 3)") && said.contains("id (int x 1)"),
        "{said}"
    );
}

#[test]
fn one_time_sampled_usda_layer_is_a_sequence_a_frame_a_time_code() {
    // The fixture's frames as one stage (convert joins them, time-sampled),
    // read back as water: the same bubbles, byte for byte, as the BGEO
    // frames give, on the whole layer and on part of it.
    let dir = tmp("usda-sampled");
    let layer = format!("{}/water.usda", dir.display());
    let said = run_ok(&["convert", "-i", &fixture_pattern(), "-o", &layer]);
    assert!(
        String::from_utf8_lossy(&said.stdout).contains("3 frames -> "),
        "{}",
        String::from_utf8_lossy(&said.stdout)
    );
    let text = std::fs::read_to_string(&layer).unwrap();
    assert!(
        text.contains("point3f[] points.timeSamples = {"),
        "{text:.300}"
    );
    assert!(!dir.join(".water.usda.frames").exists());
    for (name, input, frames) in [
        ("bgeo", fixture_pattern(), "39-41"),
        ("usd", layer.clone(), "39-41"),
        ("part", layer.clone(), "40-41"),
    ] {
        let o = format!("{}/{name}/b_####.bgeo", dir.display());
        run_ok(&[
            "run", "-q", "-i", &input, "-o", &o, "--fps", "25", "--frames", frames,
        ]);
    }
    let bytes =
        |name: &str, f: i64| std::fs::read(dir.join(format!("{name}/b_{f:04}.bgeo"))).unwrap();
    for f in 39..=41 {
        assert_eq!(bytes("usd", f), bytes("bgeo", f), "frame {f}");
    }
    assert!(!dir.join("part/b_0039.bgeo").exists());
    assert!(dir.join("part/b_0041.bgeo").exists());
    let seen = run_ok(&["inspect", &layer]);
    let said = String::from_utf8_lossy(&seen.stdout);
    assert!(
        said.contains("frames:     3 (39..41), the time codes of one time-sampled layer"),
        "{said}"
    );
}

#[test]
fn every_command_takes_its_input_with_i_and_its_output_with_o_and_the_old_spellings() {
    let dir = tmp("io-spelling");
    let d = |p: &str| format!("{}/{p}", dir.display());
    let f = fixture_pattern();
    run_ok(&[
        "run",
        "-q",
        "-i",
        &f,
        "-o",
        &d("b/b_####.bgeo"),
        "--fps",
        "25",
        "--stats",
        &d("s.csv"),
    ]);
    for args in [
        vec!["inspect", "-i", &f],
        vec!["inspect", &f],
        vec!["convert", "-i", &f, "-o", &d("c1/w_####.csv")],
        vec!["convert", &f, &d("c2/w_####.csv")],
        vec!["render", "-i", &f, "-o", &d("r1"), "--size", "32"],
        vec!["render", &f, "--out", &d("r2"), "--size", "32"],
        vec!["plot", "-i", &d("s.csv"), "-o", &d("p1.png")],
        vec!["plot", &d("s.csv"), "--out", &d("p2.png")],
    ] {
        run_ok(&args);
    }
    for made in [
        "c1/w_0039.csv",
        "c2/w_0041.csv",
        "r1/contact_sheet.png",
        "r2/contact_sheet.png",
        "p1.png",
        "p2.png",
    ] {
        assert!(dir.join(made).exists(), "{made}");
    }
    let e = run_err(&["inspect", &f, "-i", &f]);
    assert!(e.contains("cannot be used with"), "{e}");
}
