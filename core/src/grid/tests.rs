use super::*;

fn grid(cell: f32) -> Grid {
    Grid::new(&Params {
        cell_size: cell,
        ..Params::default()
    })
}

#[test]
fn floor_division_is_correct_for_negative_coordinates() {
    let g = grid(0.5);
    let m = g.mapping();
    assert_eq!(
        m.cell_of(Vec3::new(0.0, 0.49, 0.5)),
        Some(IVec3::new(0, 0, 1))
    );
    assert_eq!(
        m.cell_of(Vec3::new(-0.01, -0.5, -0.51)),
        Some(IVec3::new(-1, -1, -2))
    );
    assert_eq!(m.centre(IVec3::new(-1, 0, 2)), Vec3::new(-0.25, 0.25, 1.25));
}

#[test]
fn far_coordinates_are_skipped_not_wrapped() {
    let mut g = grid(1e-3);
    let p = [
        Vec3::new(1e30, 0.0, 0.0),
        Vec3::new(3e6, 0.0, 0.0),
        Vec3::ZERO,
    ];
    let v = [Vec3::ZERO; 3];
    let s = g.classify(&p, &v);
    assert_eq!(s.out_of_range, 2);
    assert_eq!(g.water_cell_count(), 1);
    assert!(g.is_water(IVec3::ZERO));
}

#[test]
fn mean_velocity_is_order_independent() {
    let p = [Vec3::splat(0.01), Vec3::splat(0.02), Vec3::splat(0.03)];
    let v = [
        Vec3::new(0.1, 1e-7, 3.0),
        Vec3::new(0.7, 0.3, -2.0),
        Vec3::new(-0.2, 5.0, 1e-3),
    ];
    let mut a = grid(0.1);
    a.classify(&p, &v);
    let mut b = grid(0.1);
    b.classify(&[p[2], p[0], p[1]], &[v[2], v[0], v[1]]);
    let (ca, cb) = (a.get(IVec3::ZERO).unwrap(), b.get(IVec3::ZERO).unwrap());
    assert_eq!(ca.velocity.to_array(), cb.velocity.to_array());
    let exact = (v[0] + v[1] + v[2]) / 3.0;
    assert!((ca.velocity - exact).abs().max_element() < 1e-5);
}

#[test]
fn split_accumulation_merges_to_the_same_grid() {
    let p: alloc::vec::Vec<Vec3> = (0..500)
        .map(|i| {
            Vec3::new(
                (i % 13) as f32 * 0.07,
                (i % 7) as f32 * 0.11,
                (i % 5) as f32 * 0.05,
            )
        })
        .collect();
    let v: alloc::vec::Vec<Vec3> = (0..500)
        .map(|i| Vec3::new(i as f32 * 1e-3, -0.5, (i % 3) as f32))
        .collect();
    let mut whole = grid(0.1);
    whole.classify(&p, &v);
    let mut parts = [grid(0.1), grid(0.1), grid(0.1)];
    let mut merged = grid(0.1);
    for (part, (pc, vc)) in parts.iter_mut().zip(p.chunks(170).zip(v.chunks(170))) {
        part.accumulate(pc, vc);
    }
    for part in &parts {
        merged.merge(part);
    }
    merged.finish();
    assert_eq!(merged.water_cell_count(), whole.water_cell_count());
    for k in whole.water_keys() {
        assert_eq!(merged.get(*k), whole.get(*k));
    }
}

#[test]
fn spheres_that_touch_without_straying_are_in_neighbouring_voxels() {
    let g = grid(1.0);
    let m = g.mapping();
    let key = IVec3::ZERO;
    // Inside its voxel a sphere never strays, whatever its radius.
    assert!(!m.strays_from(Vec3::splat(0.5), 0.9, key));
    // Out by 0.05: strays once its radius passes 0.45.
    assert!(!m.strays_from(Vec3::new(1.05, 0.5, 0.5), 0.44, key));
    assert!(m.strays_from(Vec3::new(1.05, 0.5, 0.5), 0.46, key));
    assert!(m.strays_from(Vec3::new(-0.3, 0.5, 0.5), 0.25, key));
    assert!(m.strays_from(Vec3::new(f32::NAN, 0.5, 0.5), 0.1, key));
    // The claim the sweeps rest on, by brute force: spheres placed within
    // reach of their voxels' faces, which touch while neither strays.
    let mut next = crate::math::test_units(5);
    let mut touching = 0;
    let mut unit = || 2.0 * next() - 1.0;
    for _ in 0..20_000 {
        // Two touching spheres, each given the voxel of a point up to half
        // a voxel from its centre (where a sort could have put it).
        let (ra, rb) = (0.25 * (unit() + 1.0), 0.25 * (unit() + 1.0));
        let pa = Vec3::new(unit(), unit(), unit()) * 3.0;
        let dir = Vec3::new(unit(), unit(), unit()).normalize_or(Vec3::X);
        let pb = pa + dir * (0.99 * (ra + rb));
        let near = |p: Vec3, u: &mut dyn FnMut() -> f32| p + Vec3::new(u(), u(), u()) * 0.5;
        let ka = m.cell_of(near(pa, &mut unit)).unwrap();
        let kb = m.cell_of(near(pb, &mut unit)).unwrap();
        if m.strays_from(pa, ra, ka) || m.strays_from(pb, rb, kb) {
            continue;
        }
        touching += 1;
        let d = (ka - kb).abs();
        assert!(d.max_element() <= 1, "{pa} in {ka}, {pb} in {kb}");
    }
    assert!(touching > 200, "{touching} touching pairs: the cases meet");
}

