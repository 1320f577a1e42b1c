//! The C and C++ examples (`capi/examples/step.c`, `step.cpp`), compiled
//! with the system's compilers against the static library and run, print
//! the same bubbles, bit for bit, as the same steps through the Rust API.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use aerate_core::named::Value;
use aerate_core::{Aabb, BubbleSim, Params, Vec3, WaterFrame};

const SPACING: f32 = 0.02;
const N: [i32; 3] = [30, 20, 30];

/// The example's water at frame `k`, with the same float operations.
fn water(k: i32) -> (Vec<Vec3>, Vec<Vec3>) {
    let mut p = Vec::new();
    for i in 0..N[0] {
        for j in 0..N[1] {
            for l in 0..N[2] {
                let x = (i as f32 + 0.5) * SPACING;
                let y = (j as f32 + 0.5) * SPACING;
                let z = (l as f32 + 0.5) * SPACING;
                let (dx, dy, dz) = (x - 0.3, y - 0.2, z - 0.3);
                let hole = dx * dx + dy * dy + dz * dz < 0.1 * 0.1;
                let chimney = k < 6 && dx * dx + dz * dz < 0.04 * 0.04 && y > 0.2;
                if !(hole || chimney) {
                    p.push(Vec3::new(x, y, z));
                }
            }
        }
    }
    let v = vec![Vec3::ZERO; p.len()];
    (p, v)
}

/// What the example prints, computed through the Rust API.
fn through_rust() -> String {
    let mut params = Params::from_spacing(SPACING)
        .unwrap()
        .with_named(&[
            ("seed", Value::Number(7.0)),
            ("radius_distribution", Value::Text("lognormal")),
        ])
        .unwrap();
    params.bounds = Some(Aabb::new(Vec3::ZERO, Vec3::splat(0.6)));
    let mut sim = BubbleSim::new(params).unwrap();
    let mut out = String::new();
    for k in 0..24 {
        let (p, v) = water(k);
        let s = sim
            .step(&WaterFrame::try_new(&p, &v).unwrap(), 1.0 / 24.0)
            .unwrap();
        writeln!(
            out,
            "frame {}: {} water, {} emitted, {} alive",
            k + 1,
            p.len(),
            s.emitted,
            s.alive
        )
        .unwrap();
    }
    let b = sim.bubbles();
    for i in 0..b.len() {
        let (p, r) = (b.positions()[i], b.radii()[i]);
        writeln!(
            out,
            "{} {:08x} {:08x} {:08x} {:08x}",
            b.ids()[i],
            p.x.to_bits(),
            p.y.to_bits(),
            p.z.to_bits(),
            r.to_bits()
        )
        .unwrap();
    }
    out
}

/// The static library of this build: beside the test binary
/// (`target/<profile>/deps/`, where `cargo test` leaves it), or in
/// `target/<profile>` (after `cargo build`).
fn static_lib() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let deps = exe.parent().unwrap();
    let here = deps.join("libaerate_capi.a");
    if here.exists() {
        return here;
    }
    deps.parent().unwrap().join("libaerate_capi.a")
}

/// Compiles `source` with `compiler` (from the environment variable `env`,
/// or `default`) against the static library, runs it, and returns its
/// standard output.
fn compile_and_run(env: &str, default: &str, std: &str, source: &str) -> String {
    let lib = static_lib();
    assert!(lib.exists(), "{} was not built", lib.display());
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    let exe = std::env::temp_dir().join(format!(
        "aerate-{}-{}",
        source.replace('.', "-"),
        std::process::id()
    ));
    let cc = std::env::var(env).unwrap_or_else(|_| default.into());
    let built = Command::new(&cc)
        .args([std, "-O2", "-ffp-contract=off", "-Wall", "-Werror", "-I"])
        .arg(here.join("include"))
        .arg(here.join("examples").join(source))
        .arg(&lib)
        .args(["-lm", "-lpthread", "-ldl", "-o"])
        .arg(&exe)
        .output()
        .unwrap_or_else(|e| panic!("the compiler `{cc}` did not start: {e}"));
    assert!(
        built.status.success(),
        "{cc} failed on {source}:\n{}",
        String::from_utf8_lossy(&built.stderr)
    );
    let ran = Command::new(&exe).output().unwrap();
    let _ = std::fs::remove_file(&exe);
    assert!(
        ran.status.success(),
        "{source} failed:\n{}",
        String::from_utf8_lossy(&ran.stderr)
    );
    String::from_utf8_lossy(&ran.stdout).into_owned()
}

#[test]
fn the_c_example_gives_the_rust_apis_bubbles_bit_for_bit() {
    let expected = through_rust();
    assert!(
        expected.lines().count() > 24 + 20,
        "the example's scene makes bubbles:\n{expected}"
    );
    assert_eq!(compile_and_run("CC", "cc", "-std=c11", "step.c"), expected);
}

#[test]
fn the_cpp_example_gives_the_same_bubbles() {
    assert_eq!(
        compile_and_run("CXX", "c++", "-std=c++17", "step.cpp"),
        through_rust()
    );
}
