//! The bubbles in voxel order, for pushing apart: the sort that puts the
//! store in that order (and the voxel of each bubble's next position), the
//! sweep that meets every pair of neighbouring voxels through forward
//! cursors, and the galloping walk around one bubble.

use alloc::vec::Vec;
use core::ops::Range;

use super::{SeparateScratch, Separation};
use crate::bubbles::Bubbles;
use crate::grid::CellKey;

/// Sort order of voxels: z, then y, then x (x varies fastest), the order of
/// the store's own spatial sort, so the sort here finds runs in place.
#[inline]
pub(super) fn order(k: CellKey) -> (i32, i32, i32) {
    (k.z, k.y, k.x)
}

/// Calls `f(j)` for every bubble `j` in the voxel of bubble `i` or a
/// neighbouring one (`i` itself included), in the order of `cells`, for
/// bubbles `i` taken in that order: each of the nine rows of voxels
/// (`x - 1..=x + 1`) starts at or after where it started for the bubble
/// before, so a cursor a row seeks it from there by galloping (doubling
/// steps, then halving): a few bubbles cost a few searches, and many
/// bubbles a walk of the list.
pub(super) struct Around {
    cursors: [usize; 9],
}

impl Around {
    pub(super) fn new() -> Self {
        Self { cursors: [0; 9] }
    }

    #[inline(always)]
    pub(super) fn visit(&mut self, cells: &[CellKey], i: usize, mut f: impl FnMut(usize)) {
        let key = cells[i];
        let mut rows = self.cursors.iter_mut();
        for dz in -1..=1 {
            for dy in -1..=1 {
                let Some(c) = rows.next() else { return };
                let (Some(z), Some(y)) = (key.z.checked_add(dz), key.y.checked_add(dy)) else {
                    continue;
                };
                let lo = (z, y, key.x.saturating_sub(1));
                let hi = (z, y, key.x.saturating_add(1));
                *c = seek(cells, *c, lo);
                let mut j = *c;
                while j < cells.len() && order(cells[j]) <= hi {
                    f(j);
                    j += 1;
                }
            }
        }
    }
}

/// The first index from `at` on whose voxel is not before `lo` (every
/// voxel before `at` is).
#[inline(always)]
pub(super) fn seek(cells: &[CellKey], mut at: usize, lo: (i32, i32, i32)) -> usize {
    let mut end = at;
    let mut step = 1;
    while end < cells.len() && order(cells[end]) < lo {
        at = end + 1;
        end = at + step;
        step *= 2;
    }
    let end = end.min(cells.len());
    at + cells[at..end].partition_point(|&c| order(c) < lo)
}

/// Voxel of the bubbles the rounds leave alone (no voxel is this one).
const NONE: CellKey = CellKey::new(i32::MIN, i32::MIN, i32::MIN);

