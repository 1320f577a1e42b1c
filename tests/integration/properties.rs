//! The method's invariants over random water clouds (properties 1 to 3).

use aerate_core::CellMapping;
use proptest::prelude::*;

use crate::common::{Case, case, count, occupancy, run_case, shapes, water_cells};

/// Checks properties 1 to 3 after one step; shared with the fuzz targets'
/// intent (they assert the same things).
fn check_step(
    case: &Case,
    sim: &aerate_core::BubbleSim,
    stats: &aerate_core::StepStats,
    w: &aerate_tests::scenes::Water,
) {
    let p = &case.params;
    let mapping = CellMapping::new(p);
    let water = water_cells(&mapping, w);
    let sh = shapes(p);
    let bubbles = sim.bubbles();
    let n = bubbles.len();
    let new_from = n - stats.emitted as usize;
    let positions = bubbles.positions();
    let old = occupancy(&mapping, &positions[..new_from]);
    let mut new_cells = std::collections::HashSet::new();
    for &pos in &positions[new_from..] {
        let k = mapping.cell_of(pos).unwrap();
        // 1. never in water, never where a bubble already is.
        assert!(!water.contains(&k), "bubble emitted in a water voxel {k}");
        assert!(
            !old.contains_key(&k),
            "bubble emitted in an occupied voxel {k}"
        );
        assert!(new_cells.insert(k), "two bubbles emitted in voxel {k}");
        // 2. enough water above.
        let above = count(&water, k, &sh.above);
        assert!(
            above >= p.emit_water_above_min,
            "emitted with {above} water voxels above"
        );
    }
    for b in bubbles.iter() {
        // 3a. inside the container.
        if let Some(bx) = &p.bounds {
            assert!(
                bx.contains(b.position),
                "bubble {} outside the container at {}",
                b.id,
                b.position
            );
        }
        // 3b. not isolated.
        let k = mapping.cell_of(b.position).unwrap();
        if !water.contains(&k) {
            let dry = sh.block.len() as u32 - count(&water, k, &sh.block);
            assert!(
                dry < p.isolated_dry_min,
                "bubble {} isolated: {dry} dry voxels",
                b.id
            );
        }
        // 2D bubbles stay in the plane.
        if p.dimension == aerate_core::Dimension::Two {
            let a = p.up.horizontal().1;
            assert_eq!(b.position[a], p.grid_origin[a]);
            assert_eq!(b.velocity[a], 0.0);
        }
        assert!(b.position.is_finite() && b.velocity.is_finite());
        assert!(b.radius >= p.radius_min && b.radius <= p.radius_max);
    }
    assert_eq!(stats.alive as usize, n);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn emission_culling_and_bounds_invariants_hold(c in case()) {
        run_case(&c, |sim, stats, w| check_step(&c, sim, stats, w));
    }
}

#[test]
fn random_cases_actually_emit_cull_and_burst() {
    // Guard against vacuous properties: over a fixed set of cases, every
    // stage must fire.
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::deterministic();
    let (mut emitted, mut isolated, mut burst, mut oob) = (0, 0, 0, 0);
    for _ in 0..200 {
        let c = case().new_tree(&mut runner).unwrap().current();
        run_case(&c, |_, s, _| {
            emitted += s.emitted;
            isolated += s.culled_isolated;
            burst += s.burst;
            oob += s.culled_out_of_bounds;
        });
    }
    assert!(emitted > 1000, "emitted {emitted}");
    assert!(isolated > 10, "isolated {isolated}");
    assert!(burst > 10, "burst {burst}");
    // The look-ahead keeps bubbles in the box, so nothing is ever out of it.
    assert_eq!(oob, 0);
}
