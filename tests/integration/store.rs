//! Property 6: the struct-of-arrays store behaves like a `Vec<Bubble>`.

use aerate_core::{Bubble, Bubbles, Vec3};
use proptest::prelude::*;

#[derive(Clone, Debug)]
enum Op {
    Push(f32, u64),
    SwapRemove(usize),
    Retain(u64),
    Permute(u64),
    Clear,
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        6 => (-10.0f32..10.0, any::<u64>()).prop_map(|(x, id)| Op::Push(x, id)),
        3 => any::<usize>().prop_map(Op::SwapRemove),
        1 => (1u64..5).prop_map(Op::Retain),
        1 => any::<u64>().prop_map(Op::Permute),
        1 => Just(Op::Clear),
    ]
}

fn bubble(x: f32, id: u64) -> Bubble {
    Bubble {
        position: Vec3::new(x, -x, 2.0 * x),
        velocity: Vec3::new(0.5 * x, 1.0, x),
        radius: x.abs(),
        age: x * x,
        id,
        foam: x > 0.5,
    }
}

proptest! {
    #[test]
    fn soa_store_matches_vec_model(ops in prop::collection::vec(op(), 0..200)) {
        let mut store = Bubbles::new();
        let mut model: Vec<Bubble> = Vec::new();
        for op in ops {
            match op {
                Op::Push(x, id) => {
                    store.push(bubble(x, id));
                    model.push(bubble(x, id));
                }
                Op::SwapRemove(i) if !model.is_empty() => {
                    let i = i % model.len();
                    let last = model.len() - 1;
                    model.swap_remove(i);
                    let moved = store.swap_remove(i);
                    prop_assert_eq!(moved, (i != last).then_some(last));
                }
                Op::SwapRemove(_) => {}
                Op::Retain(m) => {
                    model.retain(|b| b.id % m != 0);
                    store.retain(|b| b.id % m != 0);
                }
                Op::Permute(seed) => {
                    // A permutation from the seed: bubble i moves to dest[i].
                    let mut rng = aerate_tests::scenes::SplitMix::new(seed);
                    let mut dest: Vec<u32> = (0..model.len() as u32).collect();
                    for i in (1..dest.len()).rev() {
                        dest.swap(i, rng.below(i + 1));
                    }
                    let mut moved = model.clone();
                    for (i, &d) in dest.iter().enumerate() {
                        moved[d as usize] = model[i];
                    }
                    model = moved;
                    prop_assert!(store.permute_to(&mut dest));
                }
                Op::Clear => {
                    model.clear();
                    store.clear();
                }
            }
            prop_assert_eq!(store.len(), model.len());
            let got: Vec<Bubble> = store.iter().collect();
            prop_assert_eq!(&got, &model);
            let ids: Vec<u64> = model.iter().map(|b| b.id).collect();
            prop_assert_eq!(store.ids(), ids.as_slice());
            prop_assert_eq!(store.positions().len(), model.len());
        }
    }
}
