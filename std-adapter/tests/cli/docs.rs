//! The sample outputs in the docs, held to what the binary prints: a
//! sample that drifts fails here.

use super::{run_ok_in, shared, tmp};

/// The fenced block after the marker `<!-- sample: NAME` in `text`.
fn sample<'a>(text: &'a str, name: &str) -> &'a str {
    let marker = format!("<!-- sample: {name}");
    let at = text.find(&marker).expect("the sample's marker");
    let rest = &text[at..];
    let open = rest
        .find("```text\n")
        .expect("a text block after the marker")
        + 8;
    let close = rest[open..].find("```").expect("the block's end");
    &rest[open..open + close]
}

/// The lines with what varies from run to run masked: the thread count
/// (one per core by default) and the timings.
fn masked(text: &str) -> Vec<String> {
    text.lines()
        .map(|line| {
            let mut line = line.to_owned();
            if let Some(at) = line.find(" thread(s)") {
                let start = line[..at].rfind(' ').map_or(0, |s| s + 1);
                line.replace_range(start..at, "N");
            }
            if let (Some(a), Some(b)) = (line.find(" frames in "), line.find(" frames/s)")) {
                line.replace_range(a + " frames in ".len()..b, "T");
            }
            line
        })
        .collect()
}

#[test]
fn the_readme_sample_run_is_what_the_binary_prints() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../README.md"))
        .expect("README.md");
    // The command the README shows is the one run here.
    let command = "aerate run -i '../shared/data/sph-a/ParticleData_Fluid_{}.bgeo' \
                   -o 'out/bubbles_####.bgeo' --fps 25";
    assert!(readme.contains(command), "the README's sample command");
    let Some(data) = shared() else { return };
    let dir = tmp("readme-sample");
    let input = format!("{}/ParticleData_Fluid_{{}}.bgeo", data.display());
    let args = [
        "run",
        "-i",
        &input,
        "-o",
        "out/bubbles_####.bgeo",
        "--fps",
        "25",
    ];
    let out = run_ok_in(&dir, &args);
    let printed = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        masked(&printed),
        masked(sample(&readme, "sph-a run")),
        "the README's sample output has drifted from the binary's: paste this run's lines \
         into the block after `<!-- sample: sph-a run`"
    );
}

#[test]
fn masking_hides_the_threads_and_the_timings_only() {
    let a = masked(
        "aerate run: 3 frames, 2 thread(s)\ndone: 3 frames in 0.02 s (151.8 frames/s); 75 emitted",
    );
    let b = masked(
        "aerate run: 3 frames, 16 thread(s)\ndone: 3 frames in 1.5 s (2.0 frames/s); 75 emitted",
    );
    assert_eq!(a, b);
    let c = masked("done: 3 frames in 0.02 s (151.8 frames/s); 76 emitted");
    assert_ne!(a[1], c[0]);
}