/// Puts the store in the rounds' order and fills `s.cells` with the voxel
/// of each bubble's next position (`x + v dt`): first the old bubbles
/// (not this step's `fresh` ones) that are not foam and whose next
/// position has a voxel, sorted by (voxel, id), so that `s.cells[k]` is the
/// voxel of the bubble at `k` and the rounds read the positions in
/// sequence; then the other old bubbles, then the new ones (the last
/// `fresh`, where `BubbleSim::step` appends them, so that callers find them
/// there), both in their order. The order depends on the bubbles only;
/// with the water's voxels (a scale of 1) it refines the sort stage's rows.
/// New bubbles join the rounds from the step after their birth. `again`
/// says the store is in this step's last sort's order but for the bubbles
/// that strayed: nearly sorted, an insertion sort finishes it; else a
/// counting sort by row of voxels ([`sort_by_rows`]) or, for bubbles far
/// apart, a comparison sort. Each gives the one (voxel, id) order.
pub(super) fn sort_cells(
    bubbles: &mut Bubbles,
    sep: &Separation<'_>,
    s: &mut SeparateScratch,
    order_of: &mut Vec<u32>,
    again: bool,
) {
    let Separation {
        mapping, dt, fresh, ..
    } = *sep;
    let n = bubbles.len();
    let old = n - fresh.min(n);
    // Each old bubble's voxel, by store index (NONE when left alone).
    s.cells.clear();
    // Exactly what a store of this size needs (growth by doubling would
    // keep up to twice that).
    s.cells.reserve(n);
    let (pos, vel, foams) = (bubbles.positions(), bubbles.velocities(), bubbles.foams());
    s.cells.extend((0..old).map(|i| {
        if foams[i] {
            NONE
        } else {
            mapping.cell_of(pos[i] + vel[i] * dt).unwrap_or(NONE)
        }
    }));
    // The store index of each place: the bubbles the rounds meet, sorted;
    // then the rest in their order.
    order_of.clear();
    order_of.extend((0..old as u32).filter(|&i| s.cells[i as usize] != NONE));
    let met = order_of.len();
    order_of.extend((0..n as u32).filter(|&i| i as usize >= old || s.cells[i as usize] == NONE));
    let ids = bubbles.ids();
    let cells = &s.cells;
    let cmp = |&a: &u32, &b: &u32| {
        order(cells[a as usize])
            .cmp(&order(cells[b as usize]))
            .then_with(|| ids[a as usize].cmp(&ids[b as usize]))
    };
    let sorted = &mut order_of[..met];
    if again && nearly_sorted(sorted, cmp) {
        insertion_sort(sorted, cmp);
    } else if !sort_by_rows(sorted, cells, ids, &mut s.rows) {
        sorted.sort_unstable_by(cmp);
    }
    if order_of.iter().enumerate().any(|(k, &i)| k as u32 != i) {
        // The voxels are read no more: their buffer carries the columns.
        let done = bubbles.permute_with(order_of, false, &mut s.cells);
        debug_assert!(done, "a sort gives a permutation");
    }
    // The voxels in the new order (the same arithmetic on the same values).
    s.cells.clear();
    let (pos, vel) = (bubbles.positions(), bubbles.velocities());
    s.cells
        .extend((0..met).map(|k| mapping.cell_of(pos[k] + vel[k] * dt).unwrap_or(NONE)));
}

/// Sorts the store indices of the bubbles the rounds meet by (voxel, id)
/// into `out` (which holds them in store order): a counting sort by row of
/// voxels (z, then y) over the box of their rows, then each row by (x, id),
/// each row in store order first (nearly sorted, from the last step's
/// sort). False, with `out` as it was, when that box has more rows than
/// half the bubbles (and 64): far-apart bubbles, whose rows would cost
/// more than a comparison sort (a row costs 4 B and a look; that sort, 17
/// comparisons a bubble for 100k). `cells` holds each old bubble's voxel
/// by store index, [`NONE`] for those left alone; `rows` is the counters'
/// buffer.
fn sort_by_rows(out: &mut [u32], cells: &[CellKey], ids: &[u64], rows: &mut Vec<u32>) -> bool {
    let (mut lo, mut hi) = ((i32::MAX, i32::MAX), (i32::MIN, i32::MIN));
    for &i in out.iter() {
        let c = cells[i as usize];
        lo = (lo.0.min(c.z), lo.1.min(c.y));
        hi = (hi.0.max(c.z), hi.1.max(c.y));
    }
    if out.is_empty() {
        return true;
    }
    let ny = i64::from(hi.1) - i64::from(lo.1) + 1;
    let count = (i64::from(hi.0) - i64::from(lo.0) + 1).saturating_mul(ny);
    if count > (out.len() / 2 + 64) as i64 {
        return false;
    }
    let row = |c: CellKey| {
        ((i64::from(c.z) - i64::from(lo.0)) * ny + (i64::from(c.y) - i64::from(lo.1))) as usize
    };
    rows.clear();
    rows.resize(count as usize + 1, 0);
    for &i in out.iter() {
        rows[row(cells[i as usize]) + 1] += 1;
    }
    for r in 1..rows.len() {
        rows[r] += rows[r - 1];
    }
    // The bubbles met, in store order: `out`'s own order, regenerated.
    for (i, &c) in cells.iter().enumerate() {
        if c != NONE {
            let at = &mut rows[row(c)];
            out[*at as usize] = i as u32;
            *at += 1;
        }
    }
    // Each row, `rows[r - 1]..rows[r]` now, by (x, id).
    let mut start = 0;
    for &end in rows.iter().take(count as usize) {
        out[start..end as usize].sort_unstable_by(|&a, &b| {
            (cells[a as usize].x, ids[a as usize]).cmp(&(cells[b as usize].x, ids[b as usize]))
        });
        start = end as usize;
    }
    true
}

