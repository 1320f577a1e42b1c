//! Merging overlapping bubbles (optional, `Params::merge`).
//!
//! Bubbles are taken in id order. A bubble not yet merged this step looks
//! in the 3x3x3 voxels around its own for unmerged bubbles it overlaps
//! (centre distance below the sum of the radii) and merges with the one of
//! smallest id: the pair becomes one bubble with the summed volume, at the
//! volume-weighted centre, with the volume-weighted velocity (the momentum of
//! air of uniform density), the older age and the smaller id. Each bubble
//! merges at most once per step, so the result depends only on ids and
//! positions, never on store order or thread count. Foam points never merge.
//! With `Params::separate`, a pair whose merged radius would pass
//! `radius_max` does not merge (aerate has no break-up, which keeps bubbles
//! within a size range in a real flow): it is pushed apart instead.

use alloc::vec::Vec;

use crate::bubbles::Bubbles;
use crate::grid::{CellKey, CellMapping};
use crate::math::Vec3;
use crate::params::Container;
use crate::separate::{sort_scale, sweep_pairs};

/// Reused buffers of the merge stage: each bubble's voxel with its id and
/// store index, in voxel order, then the voxels and the radii alone, and
/// the cursors of the large bubbles' windows; the bubbles' store
/// indices in id order; the overlapping pairs and, by bubble, the other of
/// each pair it is in (the starts of each bubble's run, then the runs).
#[derive(Clone, Debug, Default)]
pub(crate) struct MergeScratch {
    cells: Vec<(CellKey, u64, u32)>,
    keys: Vec<CellKey>,
    radii: Vec<f32>,
    windows: crate::separate::Windows,
    order: Vec<(u64, u32)>,
    pairs: Vec<(u32, u32)>,
    starts: Vec<u32>,
    others: Vec<u32>,
    merged: Vec<bool>,
    keep: Vec<bool>,
}

