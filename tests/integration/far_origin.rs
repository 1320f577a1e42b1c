//! A pool at x = 1e5 m behaves like the same pool at the origin.

use aerate_core::spec::CellMapping;
use aerate_core::{Aabb, BubbleSim, IVec3, Params, Vec3, WaterFrame};

/// Water in a 2 m box with an overhang, on coordinates that are exact in f32
/// both at the origin and at 1e5 m (multiples of 1/64 m), moving at an exact
/// velocity, so both runs compute exactly the same numbers.
fn scene(offset: f32, frame: u32) -> (Vec<Vec3>, Vec<Vec3>) {
    let mut p = Vec::new();
    for i in 0..32 {
        for k in 0..32 {
            for j in (0..8).chain(20 + (frame % 3)..30) {
                p.push(Vec3::new(
                    offset + i as f32 / 16.0,
                    j as f32 / 16.0,
                    k as f32 / 16.0 - 1.0,
                ));
            }
        }
    }
    let v = vec![Vec3::new(0.25, 0.0, 0.0); p.len()];
    (p, v)
}

fn run(offset: f32) -> (Vec<Vec<IVec3>>, Vec<Vec<Vec3>>) {
    let params = Params {
        cell_size: 0.25,
        buoyancy: 0.0,
        emission: aerate_core::Emission::Paper,
        bounds: Some(Aabb::new(
            Vec3::new(offset, 0.0, -1.0),
            Vec3::new(offset + 2.0, 2.0, 1.0),
        )),
        ..Params::default()
    };
    let mapping = CellMapping::new(&params);
    let mut sim = BubbleSim::new(params).unwrap();
    let (mut keys, mut pos) = (Vec::new(), Vec::new());
    for f in 0..6 {
        let (p, v) = scene(offset, f);
        sim.step(&WaterFrame::try_new(&p, &v).unwrap(), 0.25)
            .unwrap();
        keys.push(
            sim.bubbles()
                .positions()
                .iter()
                .map(|x| mapping.cell_of(*x).unwrap())
                .collect(),
        );
        pos.push(sim.bubbles().positions().to_vec());
    }
    (keys, pos)
}

#[test]
fn far_from_origin_pool_behaves_like_one_at_origin() {
    let (k0, p0) = run(0.0);
    let (k1, p1) = run(1e5);
    assert!(
        k0.iter().map(Vec::len).sum::<usize>() > 50,
        "the scene must emit bubbles"
    );
    let shift = IVec3::new(400_000, 0, 0);
    for (a, b) in k0.iter().zip(&k1) {
        let shifted: Vec<_> = a.iter().map(|k| *k + shift).collect();
        assert_eq!(&shifted, b);
    }
    for (a, b) in p0.iter().zip(&p1) {
        for (x, y) in a.iter().zip(b) {
            assert_eq!(*x + Vec3::new(1e5, 0.0, 0.0), *y);
        }
    }
}