/// Whether `v` is out of order (by `cmp`) in at most one place in
/// [`NEARLY`] (and a few more): a sort again within a step, whose store is
/// in the last sort's order but for the bubbles that strayed.
fn nearly_sorted<T>(v: &[T], cmp: impl Fn(&T, &T) -> core::cmp::Ordering) -> bool {
    let allowed = v.len() / NEARLY + 4;
    let mut descents = 0;
    for w in v.windows(2) {
        if cmp(&w[0], &w[1]) == core::cmp::Ordering::Greater {
            descents += 1;
            if descents > allowed {
                return false;
            }
        }
    }
    true
}

/// A sort again within a step takes the insertion sort when at most one
/// element in this many is out of order.
const NEARLY: usize = 16;

/// Sorts `v` by `cmp` (a total order: the sort of voxels and ids has no
/// ties, so every sort gives the same order), moving each element left
/// past the larger ones before it: a few comparisons an element in order,
/// and the distance moved for the others.
fn insertion_sort<T: Copy>(v: &mut [T], cmp: impl Fn(&T, &T) -> core::cmp::Ordering) {
    for i in 1..v.len() {
        let x = v[i];
        let mut j = i;
        while j > 0 && cmp(&v[j - 1], &x) == core::cmp::Ordering::Greater {
            v[j] = v[j - 1];
            j -= 1;
        }
        v[j] = x;
    }
}

/// The bubbles of a run of voxels after the one a sweep is at, in one row
/// of voxels: from `start` on (where no voxel is before the row's part in
/// [`order`]), while their voxels are in row (`z`, `y`) up to `last_x`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Span {
    start: usize,
    z: i32,
    y: i32,
    last_x: i32,
}

impl Span {
    /// The store indices of the span's bubbles, found as they are met (the
    /// test for the end is the loop's own, with no pass before it). From
    /// `start` on the voxels come in order and none is before the row, so
    /// a voxel is in the span exactly when it is in the row up to `last_x`.
    #[inline(always)]
    pub(super) fn iter(self, cells: &[CellKey]) -> impl Iterator<Item = usize> + '_ {
        (self.start..cells.len()).take_while(move |&j| {
            let c = cells[j];
            c.z == self.z && c.y == self.y && c.x <= self.last_x
        })
    }
}

/// Calls `f(own, after)` for each voxel of `cells` (sorted by
/// [`sort_cells`]), in order: `own` the store indices of its bubbles, and
/// `after` those of the bubbles in the 13 neighbouring voxels after it, as
/// five spans: the next voxel along x, then the forward rows (dz, dy) of
/// (0, 1), (1, -1), (1, 0) and (1, 1), each spanning x - 1..=x + 1 (empty
/// spans where there are none). Four cursors, one a row, only move
/// forward. The pairs of a voxel are met in the order of [`sweep`]'s.
#[inline(always)]
pub(super) fn sweep_voxels(cells: &[CellKey], mut f: impl FnMut(Range<usize>, &[Span; 5])) {
    // Forward neighbour rows (dz, dy), each spanning x - 1..=x + 1; the
    // voxel's own row is read from the voxel after it.
    const ROWS: [(i32, i32); 4] = [(0, 1), (1, -1), (1, 0), (1, 1)];
    let none = Span {
        start: cells.len(),
        z: 0,
        y: 0,
        last_x: 0,
    };
    let mut cursors = [0usize; 4];
    let mut after = [none; 5];
    let mut start = 0;
    while start < cells.len() {
        let key = cells[start];
        let mut end = start + 1;
        while end < cells.len() && cells[end] == key {
            end += 1;
        }
        // The next voxel along x in the same row: after this voxel's own
        // bubbles, those of voxels up to it are in it.
        after[0] = match key.x.checked_add(1) {
            Some(x) => Span {
                start: end,
                z: key.z,
                y: key.y,
                last_x: x,
            },
            None => none,
        };
        for ((c, &(dz, dy)), span) in cursors.iter_mut().zip(&ROWS).zip(&mut after[1..]) {
            let (Some(z), Some(y)) = (key.z.checked_add(dz), key.y.checked_add(dy)) else {
                *span = none;
                continue;
            };
            let lo = (z, y, key.x.saturating_sub(1));
            // The voxels come in order, so the rows' starts only move on.
            while *c < cells.len() && order(cells[*c]) < lo {
                *c += 1;
            }
            *span = Span {
                start: *c,
                z,
                y,
                last_x: key.x.saturating_add(1),
            };
        }
        f(start..end, &after);
        start = end;
    }
}

