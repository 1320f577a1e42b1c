//! Parallel binning gives the same bits on any number of threads.

use aerate::parallel::ParallelClassifier;
use aerate_core::{Aabb, BubbleSim, Params, Vec3, WaterFrame};
use aerate_tests::scenes::splash_of;

use crate::common::bits;

#[test]
fn one_two_three_and_eight_threads_give_identical_bubbles() {
    let frames: Vec<_> = (0..6)
        .map(|i| splash_of(aerate_tests::seeds::SEED_2 + i, 60_000, 0.04))
        .collect();
    let params = Params {
        bounds: Some(Aabb::new(Vec3::splat(-0.1), Vec3::new(2.2, 2.5, 2.2))),
        ..Params::from_spacing(0.04).unwrap()
    };
    let run = |threads: usize| {
        let mut sim = BubbleSim::new(params.clone()).unwrap();
        let mut par = ParallelClassifier::new(&sim, threads).unwrap();
        assert_eq!(par.threads(), threads);
        let mut out = Vec::new();
        for w in &frames {
            let s = par
                .step(
                    &mut sim,
                    &WaterFrame::try_new(&w.positions, &w.velocities).unwrap(),
                    0.04,
                )
                .unwrap();
            out.push((s, bits(&sim)));
        }
        out
    };
    let one = run(1);
    assert!(one.iter().map(|(s, _)| s.emitted).sum::<u64>() > 100);
    for t in [2, 3, 8] {
        assert_eq!(run(t), one, "{t} threads");
    }
    // And the same as the plain single-threaded step.
    let mut sim = BubbleSim::new(params.clone()).unwrap();
    for (w, (s1, b1)) in frames.iter().zip(&one) {
        let s = sim
            .step(
                &WaterFrame::try_new(&w.positions, &w.velocities).unwrap(),
                0.04,
            )
            .unwrap();
        assert_eq!((&s, &bits(&sim)), (s1, b1));
    }
}
