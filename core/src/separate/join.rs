//! Air inside air: a bubble the full sweep found wholly inside another is
//! joined into it ([`join_engulfed`]), and the rounds resume over the
//! compacted store ([`compact_after_joins`]).

use alloc::vec::Vec;

use super::push::FAST;
use super::{SeparateScratch, Separation};
use crate::bubbles::Bubbles;

/// The largest `r^3` a join may make ([`push::engulfs`]): `radius_max^3`,
/// with room for rounding, as merging tests it.
pub(super) fn join_limit(radius_max: f32) -> f32 {
    radius_max * radius_max * radius_max * (1.0 + 1e-6)
}

/// Joins each bubble that the last full sweep found wholly inside another
/// (`s.engulfed`, in store order as the last sort left it) into that one:
/// air inside air is one bubble. The one outside keeps its id, age and
/// position (the step's, which the cull has checked) and takes the summed
/// volume; its next position is the volume-weighted one, kept clear of the
/// container. A join whose sphere would reach into the container waits.
/// Pairs are taken in order of the outer bubble's id, then the inner's,
/// so the result depends on ids and positions only; a bubble that
/// was joined into another is not joined again, nor joined into, this step
/// (what is left is joined at the next), and an outer bubble takes inner
/// ones while its volume stays within the limit. No join passes `radius_max`
/// ([`push::engulfs`]): such a pair is pushed apart.
///
/// The rounds then resume where they were ([`compact_after_joins`]): the
/// voxels of the sort, how far each bubble moved (`moved`) and the round of
/// its last push lose the joined bubbles' places, the near list loses their
/// pairs, and each outer bubble is pushed in round `round` and fast, so
/// that the next sweep meets its pairs at its new size. Returns the joins, and whether a
/// join made a bubble larger than `largest`, the largest radius the voxels
/// of the sort were fitted to: then the bubbles are sorted again.
pub(super) fn join_engulfed(
    bubbles: &mut Bubbles,
    sep: &Separation<'_>,
    s: &mut SeparateScratch,
    moved: &mut Vec<u32>,
    (round, largest): (u32, f32),
) -> (u64, bool) {
    if s.engulfed.is_empty() {
        return (0, false);
    }
    let (radii, ids) = (bubbles.radii(), bubbles.ids());
    // Each pair as (outer, inner).
    for p in s.engulfed.iter_mut() {
        if radii[p.0 as usize] < radii[p.1 as usize] {
            *p = (p.1, p.0);
        }
    }
    s.engulfed
        .sort_unstable_by_key(|&(o, i)| (ids[o as usize], ids[i as usize]));
    s.keep.clear();
    s.keep.resize(bubbles.len(), true);
    let dt = sep.dt;
    let limit = join_limit(sep.radius_max);
    let mut joins = 0;
    let mut grew = false;
    for k in 0..s.engulfed.len() {
        let (o, i) = (s.engulfed[k].0 as usize, s.engulfed[k].1 as usize);
        if !s.keep[o] || !s.keep[i] {
            continue;
        }
        let (Some(outer), Some(inner)) = (bubbles.get(o), bubbles.get(i)) else {
            continue;
        };
        let (ro, ri) = (outer.radius, inner.radius);
        let (vo, vi) = (ro * ro * ro, ri * ri * ri);
        let total = vo + vi;
        // An outer bubble that holds others already may be full.
        if total > limit {
            continue;
        }
        let (wo, wi) = (vo / total, vi / total);
        // The cube root may round a hair past `radius_max`, which no bubble
        // passes without `Params::merge` (a part in a million of the
        // bubble's volume, at most).
        let radius = crate::math::cbrt_f32(total).min(sep.radius_max);
        // The step's positions are final once culled (in water, inside
        // the container): the outer bubble stays where it is, so a join
        // that would reach into the container waits. The next position is
        // the volume-weighted one.
        let position = outer.position;
        if let Some(c) = sep.contact
            && c.clamp_sphere(position, radius, sep.flat) != position
        {
            continue;
        }
        let mut next = (outer.position + outer.velocity * dt) * wo
            + (inner.position + inner.velocity * dt) * wi;
        if let Some(axis) = sep.flat {
            next[axis] = position[axis];
        }
        if let Some(c) = sep.contact {
            next = c.clamp_sphere(next, radius, sep.flat);
        }
        bubbles.set(
            o,
            crate::bubbles::Bubble {
                velocity: (next - position) / dt,
                radius,
                ..outer
            },
        );
        s.keep[i] = false;
        grew |= radius > largest;
        joins += 1;
    }
    if joins > 0 {
        // The outer bubbles, as the store's places will be once compacted.
        s.engulfed.retain(|&(_, i)| !s.keep[i as usize]);
        bubbles.retain_marked(&s.keep);
        compact_after_joins(s, moved, round);
    }
    s.engulfed.clear();
    (joins, grew)
}

/// Compacts the rounds' own columns (the voxels of the sort, how far each
/// bubble moved in `moved`, the round of its last push: their first
/// `s.cells.len()` places) as [`Bubbles::retain_marked`] compacts the store
/// by `s.keep`, drops the near pairs with a joined bubble and renumbers the
/// rest, and marks the outer bubbles (`s.engulfed`'s first of each pair, in
/// places before compaction) pushed in `round` and fast: a pass resumes
/// after joins without a sort or a full sweep.
fn compact_after_joins(s: &mut SeparateScratch, moved: &mut Vec<u32>, round: u32) {
    let SeparateScratch {
        cells,
        pairs,
        engulfed,
        keep,
        pushed,
        rows,
        ..
    } = s;
    let met = cells.len();
    let keep = &keep[..met];
    // The new place of each kept place: the kept places before it, counted
    // from the sorted list of the places joined (the sort's counters'
    // buffer, free between sorts).
    rows.clear();
    rows.extend((0..met as u32).filter(|&k| !keep[k as usize]));
    let place = |k: u32| k - rows.partition_point(|&g| g < k) as u32;
    pairs.retain_mut(|(a, b)| {
        if !keep[*a as usize] || !keep[*b as usize] {
            return false;
        }
        (*a, *b) = (place(*a), place(*b));
        true
    });
    for &(o, _) in engulfed.iter() {
        moved[o as usize] |= FAST;
        pushed[o as usize] = round as u8;
    }
    moved.truncate(met);
    pushed.truncate(met);
    retain_kept(cells, keep);
    retain_kept(moved, keep);
    retain_kept(pushed, keep);
}

/// Keeps the elements of `v` whose mark in `keep` (one an element) is set,
/// in order.
fn retain_kept<T>(v: &mut Vec<T>, keep: &[bool]) {
    let mut marks = keep.iter();
    v.retain(|_| marks.next().copied().unwrap_or(true));
}
