//! What a user pays per frame: the CPU (user + system) of whole `aerate run`
//! processes, next to a process that only reads and decodes the same frames,
//! in one run. Not a criterion bench: each measurement is a fresh
//! process, as a user runs it, and the figures are the medians of a few
//! repeats, run in turn so that a busy machine slows every kind alike.
//!
//! `cargo bench -p aerate-benches --bench end_to_end` (it builds the
//! release `aerate` first). Cases:
//! - `sph-a`: the 84 gzip BGEO frames of `../shared/data/sph-a` (18,432
//!   particles; skipped when absent);
//! - `pool-50k-ply`: 100 frames of a generated 50k-particle pool in binary
//!   PLY (little-endian floats, position and velocity), a jittered lattice
//!   drifting sideways with an air cavity that closes and collapses, written
//!   once to `target/aerate-e2e/`.
//!
//! For each case: the read-only process and `aerate run` on 1 and 2
//! threads over the frames; then the fixed cost of a run (planning,
//! threads, buffers, the process): a 1-thread run over a sequence of one
//! frame of the case (its middle one), less the read-only process over it
//! (so it holds one frame's step and write too); and the 1-thread run
//! with `--separate false`, which shows what pushing apart costs end to
//! end. With
//! `AERATE_E2E_BASELINE=/path/to/an/older/aerate`, that build runs too, in
//! turn with this one, for a before and after in one run.
//! `AERATE_E2E_REPEATS` sets the repeats (5). Last, a large scene: four
//! frames of a generated 10M-particle splash (`AERATE_E2E_LARGE` sets the
//! count; 0 skips it), run once, with each process's peak memory.

#![allow(unsafe_code)] // One libc call: wait4, for each child's CPU and memory.

use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use aerate::io::{self, Format, PointCloud, ply::Encoding};
use aerate::sequence::{FrameRange, Sequence};
use aerate_core::Vec3;
use aerate_tests::scenes::{Cavity, cavity_pool, splash_of};

/// Runs `cmd` to its end: its CPU (user + system, seconds), wall time
/// (seconds) and peak resident memory (bytes), from `wait4`.
#[allow(clippy::zombie_processes)] // wait4 reaps it.
fn measure_all(cmd: &mut Command) -> (f64, f64, f64) {
    let began = Instant::now();
    let mut child = cmd
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the process starts");
    let mut err = String::new();
    if let Some(mut e) = child.stderr.take() {
        let _ = e.read_to_string(&mut err);
    }
    let pid = libc::pid_t::try_from(child.id()).expect("a pid");
    let mut status = 0;
    // SAFETY: wait4 fills the zeroed `rusage` and the status of the child
    // `pid`, which is ours and not waited for yet (std's `Child` is not
    // waited for afterwards).
    let mut r: libc::rusage = unsafe { std::mem::zeroed() };
    let rc = unsafe { libc::wait4(pid, &raw mut status, 0, &raw mut r) };
    let wall = began.elapsed().as_secs_f64();
    assert_eq!(rc, pid, "wait4");
    assert!(
        libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0,
        "{cmd:?} failed: {err}"
    );
    let t = |v: libc::timeval| v.tv_sec as f64 + v.tv_usec as f64 * 1e-6;
    // ru_maxrss is in KiB on Linux.
    let rss = r.ru_maxrss as f64 * 1024.0;
    (t(r.ru_utime) + t(r.ru_stime), wall, rss)
}

/// Runs `cmd` to its end; its CPU and wall seconds.
fn measure(cmd: &mut Command) -> (f64, f64) {
    let (cpu, wall, _) = measure_all(cmd);
    (cpu, wall)
}

/// The read-only pass, in the child: reads and decodes every frame of the
/// sequence `pattern` in order, as `aerate run`'s readers do, and nothing
/// else (`io::read_with`: no content hash, no conversion to the engine's
/// water). Like those readers it keeps its buffers from frame to frame:
/// each file's bytes go into one vector, a gzip BGEO inflates into one
/// store, and each cloud decodes into the vectors of the one before
/// (`io::ReadBuffers`), so it pays no page faults the run does not pay.
fn read_only(pattern: &str) {
    let seq = Sequence::find(pattern, FrameRange::default()).expect("the sequence");
    let mut particles = 0usize;
    let mut buffers = io::ReadBuffers::default();
    for f in &seq.frames {
        let (_, cloud) = io::read_with(&f.path, &mut buffers).expect("a readable frame");
        particles += std::hint::black_box(&cloud).len();
        buffers.spare.give_cloud(cloud);
    }
    assert!(particles > 0);
}

