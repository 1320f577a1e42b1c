//! Property 4: the sparse engine agrees with the dense-array reference.

use aerate_core::spec::CellMapping;
use aerate_core::{BubbleSim, WaterFrame};
use aerate_tests::naive::NaiveSim;
use proptest::prelude::*;

use crate::common::{Case, case};

fn close(a: aerate_core::Vec3, b: aerate_core::Vec3) -> bool {
    (a - b).abs().max_element() <= 1e-5 * (1.0 + a.abs().max_element())
}

fn compare(c: &Case) {
    // The reference has neither merging nor interpolation: those are
    // checked by their own tests (core merge.rs, advect.rs).
    let mut params = c.params.clone();
    params.merge = false;
    params.interpolate_velocity = false;
    params.foam = false;
    // The reference follows the paper's emission and surface, and lets
    // bubbles overlap; trapped air, the particles' surface and pushing
    // apart have their own tests (trapped.rs, surface.rs) and the
    // invariants (properties.rs).
    params.emission = aerate_core::Emission::Paper;
    params.surface = aerate_core::Surface::Paper;
    params.separate = false;
    let c = &Case {
        params,
        frames: c.frames.clone(),
        dt: c.dt,
    };
    let mut sim = BubbleSim::new(c.params.clone()).unwrap();
    let mut naive = NaiveSim::new(c.params.clone());
    let mapping = CellMapping::new(&c.params);
    for (f, w) in c.frames.iter().enumerate() {
        let s = sim
            .step(
                &WaterFrame::try_new(&w.positions, &w.velocities).unwrap(),
                c.dt,
            )
            .unwrap();
        let n = naive.step_naive(&w.positions, &w.velocities, c.dt);
        let bubbles = sim.bubbles();
        let new_from = bubbles.len() - s.emitted as usize;
        let sites: Vec<_> = bubbles.positions()[new_from..]
            .iter()
            .map(|p| mapping.cell_of(*p).unwrap())
            .collect();
        assert_eq!(sites, n.sites, "frame {f}: emission sites differ");
        assert_eq!(
            (s.culled_out_of_bounds, s.culled_isolated, s.burst),
            (n.out_of_bounds, n.isolated, n.burst),
            "frame {f}: cull counts differ"
        );
        assert_eq!(bubbles.len(), naive.bubbles.len(), "frame {f}");
        // The engine sorts its store in space; the reference does not, so
        // the bubbles are compared by id.
        let mut ours: Vec<_> = bubbles.iter().collect();
        ours.sort_by_key(|b| b.id);
        let mut theirs = naive.bubbles.clone();
        theirs.sort_by_key(|b| b.id);
        for (a, b) in ours.iter().zip(&theirs) {
            assert_eq!(a.id, b.id, "frame {f}: different bubbles");
            assert_eq!(a.radius, b.radius);
            assert!(
                close(a.position, b.position),
                "frame {f}: {} vs {}",
                a.position,
                b.position
            );
            assert!(
                close(a.velocity, b.velocity),
                "frame {f}: {} vs {}",
                a.velocity,
                b.velocity
            );
        }
    }
}

/// Trapped air against its reference: at every step, the engine's enclosed
/// voxels are exactly `enclosed_cells(covered_cells(..))` of the frame (the
/// coverage on the sub-voxel lattice, the flood from the box's faces, the
/// container's walls), on a grid whose origin is moved by `shift` quarter
/// voxels per axis.
fn compare_air(c: &Case, shift: [i32; 3]) {
    use aerate_tests::invariants::{covered_cells, enclosed_cells};
    let mut params = c.params.clone();
    params.emission = aerate_core::Emission::Trapped;
    params.grid_origin = aerate_core::Vec3::new(shift[0] as f32, shift[1] as f32, shift[2] as f32)
        * (0.25 * params.cell_size);
    let mut sim = BubbleSim::new(params.clone()).unwrap();
    for (f, w) in c.frames.iter().enumerate() {
        let s = sim
            .step(
                &WaterFrame::try_new(&w.positions, &w.velocities).unwrap(),
                c.dt,
            )
            .unwrap();
        // The step's invariants too (births only in enclosed air, every
        // bubble with water within its radius plus half a voxel...).
        if let Err(e) = aerate_tests::invariants::check_step(&sim, &s, &w.positions, &w.velocities)
        {
            panic!("frame {f}, origin {}: {e}", params.grid_origin);
        }
        if s.air_skipped {
            continue;
        }
        let reference = enclosed_cells(
            &params,
            &covered_cells(&params, &w.positions, &w.velocities),
        );
        let mut missing: Vec<_> = reference
            .iter()
            .filter(|k| !sim.is_enclosed_air(**k))
            .collect();
        missing.sort_by_key(|k| (k.z, k.y, k.x));
        assert!(
            missing.is_empty(),
            "frame {f}, origin {}: enclosed in the reference, not in the engine: {missing:?}",
            params.grid_origin
        );
        assert_eq!(
            s.enclosed_cells,
            reference.len() as u64,
            "frame {f}, origin {}: the engine encloses voxels the reference does not",
            params.grid_origin
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn sparse_engine_matches_dense_reference(c in case()) {
        compare(&c);
    }

    #[test]
    fn trapped_air_matches_its_dense_reference(c in case(), shift in prop::array::uniform3(-4i32..5)) {
        compare_air(&c, shift);
    }
}

#[test]
fn trapped_air_reference_is_not_vacuous() {
    // Over a fixed set of cases, the reference finds enclosed air (so the
    // comparison above compares something).
    use aerate_tests::invariants::{covered_cells, enclosed_cells};
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::deterministic();
    let mut enclosed = 0;
    for _ in 0..64 {
        let c = case().new_tree(&mut runner).unwrap().current();
        let mut p = c.params.clone();
        p.emission = aerate_core::Emission::Trapped;
        for w in &c.frames {
            enclosed += enclosed_cells(&p, &covered_cells(&p, &w.positions, &w.velocities)).len();
        }
    }
    assert!(enclosed > 50, "enclosed {enclosed}");
}

#[test]
fn dense_reference_agrees_on_a_splash_over_many_frames() {
    use aerate_core::{Aabb, Params, Vec3};
    use aerate_tests::scenes::splash_of;
    let params = Params {
        bounds: Some(Aabb::new(Vec3::splat(-0.05), Vec3::new(1.0, 1.5, 1.0))),
        ..Params::from_spacing(0.04).unwrap()
    };
    let frames: Vec<_> = (0..12)
        .map(|i| splash_of(aerate_tests::seeds::SEED_1 + i, 6000, 0.04))
        .collect();
    let c = Case {
        params,
        frames,
        dt: 1.0 / 25.0,
    };
    compare(&c);
}