#[test]
fn the_dense_binning_gives_the_hash_maps_voxels_bit_for_bit() {
    // The dense binning takes two particles at a time on x86_64: against
    // the hash path (one at a time, `CellMapping::cell_of` and
    // `quantize_velocity`), on positions on voxel and sub-voxel faces,
    // negative keys, a flat axis, particles failing the box or the
    // velocity test between others, and odd and even counts.
    use crate::params::Dimension;
    let mut next = crate::math::test_units(9);
    for (case, dimension) in [Dimension::Three, Dimension::Two, Dimension::Three]
        .into_iter()
        .enumerate()
    {
        let params = Params {
            cell_size: 0.25,
            dimension,
            grid_origin: Vec3::new(-0.3, 0.1, 0.0),
            ..Params::default()
        };
        let n = 2001 + case;
        let mut p = alloc::vec::Vec::with_capacity(n);
        let mut v = alloc::vec::Vec::with_capacity(n);
        for i in 0..n {
            let mut q = Vec3::new(next(), next(), next()) * 3.0 - 1.5;
            // On a voxel face, a sub-voxel face (1/32 of a voxel), or just
            // below one.
            match i % 5 {
                0 => q = (q / 0.25).round() * 0.25 + Vec3::new(-0.3, 0.1, 0.0),
                1 => q = (q / (0.25 / 32.0)).round() * (0.25 / 32.0),
                2 => q = Vec3::new(f32::from_bits(q.x.to_bits() - 1), q.y, q.z),
                _ => {}
            }
            let mut w = Vec3::new(next(), next(), next()) * 4.0 - 2.0;
            match i % 97 {
                13 => q.y = f32::NAN,
                29 => w.z = f32::INFINITY,
                41 => w.x = 3e12,
                // Beyond the key range.
                57 => q.x = 1e30,
                _ => {}
            }
            p.push(q);
            v.push(w);
        }
        let mut dense = Grid::new(&params);
        let mut hash = Grid::new(&params);
        hash.set_dense_allowed(false);
        let (a, b) = (dense.classify(&p, &v), hash.classify(&p, &v));
        assert!(dense.is_dense() && !hash.is_dense(), "case {case}");
        assert_eq!(a, b, "case {case}: skipped");
        assert!(a.non_finite > 0 && a.out_of_range > 0, "case {case}: {a:?}");
        assert_eq!(dense.water_cell_count(), hash.water_cell_count());
        let reach = |g: &Grid, k: &CellKey| {
            let i = g.water_keys().iter().position(|x| x == k).unwrap();
            g.water_reach()[i]
        };
        for k in hash.water_keys() {
            let (x, y) = (dense.get(*k).unwrap(), hash.get(*k).unwrap());
            assert_eq!(x.water, y.water, "case {case}, {k}");
            assert_eq!(
                x.velocity.to_array(),
                y.velocity.to_array(),
                "case {case}, {k}"
            );
            assert_eq!(reach(&dense, k), reach(&hash, k), "case {case}, {k}");
        }
    }
}

#[test]
fn a_binning_finished_in_parts_is_the_one_thread_grid_slot_for_slot() {
    // A full block (every slot of the index's rows water: the passes read
    // every slot) and a scattered cloud in a box (under a quarter of the
    // slots water: they pass over empty eights), each binned on 2, 3 and 7
    // workers with the jobs run in order and in reverse, against one thread.
    let mut next = crate::math::test_units(11);
    let block: alloc::vec::Vec<Vec3> = (0..6000)
        .map(|i| {
            Vec3::new(
                (i % 20) as f32 * 0.05,
                (i / 20 % 15) as f32 * 0.05,
                (i / 300) as f32 * 0.05,
            )
        })
        .collect();
    let scattered: alloc::vec::Vec<Vec3> = (0..1000)
        .map(|_| Vec3::new(next(), next(), next()) * 1.6)
        .collect();
    for p in [block, scattered] {
        let v: alloc::vec::Vec<Vec3> = (0..p.len())
            .map(|i| Vec3::new(i as f32 * 1e-3, -0.5, (i % 3) as f32 - next()))
            .collect();
        let params = Params {
            cell_size: 0.1,
            particle_radius: 0.03,
            ..Params::default()
        };
        let mut whole = Grid::new(&params);
        whole.classify(&p, &v);
        assert!(whole.is_dense());
        for workers in [2, 3, 7] {
            for reverse in [false, true] {
                let mut grid = Grid::new(&params);
                let mut others = alloc::vec![Grid::new(&params); workers - 1];
                let mut split = Split::new(workers);
                split.dense_min_chunk = 64;
                let mut calls = 0;
                classify_in_parts(&mut grid, &mut others, (&p, &v), split, &mut |jobs| {
                    calls += 1;
                    if reverse {
                        jobs.iter_mut().rev().for_each(PartJob::run);
                    } else {
                        jobs.iter_mut().for_each(PartJob::run);
                    }
                });
                assert_eq!(calls, 3, "binning, count, write");
                assert!(grid.is_dense());
                assert_eq!(grid.water_keys(), whole.water_keys());
                assert_eq!(grid.water_reach(), whole.water_reach());
                assert_eq!(grid.water_box, whole.water_box);
                assert_eq!(
                    grid.dense.slots, whole.dense.slots,
                    "every slot's voxel index"
                );
                for k in whole.water_keys() {
                    let (a, b) = (grid.get(*k).unwrap(), whole.get(*k).unwrap());
                    assert_eq!(a.water, b.water);
                    assert_eq!(a.velocity.to_array(), b.velocity.to_array());
                }
            }
        }
    }
}
