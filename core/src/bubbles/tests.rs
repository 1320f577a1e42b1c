use super::*;

fn b(id: u64) -> Bubble {
    Bubble {
        position: Vec3::splat(id as f32),
        velocity: Vec3::X,
        radius: 0.1,
        age: 0.0,
        id,
        foam: false,
    }
}

#[test]
fn permute_from_takes_each_place_from_its_source() {
    let mut s: Bubbles = (0..6).map(b).collect();
    let mut src = [3, 0, 5, 1, 2, 4];
    assert!(s.permute_from(&mut src));
    assert_eq!(s.ids(), &[3, 0, 5, 1, 2, 4]);
    assert_eq!(src, [0, 1, 2, 3, 4, 5]);
    for (i, &id) in s.ids().iter().enumerate() {
        assert_eq!(s.get(i).unwrap(), b(id));
    }
    let mut s: Bubbles = (0..4).map(b).collect();
    assert!(!s.permute_from(&mut [1, 1, 2, 3]));
    assert!(!s.permute_from(&mut [0, 1, 2, 4]));
    assert!(!s.permute_from(&mut [0, 1, 2]));
}

#[test]
fn permute_to_moves_every_column_and_refuses_non_permutations() {
    let mut s: Bubbles = (0..6).map(b).collect();
    let mut dest = [1, 3, 4, 0, 5, 2];
    assert!(s.permute_to(&mut dest));
    assert_eq!(s.ids(), &[3, 0, 5, 1, 2, 4]);
    assert_eq!(dest, [0, 1, 2, 3, 4, 5]);
    for (i, &id) in s.ids().iter().enumerate() {
        assert_eq!(s.get(i).unwrap(), b(id));
    }
    for bad in [
        &mut [0, 1, 1, 2, 3, 4][..],
        &mut [0, 1, 2],
        &mut [0, 1, 2, 3, 4, 6],
    ] {
        let mut t = s.clone();
        assert!(!t.permute_to(bad));
        let mut ids = t.ids().to_vec();
        ids.sort_unstable();
        assert_eq!(ids, [0, 1, 2, 3, 4, 5], "the same bubbles");
    }
}

#[test]
fn permute_with_gives_the_swaps_store_bit_for_bit() {
    // Every field distinct and odd bit patterns: ids with the high word
    // set and low words that are NaN patterns as floats, negative zero,
    // subnormals, foam on every third.
    let odd = |k: u64| Bubble {
        position: Vec3::new(-0.0, f32::from_bits(k as u32 + 1), k as f32 * 1e-3),
        velocity: Vec3::new(k as f32, -(k as f32), f32::MIN_POSITIVE / 4.0),
        radius: 1e-3 + k as f32,
        age: 0.5 * k as f32,
        id: (0xffc0_0001u64 + k) | (k << 40),
        foam: k.is_multiple_of(3),
    };
    let bits = |s: &Bubbles| -> Vec<[u64; 10]> {
        s.iter()
            .map(|b| {
                let [px, py, pz] = b.position.to_array().map(|x| u64::from(x.to_bits()));
                let [vx, vy, vz] = b.velocity.to_array().map(|x| u64::from(x.to_bits()));
                let (r, a) = (b.radius.to_bits().into(), b.age.to_bits().into());
                [px, py, pz, vx, vy, vz, r, a, b.id, u64::from(b.foam)]
            })
            .collect()
    };
    let mut spare = Vec::new();
    let mut state = 0x2545_f491_4f6c_dd1du64;
    for n in [2usize, 3, 17, 200] {
        let store: Bubbles = (0..n as u64).map(odd).collect();
        for _ in 0..20 {
            // A random permutation (Fisher-Yates on an xorshift stream).
            let mut map: Vec<u32> = (0..n as u32).collect();
            for i in (1..n).rev() {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                map.swap(i, (state % (i as u64 + 1)) as usize);
            }
            for to in [true, false] {
                let mut swapped = store.clone();
                let mut m = map.clone();
                assert!(if to {
                    swapped.permute_to(&mut m)
                } else {
                    swapped.permute_from(&mut m)
                });
                let mut moved = store.clone();
                assert!(moved.permute_with(&map, to, &mut spare));
                assert_eq!(bits(&moved), bits(&swapped), "n {n}, to {to}");
            }
        }
        // Not a permutation: refused, the store as it was.
        let mut bad: Vec<u32> = (0..n as u32).collect();
        bad[n - 1] = 0;
        for map in [&bad[..], &bad[1..], &[n as u32; 1][..]] {
            let mut t = store.clone();
            assert!(!t.permute_with(map, true, &mut spare));
            assert!(!t.permute_with(map, false, &mut spare));
            assert_eq!(bits(&t), bits(&store));
        }
    }
}

#[test]
fn swap_remove_reports_the_moved_index() {
    let mut s: Bubbles = (0..4).map(b).collect();
    assert_eq!(s.swap_remove(1), Some(3));
    assert_eq!(s.ids(), &[0, 3, 2]);
    assert_eq!(s.swap_remove(2), None);
    assert_eq!(s.ids(), &[0, 3]);
    assert_eq!(s.get(1).unwrap().position, Vec3::splat(3.0));
}