/// 100 frames of a 50k-particle drifting pool in binary PLY, once.
fn generated_ply(dir: &Path) -> String {
    let pattern = dir.join("pool_####.ply");
    let frames = 100;
    let last = dir.join(format!("pool_{:04}.ply", frames));
    if !last.exists() {
        std::fs::create_dir_all(dir).expect("the bench folder");
        let (size, spacing) = (Vec3::new(0.5, 0.2, 0.5), 0.01);
        let cavity = [Cavity {
            centre: Vec3::new(0.2, 0.09, 0.25),
            radius: 0.05,
            chimney: 0.02,
            close: 0.8,
            collapse: 2.4,
        }];
        for f in 1..=frames {
            let t = (f - 1) as f32 / 25.0;
            let w = cavity_pool(size, spacing, Vec3::new(0.05, 0.0, 0.0), &cavity, t);
            let mut cloud = PointCloud {
                positions: w.positions.iter().map(|p| p.to_array()).collect(),
                attributes: Vec::new(),
            };
            let v = w.velocities.iter().flat_map(|v| v.to_array()).collect();
            cloud.push_float("velocity", 3, v);
            let ply = Format::Ply {
                encoding: Encoding::BinaryLittleEndian,
            };
            io::write(&dir.join(format!("pool_{f:04}.ply")), ply, &cloud).expect("written");
        }
    }
    pattern.display().to_string()
}

/// [`LARGE_FRAMES`] frames of a generated splash of `n` particles (a pool
/// with blobs falling into it) in uncompressed BGEO, each moved on by its
/// velocities over 1/25 s from the one before, once.
fn generated_large(dir: &Path, n: usize) -> String {
    let pattern = dir.join("splash_####.bgeo");
    if !dir.join(format!("splash_{LARGE_FRAMES:04}.bgeo")).exists() {
        std::fs::create_dir_all(dir).expect("the bench folder");
        let w = splash_of(7, n, 0.04);
        for f in 1..=LARGE_FRAMES {
            let dt = (f - 1) as f32 / 25.0;
            let mut cloud = PointCloud {
                positions: w
                    .positions
                    .iter()
                    .zip(&w.velocities)
                    .map(|(p, v)| (*p + *v * dt).to_array())
                    .collect(),
                attributes: Vec::new(),
            };
            let v = w.velocities.iter().flat_map(|v| v.to_array()).collect();
            cloud.push_float("v", 3, v);
            let path = dir.join(format!("splash_{f:04}.bgeo"));
            io::write(&path, Format::Bgeo { gzip: false }, &cloud).expect("written");
        }
    }
    pattern.display().to_string()
}

/// Frame `k` (an index) of the sequence `pattern`, `times` times over, as
/// links in `dir`: its pattern.
fn repeated(pattern: &str, k: usize, times: usize, dir: &Path) -> String {
    let seq = Sequence::find(pattern, FrameRange::default()).expect("the sequence");
    let path = &seq.frames[k].path;
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .expect("an extension");
    let _ = std::fs::remove_dir_all(dir);
    std::fs::create_dir_all(dir).expect("the folder of links");
    let target = std::fs::canonicalize(path).expect("a frame");
    for f in 1..=times {
        let link = dir.join(format!("w_{f:04}.{ext}"));
        std::os::unix::fs::symlink(&target, link).expect("a link");
    }
    dir.join(format!("w_####.{ext}")).display().to_string()
}