/// Merges overlapping pairs; returns the number of merges. With `contact`
/// (the container and the flattened 2D axis), a merged bubble's sphere is
/// kept clear of the floor and walls, as every bubble's is. In 2D (`flat`)
/// the merged bubble stays on the plane. With `limit`, a pair whose merged
/// radius would pass it does not merge.
///
/// The overlapping pairs are found first, by one sweep over neighbouring
/// voxels that fit the bubbles, as pushing apart sorts them (at physical
/// sizes they hold a few bubbles, not thousands, and the few large ones
/// meet the bubbles a few voxels away: `separate::Wide`); then the bubbles are
/// taken in id order, each merging with its partner of smallest id not
/// yet merged. The pairs are every overlapping pair, so the result does
/// not depend on the voxels.
#[inline(never)]
pub(crate) fn merge(
    bubbles: &mut Bubbles,
    mapping: &CellMapping,
    contact: Option<(&Container, Option<usize>)>,
    (flat, limit): (Option<usize>, Option<f32>),
    s: &mut MergeScratch,
) -> u64 {
    // Compared on volumes: r^3 within limit^3, with room for rounding.
    let cap = limit.map(|r| r * r * r * (1.0 + 1e-6));
    let n = bubbles.len();
    if n < 2 {
        return 0;
    }
    // The voxels pushing apart sorts in (they fit the bubbles), whose
    // sweep and large bubbles' windows meet every overlapping pair.
    let (voxels, wide) = sort_scale(bubbles.radii(), 0.0, mapping).of(mapping);
    s.cells.clear();
    s.order.clear();
    for (i, (p, &id)) in bubbles.positions().iter().zip(bubbles.ids()).enumerate() {
        // Foam points do not merge.
        if !bubbles.foams()[i]
            && let Some(k) = voxels.cell_of(*p)
        {
            s.cells.push((k, id, i as u32));
        }
        s.order.push((id, i as u32));
    }
    s.cells
        .sort_unstable_by_key(|&(k, id, _)| (k.z, k.y, k.x, id));
    s.order.sort_unstable();
    let (pos, radii) = (bubbles.positions(), bubbles.radii());
    s.keys.clear();
    s.keys.extend(s.cells.iter().map(|c| c.0));
    s.radii.clear();
    s.radii.extend(s.cells.iter().map(|c| radii[c.2 as usize]));
    // Every overlapping pair whose merge the limit allows.
    s.pairs.clear();
    let cells = &s.cells;
    let pairs = &mut s.pairs;
    let mut meet = |x: usize, y: usize| {
        let (a, b) = (cells[x].2, cells[y].2);
        let (ra, rb) = (radii[a as usize], radii[b as usize]);
        let reach = ra + rb;
        if pos[a as usize].distance_squared(pos[b as usize]) < reach * reach
            && cap.is_none_or(|c| ra * ra * ra + rb * rb * rb <= c)
        {
            pairs.push((a, b));
        }
    };
    sweep_pairs(&s.keys, |x, y| meet(x as usize, y as usize));
    wide.visit(&s.keys, &s.radii, &mut s.windows, meet);
    // By bubble, the other of each of its pairs (a counting sort).
    s.starts.clear();
    s.starts.resize(n + 1, 0);
    for &(a, b) in s.pairs.iter() {
        s.starts[a as usize + 1] += 1;
        s.starts[b as usize + 1] += 1;
    }
    for i in 1..=n {
        s.starts[i] += s.starts[i - 1];
    }
    s.others.clear();
    s.others.resize(2 * s.pairs.len(), 0);
    for &(a, b) in s.pairs.iter() {
        for (from, to) in [(a, b), (b, a)] {
            let at = &mut s.starts[from as usize];
            s.others[*at as usize] = to;
            *at += 1;
        }
    }
    // The fills moved each start to the next one's place.
    for i in (1..=n).rev() {
        s.starts[i] = s.starts[i - 1];
    }
    s.starts[0] = 0;
    s.merged.clear();
    s.merged.resize(n, false);
    s.keep.clear();
    s.keep.resize(n, true);
    let mut merges = 0;
    for oi in 0..s.order.len() {
        let a = s.order[oi].1 as usize;
        if s.merged[a] {
            continue;
        }
        let ids = bubbles.ids();
        let mut best: Option<(u64, usize)> = None;
        for &j in &s.others[s.starts[a] as usize..s.starts[a + 1] as usize] {
            let j = j as usize;
            if !s.merged[j] && best.is_none_or(|(bid, _)| ids[j] < bid) {
                best = Some((ids[j], j));
            }
        }
        let Some((_, b)) = best else {
            continue;
        };
        let (pa, ra, rb) = (
            bubbles.positions()[a],
            bubbles.radii()[a],
            bubbles.radii()[b],
        );
        let (va, vb) = (ra * ra * ra, rb * rb * rb);
        let total = va + vb;
        let (wa, wb) = (va / total, vb / total);
        let mix = |x: Vec3, y: Vec3| x * wa + y * wb;
        let radius = crate::math::cbrt_f32(total);
        let mut position = mix(pa, bubbles.positions()[b]);
        // In 2D both lie on the plane; the weighted sum may round off it.
        if let Some(axis) = flat {
            position[axis] = pa[axis];
        }
        if let Some((c, flat)) = contact {
            position = c.clamp_sphere(position, radius, flat);
        }
        let merged = crate::bubbles::Bubble {
            position,
            velocity: mix(bubbles.velocities()[a], bubbles.velocities()[b]),
            radius,
            age: bubbles.ages()[a].max(bubbles.ages()[b]),
            id: bubbles.ids()[a].min(bubbles.ids()[b]),
            foam: false,
        };
        bubbles.set(a, merged);
        s.merged[a] = true;
        s.merged[b] = true;
        s.keep[b] = false;
        merges += 1;
    }
    if merges > 0 {
        bubbles.retain_marked(&s.keep);
    }
    merges
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bubbles::Bubble;
    use crate::params::Params;

    fn cloud(n: u64, seed: u64) -> Vec<Bubble> {
        let mut next = crate::math::test_units(seed);
        (0..n)
            .map(|id| Bubble {
                position: Vec3::new(next(), next(), next()) * 0.5,
                velocity: Vec3::new(next() - 0.5, next(), next() - 0.5),
                radius: 0.01 + 0.04 * next(),
                age: next(),
                id: id * 3 + 1,
                foam: false,
            })
            .collect()
    }

    fn run(bs: &[Bubble]) -> (Vec<Bubble>, u64) {
        run_limited(bs, None)
    }

    fn run_limited(bs: &[Bubble], limit: Option<f32>) -> (Vec<Bubble>, u64) {
        let p = Params {
            cell_size: 0.1,
            ..Params::default()
        };
        let mut store = Bubbles::new();
        for b in bs {
            store.push(*b);
        }
        let mut s = MergeScratch::default();
        let m = merge(
            &mut store,
            &CellMapping::new(&p),
            None,
            (None, limit),
            &mut s,
        );
        let mut out: Vec<Bubble> = store.iter().collect();
        out.sort_by_key(|b| b.id);
        (out, m)
    }

    #[test]
    fn merging_keeps_volume_and_momentum_and_ignores_store_order() {
        for seed in 1..20 {
            let bs = cloud(300, seed);
            let volume = |v: &[Bubble]| v.iter().map(|b| f64::from(b.radius).powi(3)).sum::<f64>();
            let momentum = |v: &[Bubble]| {
                v.iter().fold([0.0f64; 3], |mut m, b| {
                    let w = f64::from(b.radius).powi(3);
                    for (slot, v) in m.iter_mut().zip(b.velocity.to_array()) {
                        *slot += w * f64::from(v);
                    }
                    m
                })
            };
            let (after, merges) = run(&bs);
            assert!(merges > 10, "seed {seed}: only {merges} merges");
            assert_eq!(after.len() as u64 + merges, bs.len() as u64);
            let (v0, v1) = (volume(&bs), volume(&after));
            assert!((v1 / v0 - 1.0).abs() < 1e-6, "volume {v0} -> {v1}");
            let (m0, m1) = (momentum(&bs), momentum(&after));
            for a in 0..3 {
                assert!(
                    (m1[a] - m0[a]).abs() <= 1e-6 * v0,
                    "momentum {m0:?} -> {m1:?}"
                );
            }
            let mut ids: Vec<u64> = after.iter().map(|b| b.id).collect();
            ids.dedup();
            assert_eq!(ids.len(), after.len());
            // The same bubbles in reverse store order merge the same way.
            let mut rev = bs.clone();
            rev.reverse();
            let (again, m2) = run(&rev);
            assert_eq!(m2, merges);
            assert_eq!(again, after);
        }
    }

    #[test]
    fn with_a_limit_no_merge_passes_it() {
        for seed in 1..10 {
            let bs = cloud(300, seed);
            let (free, m) = run(&bs);
            assert!(free.iter().any(|b| b.radius > 0.045), "seed {seed}");
            let (capped, mc) = run_limited(&bs, Some(0.045));
            assert!(mc > 0 && mc < m, "seed {seed}: {mc} of {m}");
            for b in &capped {
                assert!(
                    b.radius <= 0.045 * (1.0 + 1e-5)
                        || bs.iter().any(|o| o.id == b.id && o.radius == b.radius)
                );
            }
        }
    }

    #[test]
    fn merged_2d_bubbles_stay_on_their_plane() {
        // A plane off zero (a grid origin at -0.0125 m, found by fuzzing):
        // the volume-weighted mean of equal coordinates can round off it.
        let z = -0.0125f32;
        let bs: Vec<Bubble> = cloud(300, 5)
            .into_iter()
            .map(|mut b| {
                b.position.z = z;
                b.velocity.z = 0.0;
                b
            })
            .collect();
        let p = Params {
            cell_size: 0.1,
            ..Params::default()
        };
        let mut store: Bubbles = bs.iter().copied().collect();
        let m = merge(
            &mut store,
            &CellMapping::new(&p),
            None,
            (Some(2), None),
            &mut MergeScratch::default(),
        );
        assert!(m > 10);
        assert!(store.positions().iter().all(|x| x.z == z));
    }

    #[test]
    fn merges_are_those_of_the_rule_by_brute_force_at_any_voxel_size() {
        // Sizes spread over a decade in water voxels from 0.1 to 2 m, and a
        // few large bubbles among small ones (which the voxels fit: the
        // large ones meet bubbles voxels away), some bubbles foam: against
        // the rule itself, pair by pair, in id order.
        for (seed, cell, few_large) in [
            (1u64, 0.1f32, false),
            (2, 0.5, false),
            (3, 2.0, false),
            (4, 0.5, true),
            (5, 1.0, true),
        ] {
            let bs: Vec<Bubble> = cloud(800, seed)
                .into_iter()
                .map(|mut b| {
                    b.radius = if !few_large {
                        0.005 + 0.045 * b.age * b.age
                    } else if b.id % 80 == 1 {
                        0.05
                    } else {
                        b.position *= 0.5;
                        0.005 + 0.005 * b.age
                    };
                    b.foam = b.id % 17 == 0;
                    b
                })
                .collect();
            let radii: Vec<f32> = bs.iter().map(|b| b.radius).collect();
            let water = CellMapping::new(&Params {
                cell_size: cell,
                ..Params::default()
            });
            let (_, wide) = sort_scale(&radii, 0.0, &water).of(&water);
            assert_eq!(wide.reach > 0, few_large, "seed {seed}");
            let mut want: Vec<Bubble> = bs.clone();
            want.sort_by_key(|b| b.id);
            let mut merged = alloc::vec![false; want.len()];
            let mut gone = alloc::vec![false; want.len()];
            for a in 0..want.len() {
                if merged[a] || want[a].foam {
                    continue;
                }
                let best = (0..want.len()).find(|&j| {
                    let (x, y) = (&want[a], &want[j]);
                    let reach = x.radius + y.radius;
                    j != a
                        && !merged[j]
                        && !y.foam
                        && x.position.distance_squared(y.position) < reach * reach
                });
                let Some(b) = best else { continue };
                let (x, y) = (want[a], want[b]);
                merged[a] = true;
                merged[b] = true;
                gone[b] = true;
                // The merged bubble's fields are the stage's arithmetic;
                // the rule is which pairs merge: the id and the partner.
                want[a].id = x.id.min(y.id);
                want[a].radius = f32::NAN;
            }
            let p = Params {
                cell_size: cell,
                ..Params::default()
            };
            let mut store: Bubbles = bs.iter().copied().collect();
            merge(
                &mut store,
                &CellMapping::new(&p),
                None,
                (None, None),
                &mut MergeScratch::default(),
            );
            let mut got: Vec<Bubble> = store.iter().collect();
            got.sort_by_key(|b| b.id);
            let kept: Vec<&Bubble> = want
                .iter()
                .zip(&gone)
                .filter(|(_, g)| !**g)
                .map(|(b, _)| b)
                .collect();
            assert_eq!(got.len(), kept.len(), "seed {seed}");
            let mut merges = 0;
            for (g, w) in got.iter().zip(kept) {
                assert_eq!(g.id, w.id, "seed {seed}");
                if w.radius.is_nan() {
                    merges += 1;
                    assert!(g.radius > 0.005);
                } else {
                    assert_eq!(g, w, "seed {seed}");
                }
            }
            assert!(merges > 20, "seed {seed}: {merges} merges");
        }
    }

    #[test]
    fn bubbles_apart_do_not_merge() {
        let bs: Vec<Bubble> = (0..10)
            .map(|i| Bubble {
                position: Vec3::new(i as f32 * 0.1, 0.0, 0.0),
                velocity: Vec3::ZERO,
                radius: 0.049,
                age: 0.0,
                id: i,
                foam: false,
            })
            .collect();
        assert_eq!(run(&bs).1, 0);
    }
}
