//! End-to-end tests of the `aerate` binary, one module per topic (the
//! helpers are here): `run` on the committed fixture
//! and on the real sph-a sequence (when `../shared/data/sph-a` is present),
//! kill -9 and resume, 1 vs 2 threads, bad paths and bad files.
//!
//! They live in the adapter's package (not `aerate-tests`) because they
//! need the binary itself (`CARGO_BIN_EXE_aerate`).

mod config;
mod defaults;
mod demo;
mod docs;
mod errors;
mod resume;
mod run;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub(crate) fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_aerate"))
}

pub(crate) fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/sph-a")
}

pub(crate) fn shared() -> Option<PathBuf> {
    let d = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/data/sph-a");
    if d.join("ParticleData_Fluid_1.bgeo").exists() {
        Some(d)
    } else {
        eprintln!(
            "note: ../shared/data/sph-a is absent; this test's full-sequence part is skipped"
        );
        None
    }
}

/// A fresh directory for one test, removed when the test is done with it
/// (kept when `AERATE_KEEP_TEST_DIRS` is set, to look at).
pub(crate) struct TempDir(PathBuf);

impl std::ops::Deref for TempDir {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for TempDir {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        if std::env::var_os("AERATE_KEEP_TEST_DIRS").is_none() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

pub(crate) fn tmp(name: &str) -> TempDir {
    let d = std::env::temp_dir().join(format!("aerate-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    TempDir(d)
}

pub(crate) fn run_ok(args: &[&str]) -> Output {
    run_ok_in(Path::new("."), args)
}

/// [`run_ok`] with `dir` as the working directory.
pub(crate) fn run_ok_in(dir: &Path, args: &[&str]) -> Output {
    let out = bin().current_dir(dir).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "aerate {args:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

pub(crate) fn run_err(args: &[&str]) -> String {
    let out = bin().args(args).output().unwrap();
    assert!(!out.status.success(), "aerate {args:?} should fail");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

pub(crate) fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with('.'))
        .collect();
    v.sort();
    v
}

pub(crate) fn fixture_pattern() -> String {
    format!("{}/ParticleData_Fluid_{{}}.bgeo", fixture().display())
}