/// Calls `f(a, b)` for every pair of store indices whose voxels are the
/// same or neighbours, once each, in the order of `cells` (sorted by
/// [`sort_cells`]): each voxel with itself (`a` before `b`), then with
/// each of [`sweep_voxels`]'s spans after it in turn, a bubble `b` of
/// the span with each `a` of the voxel: the rounds' order. The plain
/// full sweep ([`super::FullSweep::voxel`] is the fast one).
pub(crate) fn sweep(cells: &[CellKey], mut f: impl FnMut(u32, u32)) {
    sweep_voxels(cells, |own, after| {
        for i in own.clone() {
            for j in i + 1..own.end {
                f(i as u32, j as u32);
            }
        }
        for span in after {
            for j in span.iter(cells) {
                for i in own.clone() {
                    f(i as u32, j as u32);
                }
            }
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bubbles::Bubble;
    use crate::grid::CellMapping;
    use crate::math::Vec3;
    use crate::params::Params;
    use crate::separate::tests::cloud;

    /// A separation over `mapping` with a time step of 1 s and no new bubbles.
    fn sep_of(mapping: &CellMapping) -> Separation<'_> {
        Separation {
            mapping,
            contact: None,
            flat: None,
            up: 1,
            dt: 1.0,
            parting: crate::separate::tests::parting(),
            radius_max: 0.0,
            fresh: 0,
        }
    }

    /// The ids of two bubbles, smaller first, if their spheres overlap.
    fn touching(a: &Bubble, b: &Bubble) -> Option<(u64, u64)> {
        let reach = a.radius + b.radius;
        (a.position.distance_squared(b.position) < reach * reach)
            .then(|| (a.id.min(b.id), a.id.max(b.id)))
    }

    /// Every overlapping pair of `bs` by brute force, sorted.
    fn overlapping(bs: &[Bubble]) -> Vec<(u64, u64)> {
        let mut pairs: Vec<(u64, u64)> = (0..bs.len())
            .flat_map(|i| bs[i + 1..].iter().filter_map(move |b| touching(&bs[i], b)))
            .collect();
        pairs.sort_unstable();
        pairs
    }

    #[test]
    fn the_sweep_meets_every_overlapping_pair_once() {
        // Against brute force.
        for seed in 1..10 {
            let bs = cloud(400, seed);
            let mut store: Bubbles = bs.iter().copied().collect();
            let p = Params {
                cell_size: 0.1,
                ..Params::default()
            };
            let mut s = SeparateScratch::default();
            sort_cells(
                &mut store,
                &sep_of(&CellMapping::new(&p)),
                &mut s,
                &mut Vec::new(),
                false,
            );
            let sorted: Vec<Bubble> = store.iter().collect();
            let mut found = Vec::new();
            sweep(&s.cells, |a, b| {
                found.extend(touching(&sorted[a as usize], &sorted[b as usize]));
            });
            found.sort_unstable();
            let want = overlapping(&bs);
            assert!(want.len() > 50, "seed {seed}: {} pairs", want.len());
            assert_eq!(found, want, "seed {seed}");
        }
    }

    /// A broad spread of sizes (`broad_cloud`) sorted in voxels that fit
    /// the small ones: the bubbles as made, the sorted store, the large
    /// bubbles' reach and the scratch the sort filled.
    fn sorted_broad_cloud(
        seed: u64,
    ) -> (Vec<Bubble>, Bubbles, crate::separate::Wide, SeparateScratch) {
        let bs = crate::separate::tests::broad_cloud(800, seed);
        let mut store: Bubbles = bs.iter().copied().collect();
        let water = CellMapping::new(&Params {
            cell_size: 0.5,
            ..Params::default()
        });
        let (mapping, wide) = super::super::sort_scale(store.radii(), 0.0, &water).of(&water);
        let mut s = SeparateScratch::default();
        sort_cells(
            &mut store,
            &sep_of(&mapping),
            &mut s,
            &mut Vec::new(),
            false,
        );
        (bs, store, wide, s)
    }

    #[test]
    fn the_sweep_and_the_large_bubbles_windows_meet_every_overlapping_pair_once() {
        // A broad spread of sizes in voxels that fit the small ones,
        // against brute force.
        for seed in 1..6 {
            let (bs, store, wide, mut s) = sorted_broad_cloud(seed);
            assert!(wide.reach > 1, "seed {seed}");
            let sorted: Vec<Bubble> = store.iter().collect();
            let mut found = Vec::new();
            let mut touch = |a: usize, b: usize| found.extend(touching(&sorted[a], &sorted[b]));
            sweep(&s.cells, |a, b| touch(a as usize, b as usize));
            wide.visit(&s.cells, store.radii(), &mut s.windows, |a, b| {
                assert!(a < b);
                touch(a, b);
            });
            found.sort_unstable();
            let want = overlapping(&bs);
            let large = bs.iter().filter(|b| wide.is_large(b.radius)).count();
            assert!(
                want.len() > 200 && large > 5,
                "seed {seed}: {} pairs",
                want.len()
            );
            assert_eq!(found, want, "seed {seed}");
        }
    }

    #[test]
    fn the_windows_from_some_bubbles_meet_each_of_their_pairs_once() {
        // A fast sweep's windows: from every third bubble (small or large),
        // each overlapping pair with one of them and one large, beyond the
        // neighbouring voxels, once; against brute force.
        for seed in 1..6 {
            let (_, store, wide, mut s) = sorted_broad_cloud(seed);
            let sorted: Vec<Bubble> = store.iter().collect();
            let chosen = |b: &Bubble| b.id.is_multiple_of(3);
            let neighbours = |a: usize, b: usize| {
                let (p, q) = (s.cells[a], s.cells[b]);
                (p.x - q.x).abs() <= 1 && (p.y - q.y).abs() <= 1 && (p.z - q.z).abs() <= 1
            };
            let mut found = Vec::new();
            let from = |(): &(), a: usize| chosen(&sorted[a]);
            let radii = store.radii();
            wide.visit_from(
                &s.cells,
                radii,
                &mut s.windows,
                &mut (),
                from,
                |(), a, b| {
                    assert!(a < b);
                    found.extend(touching(&sorted[a], &sorted[b]));
                },
            );
            found.sort_unstable();
            let mut want = Vec::new();
            for a in 0..sorted.len() {
                for b in a + 1..sorted.len() {
                    let (x, y) = (&sorted[a], &sorted[b]);
                    if (chosen(x) || chosen(y))
                        && (wide.is_large(x.radius) || wide.is_large(y.radius))
                        && !neighbours(a, b)
                    {
                        want.extend(touching(x, y));
                    }
                }
            }
            want.sort_unstable();
            assert!(want.len() > 20, "seed {seed}: {} pairs", want.len());
            assert_eq!(found, want, "seed {seed}");
        }
    }

    #[test]
    fn the_sweep_meets_pairs_in_the_rounds_order() {
        // The order is the result (the rounds are Gauss-Seidel): against a
        // plain listing of it over voxels given outright, sorted as
        // `sort_cells` leaves them. For each voxel's run: its own pairs,
        // then the bubbles of the next voxel along x, then of the rows
        // (dz, dy) = (0, 1), (1, -1), (1, 0), (1, 1) over x - 1..=x + 1,
        // each with every bubble of the run. Dense, sparse and wide boxes;
        // coordinates near the ends of `i32` (where x + 1 saturates).
        let mut next = crate::math::test_units(7);
        for (n, span, base) in [
            (300, 3, 0),
            (400, 8, -5),
            (200, 30, 0),
            (300, 4, i32::MAX - 3),
        ] {
            let mut cells: Vec<CellKey> = (0..n)
                .map(|_| {
                    let mut c = |base: i32| base.saturating_add((next() * span as f32) as i32);
                    CellKey::new(c(base), c(0), c(-2))
                })
                .collect();
            cells.sort_by_key(|&c| order(c));
            let mut got = Vec::new();
            sweep(&cells, |a, b| got.push((a, b)));
            let mut want = Vec::new();
            let mut start = 0;
            while start < cells.len() {
                let key = cells[start];
                let end = start + cells[start..].iter().take_while(|&&c| c == key).count();
                for i in start..end {
                    for j in i + 1..end {
                        want.push((i as u32, j as u32));
                    }
                }
                let within = |j: usize, dz: i64, dy: i64, dxs: &[i64]| {
                    let (c, k) = (cells[j], key);
                    i64::from(c.z) == i64::from(k.z) + dz
                        && i64::from(c.y) == i64::from(k.y) + dy
                        && dxs.contains(&(i64::from(c.x) - i64::from(k.x)))
                };
                let groups: [(i64, i64, &[i64]); 5] = [
                    (0, 0, &[1]),
                    (0, 1, &[-1, 0, 1]),
                    (1, -1, &[-1, 0, 1]),
                    (1, 0, &[-1, 0, 1]),
                    (1, 1, &[-1, 0, 1]),
                ];
                for (dz, dy, dxs) in groups {
                    for j in 0..cells.len() {
                        if within(j, dz, dy, dxs) {
                            for i in start..end {
                                want.push((i as u32, j as u32));
                            }
                        }
                    }
                }
                start = end;
            }
            assert!(want.len() > 10, "{n} bubbles, {} pairs", want.len());
            assert_eq!(got, want, "{n} bubbles over {span} voxels from {base}");
        }
    }

    #[test]
    fn a_sort_again_orders_the_store_as_a_first_sort_does() {
        // The store in a sort's order, then some bubbles moved (a few, as
        // strays within a step, or many): the nearly-sorted path and the
        // full sort give the same store and voxels.
        let p = Params {
            cell_size: 0.1,
            ..Params::default()
        };
        let mapping = CellMapping::new(&p);
        for (seed, moved_every) in [(1, 40), (2, 7), (3, 2), (4, 1)] {
            let mut store: Bubbles = cloud(400, seed).iter().copied().collect();
            let mut s = SeparateScratch::default();
            sort_cells(
                &mut store,
                &sep_of(&mapping),
                &mut s,
                &mut Vec::new(),
                false,
            );
            let mut next = crate::math::test_units(seed + 10);
            let vel = store.separation_mut().velocity;
            for v in vel.iter_mut().step_by(moved_every) {
                *v = Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5) * 0.3;
            }
            let mut sorted = Vec::new();
            for again in [true, false] {
                let mut st = store.clone();
                let mut sc = s.clone();
                sort_cells(&mut st, &sep_of(&mapping), &mut sc, &mut Vec::new(), again);
                sorted.push((st.iter().collect::<Vec<_>>(), sc.cells.clone()));
            }
            assert_eq!(sorted[0], sorted[1], "seed {seed}");
            assert_ne!(
                sorted[0].0,
                store.iter().collect::<Vec<_>>(),
                "seed {seed}: the moves reorder the store"
            );
        }
    }

    #[test]
    fn the_sort_by_rows_gives_the_order_of_the_sort_by_voxel_and_id() {
        let mut next = crate::math::test_units(5);
        let mut rows = Vec::new();
        let (mut by_rows, mut fallbacks) = (0, 0);
        for case in 0..200 {
            let n = 1 + case * 7 % 300;
            // Voxels in a box a few wide (some rows shared, some empty), at
            // negative keys too, some left alone; every few cases a far one,
            // whose rows are too many.
            let span = 1 + case % 9;
            let key = |u: f32| (u * span as f32) as i32 - 3;
            let mut cells: Vec<CellKey> = (0..n)
                .map(|_| CellKey::new(key(next()), key(next()), key(next())))
                .collect();
            for c in cells.iter_mut().step_by(5 + case % 7) {
                *c = NONE;
            }
            if case % 4 == 3 {
                cells[n - 1] = CellKey::new(0, 1 << 20, -(1 << 20));
            }
            // Ids out of store order, with ties of voxel.
            let ids: Vec<u64> = (0..n as u64)
                .map(|i| (i * 7919) % 1009 + i / 1009)
                .collect();
            let mut want: Vec<u32> = (0..n as u32)
                .filter(|&i| cells[i as usize] != NONE)
                .collect();
            let mut got = want.clone();
            want.sort_unstable_by(|&a, &b| {
                order(cells[a as usize])
                    .cmp(&order(cells[b as usize]))
                    .then(ids[a as usize].cmp(&ids[b as usize]))
            });
            if sort_by_rows(&mut got, &cells, &ids, &mut rows) {
                by_rows += 1;
                assert_eq!(got, want, "case {case}");
            } else {
                fallbacks += 1;
                let kept: Vec<u32> = (0..n as u32)
                    .filter(|&i| cells[i as usize] != NONE)
                    .collect();
                assert_eq!(got, kept, "case {case}: left as it was");
            }
        }
        assert!(by_rows > 100 && fallbacks > 20, "{by_rows} {fallbacks}");
    }
}