/// Frames of the large case.
const LARGE_FRAMES: usize = 4;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    if let Ok(pattern) = std::env::var("AERATE_E2E_READ") {
        read_only(&pattern);
        return;
    }
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    let me = std::env::current_exe().expect("this program's path");
    // target/release/deps/end_to_end-HASH -> target/release
    let release = me
        .parent()
        .and_then(Path::parent)
        .expect("the target folder")
        .to_path_buf();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let built = Command::new(cargo)
        .args([
            "build",
            "--release",
            "-q",
            "-p",
            "aerate",
            "--bin",
            "aerate",
        ])
        .status()
        .expect("cargo runs");
    assert!(built.success(), "building the release aerate failed");
    let aerate = release.join("aerate");
    let work = release.join("../aerate-e2e");
    let repeats: usize = std::env::var("AERATE_E2E_REPEATS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);

    let sph_a = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/data/sph-a");
    let mut cases: Vec<(&str, String, usize)> = Vec::new();
    if sph_a.join("ParticleData_Fluid_1.bgeo").exists() {
        let p = sph_a.join("ParticleData_Fluid_{}.bgeo");
        cases.push(("sph-a", p.display().to_string(), 84));
    } else {
        eprintln!("note: ../shared/data/sph-a is absent; only the generated case runs");
    }
    cases.push(("pool-50k-ply", generated_ply(&work.join("pool-50k")), 100));

    println!(
        "CPU per frame (user + system of the whole process), median of {repeats}; wall in brackets"
    );
    println!(
        "{:<14} {:>12} {:>18} {:>18} {:>8} {:>14} {:>10} {:>18}",
        "case",
        "read-only",
        "run, 1 thread",
        "run, 2 threads",
        "ratio",
        "fixed cost",
        "share",
        "not apart, ratio"
    );
    // This build, and the one `AERATE_E2E_BASELINE` names, if any (an
    // older `aerate` binary, to compare in the same run).
    let mut builds = vec![("this build".to_owned(), aerate)];
    if let Ok(b) = std::env::var("AERATE_E2E_BASELINE") {
        builds.push((format!("baseline {b}"), PathBuf::from(b)));
    }
    for (name, input, frames) in cases {
        let out = work.join(format!("out-{name}"));
        let one_frame = repeated(&input, frames / 2, 1, &work.join(format!("one-{name}")));
        let run = |bin: &Path, input: &str, threads: usize| {
            let mut c = Command::new(bin);
            c.args(["run", "-q", "--fps", "25", "-i", input, "-o"])
                .arg(out.join("b_####.bgeo"))
                .args(["--threads", &threads.to_string()]);
            c
        };
        // The same 1-thread run without pushing apart: what the crowd's
        // rounds cost end to end.
        let apart_off = |bin: &Path| {
            let mut c = run(bin, &input, 1);
            c.args(["--separate", "false"]);
            c
        };
        let (mut read, mut read_w, mut single_read) = (vec![], vec![], vec![]);
        // Per build: CPU and wall of 1 and 2 threads, and the one-frame run.
        let mut per: Vec<[Vec<f64>; 6]> = builds.iter().map(|_| Default::default()).collect();
        for _ in 0..repeats {
            let (c, w) = measure(Command::new(&me).env("AERATE_E2E_READ", &input));
            read.push(c);
            read_w.push(w);
            single_read.push(measure(Command::new(&me).env("AERATE_E2E_READ", &one_frame)).0);
            for ((_, bin), m) in builds.iter().zip(&mut per) {
                let (c, w) = measure(&mut run(bin, &input, 1));
                m[0].push(c);
                m[1].push(w);
                let (c, w) = measure(&mut run(bin, &input, 2));
                m[2].push(c);
                m[3].push(w);
                m[4].push(measure(&mut run(bin, &one_frame, 1)).0);
                m[5].push(measure(&mut apart_off(bin)).0);
            }
        }
        let _ = std::fs::remove_dir_all(&out);
        let n = frames as f64;
        let ms = |s: f64| s * 1e3 / n;
        let (read, read_w, single_read) = (median(read), median(read_w), median(single_read));
        for ((build, _), m) in builds.iter().zip(per) {
            let [one, one_w, two, two_w, single, off] = m.map(median);
            let fixed = single - single_read;
            println!(
                "{name:<14} {:>6.2} ms [{:.2}] {:>8.2} ms [{:.2}] {:>8.2} ms [{:.2}] {:>7.2}x {:>11.1} ms {:>9.1}% {:>8.2} ms, {:.2}x  {build}",
                ms(read),
                ms(read_w),
                ms(one),
                ms(one_w),
                ms(two),
                ms(two_w),
                one / read,
                fixed * 1e3,
                100.0 * fixed / one,
                ms(off),
                off / read,
            );
        }
    }
    // A large scene: one run over four frames of a splash asked for 10M
    // particles (7.6M are made), with its peak memory, and one reading.
    let large = std::env::var("AERATE_E2E_LARGE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000_000usize);
    if large > 0 {
        let input = generated_large(&work.join(format!("splash-{large}")), large);
        let particles = io::read(Path::new(&input.replace("####", "0001")))
            .expect("the large frame")
            .1
            .len();
        let out = work.join("out-large");
        for (build, bin) in &builds {
            for threads in [1, 2] {
                let (read, read_w, read_rss) =
                    measure_all(Command::new(&me).env("AERATE_E2E_READ", &input));
                let (cpu, wall, rss) = measure_all(
                    Command::new(bin)
                        .args(["run", "-q", "--fps", "25", "-i", &input, "-o"])
                        .arg(out.join("b_####.bgeo"))
                        .args(["--threads", &threads.to_string()]),
                );
                let _ = std::fs::remove_dir_all(&out);
                let size = std::fs::metadata(input.replace("####", "0001")).map_or(0, |m| m.len());
                println!(
                    "splash of {particles} particles: {LARGE_FRAMES} frames, {threads} thread(s): {:.0} ms CPU, {:.0} ms wall a frame, \
                     peak memory {:.0} MB ({:.0} B a particle; a file is {:.0} MB); reading alone \
                     {:.0} ms CPU, {:.0} ms wall a frame, peak {:.0} MB  {build}",
                    cpu * 1e3 / LARGE_FRAMES as f64,
                    wall * 1e3 / LARGE_FRAMES as f64,
                    rss / 1e6,
                    rss / particles as f64,
                    size as f64 / 1e6,
                    read * 1e3 / LARGE_FRAMES as f64,
                    read_w * 1e3 / LARGE_FRAMES as f64,
                    read_rss / 1e6,
                );
            }
        }
    }
    println!(
        "ratio: the 1-thread run over read-only. fixed cost: a 1-thread run over one frame of the \
         case less reading it; share: of the 1-thread run over the case. not apart: the \
         1-thread run with `--separate false`, and its ratio to read-only."
    );
}
