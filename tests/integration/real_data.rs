//! The real SPlisHSPlasH caches: the committed fixture always, the whole
//! sph-a sequence when `../shared/data/sph-a` is present.

use std::path::{Path, PathBuf};

use aerate::io;
use aerate::sequence::{FrameRange, Sequence};
use aerate::water::{ids_of, velocity_of};

pub fn fixture_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/sph-a")
}

/// The shared data set, or `None` (and a note on stderr) when it is absent.
pub fn shared_sph_a() -> Option<PathBuf> {
    let d = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/data/sph-a");
    if d.join("ParticleData_Fluid_1.bgeo").exists() {
        Some(d)
    } else {
        eprintln!(
            "note: ../shared/data/sph-a is absent; the full-sequence part of this test is skipped"
        );
        None
    }
}

#[test]
fn fixture_frames_read_as_splishsplash_wrote_them() {
    let pattern = format!("{}/ParticleData_Fluid_{{}}.bgeo", fixture_dir().display());
    let seq = Sequence::find(&pattern, FrameRange::default()).unwrap();
    assert_eq!(
        seq.frames.iter().map(|f| f.frame).collect::<Vec<_>>(),
        [39, 40, 41]
    );
    for f in &seq.frames {
        let (format, c) = io::read(&f.path).unwrap();
        assert_eq!(format, io::Format::Bgeo { gzip: true });
        assert_eq!(c.len(), 18_432);
        let v = velocity_of(&c).expect("velocity");
        let mut ids = ids_of(&c).expect("ids");
        ids.sort_unstable();
        assert_eq!(
            ids,
            (0..18_432).collect::<Vec<u64>>(),
            "ids are a permutation"
        );
        // Inside the container (x in [-2, 2], y in [0, 3], z in [-0.75, 0.75]).
        for p in &c.positions {
            assert!(
                p[0].abs() <= 2.0 && (0.0..=3.0).contains(&p[1]) && p[2].abs() <= 0.75,
                "{p:?}"
            );
        }
        // A dam break: speeds of metres per second, not thousands.
        let vmax = v
            .iter()
            .map(|x| (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt())
            .fold(0.0f32, f32::max);
        assert!(vmax > 0.5 && vmax < 20.0, "{vmax}");
    }
}

#[test]
fn the_whole_unpadded_sequence_sorts_by_number() {
    let Some(dir) = shared_sph_a() else { return };
    let pattern = format!("{}/ParticleData_Fluid_{{}}.bgeo", dir.display());
    let seq = Sequence::find(&pattern, FrameRange::default()).unwrap();
    assert_eq!(
        seq.frames.iter().map(|f| f.frame).collect::<Vec<_>>(),
        (1..=84).collect::<Vec<i64>>()
    );
    assert!(seq.gaps().is_empty());
    let part = Sequence::find(&pattern, FrameRange::parse("9-12").unwrap()).unwrap();
    assert_eq!(
        part.frames.iter().map(|f| f.frame).collect::<Vec<_>>(),
        [9, 10, 11, 12]
    );
    for f in &seq.frames {
        let (_, c) = io::read(&f.path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(c.len(), 18_432, "frame {}", f.frame);
    }
}

#[test]
fn gaps_are_reported_not_fatal() {
    let dir = std::env::temp_dir().join(format!("aerate-gaps-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for f in [39, 41] {
        std::fs::copy(
            fixture_dir().join(format!("ParticleData_Fluid_{f}.bgeo")),
            dir.join(format!("w.{f:04}.bgeo")),
        )
        .unwrap();
    }
    let seq = Sequence::find(
        &format!("{}/w.$F4.bgeo", dir.display()),
        FrameRange::default(),
    )
    .unwrap();
    assert_eq!(seq.frames.len(), 2);
    assert_eq!(seq.gaps(), vec![40]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn velocity_derived_from_neighbouring_frames_matches_the_solvers() {
    let read = |f: u32| {
        let (_, c) = io::read(&fixture_dir().join(format!("ParticleData_Fluid_{f}.bgeo"))).unwrap();
        aerate::water::water_of(&c, 1.0)
    };
    // The solver reorders its particles now and then (frames 38 and 82 of
    // sph-a); reverse the last frame to make sure matching goes by id.
    let reverse = |mut w: aerate::water::Water| {
        w.positions.reverse();
        w.velocities.reverse();
        if let Some(ids) = &mut w.ids {
            ids.reverse();
        }
        w
    };
    let (prev, mut mid, next) = (read(39), read(40), reverse(read(41)));
    let solver = std::mem::take(&mut mid.velocities);
    let dt = 1.0 / 25.0;
    let unmatched =
        aerate::water::derive_velocity(&mut mid, Some((&prev, -dt)), Some((&next, dt))).unwrap();
    assert_eq!(unmatched, 0, "every id is in both neighbours");
    let err: f32 = mid
        .velocities
        .iter()
        .zip(&solver)
        .map(|(a, b)| (*a - *b).length())
        .sum::<f32>();
    let mag: f32 = solver.iter().map(|v| v.length()).sum::<f32>();
    let rel = err / mag;
    eprintln!("central-difference velocity vs the solver's: mean relative error {rel:.3}");
    assert!(rel < 0.15, "{rel}");
    // Without ids, matching by index pairs the wrong particles.
    let mut by_index = read(40);
    by_index.ids = None;
    let mut prev_no_ids = read(39);
    prev_no_ids.ids = None;
    let mut next_no_ids = reverse(read(41));
    next_no_ids.ids = None;
    aerate::water::derive_velocity(
        &mut by_index,
        Some((&prev_no_ids, -dt)),
        Some((&next_no_ids, dt)),
    )
    .unwrap();
    let err_idx: f32 = by_index
        .velocities
        .iter()
        .zip(&solver)
        .map(|(a, b)| (*a - *b).length())
        .sum::<f32>()
        / mag;
    assert!(err_idx > 3.0 * rel, "by index {err_idx} vs by id {rel}");
}
