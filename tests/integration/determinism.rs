//! Property 5: same inputs give the same bits; so does any permutation of the
//! water particles.

use aerate_core::{BubbleSim, WaterFrame};
use aerate_tests::scenes::{SplitMix, Water};
use proptest::prelude::*;

use crate::common::{BubbleBits, Case, bits, bits_by_id, case};

fn run(c: &Case, permute: Option<u64>) -> Vec<Vec<BubbleBits>> {
    run_with(c, permute, true)
}

fn run_with(c: &Case, permute: Option<u64>, dense: bool) -> Vec<Vec<BubbleBits>> {
    let mut sim = BubbleSim::new(c.params.clone()).unwrap();
    sim.set_dense_index(dense);
    let mut out = Vec::new();
    for w in &c.frames {
        let w = match permute {
            None => w.clone(),
            Some(seed) => shuffled(w, seed),
        };
        sim.step(
            &WaterFrame::try_new(&w.positions, &w.velocities).unwrap(),
            c.dt,
        )
        .unwrap();
        // Store order is compared too, except between the two grid paths.
        out.push(if dense { bits(&sim) } else { bits_by_id(&sim) });
        // The cases are compact: the dense index is what they exercise,
        // unless it was switched off.
        assert_eq!(sim.uses_dense_index(), dense && !w.positions.is_empty());
    }
    out
}

fn shuffled(w: &Water, seed: u64) -> Water {
    let mut rng = SplitMix::new(seed);
    let mut order: Vec<usize> = (0..w.len()).collect();
    for i in (1..order.len()).rev() {
        order.swap(i, rng.below(i + 1));
    }
    Water {
        positions: order.iter().map(|&i| w.positions[i]).collect(),
        velocities: order.iter().map(|&i| w.velocities[i]).collect(),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn reruns_are_bit_identical(c in case()) {
        prop_assert_eq!(run(&c, None), run(&c, None));
    }

    #[test]
    fn the_dense_index_and_the_hash_map_give_the_same_bits(c in case()) {
        let by_id = |frames: Vec<Vec<BubbleBits>>| {
            frames.into_iter().map(|mut f| { f.sort_by_key(|x| x.0); f }).collect::<Vec<_>>()
        };
        prop_assert_eq!(by_id(run_with(&c, None, true)), run_with(&c, None, false));
    }

    #[test]
    fn a_restored_simulation_steps_like_the_original(c in case()) {
        // A resumed run starts from a saved store with a fresh grid: no
        // binning box carried over from the last frame, and the store order
        // as saved. Every frame, store order included, must match the run
        // that never stopped.
        let mut sim = BubbleSim::new(c.params.clone()).unwrap();
        for (f, w) in c.frames.iter().enumerate() {
            let mut resumed = BubbleSim::new(c.params.clone()).unwrap();
            resumed
                .restore(sim.frame(), sim.next_id(), sim.bubbles().iter())
                .unwrap();
            // Trapped air compares each frame with the one before it.
            if f > 0 {
                let prev = &c.frames[f - 1];
                resumed.prime(&WaterFrame::try_new(&prev.positions, &prev.velocities).unwrap());
            }
            let frame = WaterFrame::try_new(&w.positions, &w.velocities).unwrap();
            let a = sim.step(&frame, c.dt).unwrap();
            let b = resumed.step(&frame, c.dt).unwrap();
            prop_assert_eq!(a, b, "frame {}", f);
            prop_assert_eq!(bits(&sim), bits(&resumed), "frame {}", f);
        }
    }

    #[test]
    fn particle_order_does_not_matter(c in case(), perm in any::<u64>()) {
        // Emission sites, burst decisions and every bit of every bubble.
        prop_assert_eq!(run(&c, None), run(&c, Some(perm)));
    }
}

#[test]
fn seed_changes_the_outcome() {
    // The determinism tests would pass for an engine that ignores its seed.
    use aerate_core::Params;
    let w = aerate_tests::scenes::splash_of(aerate_tests::seeds::SEED_2, 8000, 0.04);
    // The paper's emission: this splash traps little air.
    let mut p = Params {
        emission: aerate_core::Emission::Paper,
        ..Params::from_spacing(0.04).unwrap()
    };
    let c1 = Case {
        params: p.clone(),
        frames: vec![w.clone(); 4],
        dt: 0.04,
    };
    p.seed = 99;
    let c2 = Case {
        params: p,
        frames: vec![w; 4],
        dt: 0.04,
    };
    assert_ne!(run(&c1, None), run(&c2, None));
}
