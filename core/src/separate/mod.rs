//! Keeping bubbles apart (`Params::separate`).
//!
//! Bubbles in tap or sea water rarely coalesce: the surfactants on their
//! surfaces hold a film of water between two bubbles that touch, and they
//! bounce. So by default bubbles do not merge, and they do not pass through
//! each other either. The stage runs last, on where the bubbles are going:
//! each bubble's next position `x + v dt` (after the velocities stage, so the
//! water, the rise, the surface and the container are in it). Overlapping
//! pairs of those positions are pushed apart along the line of their
//! centres, each by its share of the overlap (the smaller bubble moves more,
//! by the other's share of their summed volume) times [`OVER_RELAX`], pair
//! after pair
//! (Gauss-Seidel rounds, as in position-based dynamics), and the push goes
//! into the velocity, so the next step's move ends apart. A pair side by
//! side (a raft held at the surface, whose centres share a height) is
//! pushed along a line tilted by [`TILT`], the smaller bubble down: pressed
//! against a lid, a crowd has no other way out, and small bubbles slip
//! under large ones. Spheres stay clear of the container. Foam points are
//! left alone, and so are this step's new bubbles, which join the rounds
//! from the next step.
//!
//! A round is either a sweep or a pass over a list of near pairs. A sweep
//! meets every pair of bubbles in the same or neighbouring voxels (the
//! water's voxels, or blocks of them as large as the largest bubble across,
//! so that no two touching bubbles are a voxel apart: [`sort_scale`]): the
//! bubbles sorted by (voxel, id), each voxel against itself and the 13
//! voxels after it (the other 13 are before it and meet it from their
//! side), read through four cursors that only move forward. It also lists
//! the near pairs (centres closer than [`NEAR`] times their summed radii,
//! at most [`PAIRS_PER_BUBBLE`] a bubble), and the rounds after it go over
//! that list only, until it is apart; then a sweep again finds the pairs
//! those pushes brought together. Only the first sweep of a step meets
//! every pair: how far each bubble moved since is kept (`Moved`), and the
//! later ones meet only the pairs of the bubbles that moved more than a
//! quarter of their radius (no other pair of neighbouring voxels can have
//! come from off the list into contact), found from the sorted voxels by
//! galloping cursors. The voxels are those of the sort, and a push can
//! carry a bubble out of its voxel toward one that was not a neighbour: so
//! before each sweep after the first, and before a step ends apart, a
//! bubble that strays from its voxel ([`CellMapping::strays_from`]) has
//! the bubbles sorted again and swept in full (only the bubbles a push has
//! moved since the sort are tested; the store is then in the last sort's
//! order but for the strays, and an insertion sort puts it right). A crowd
//! that needs many rounds (a pocket's air born packed, a raft under the
//! surface) gets them over its own pairs, not over every bubble. The step ends when the first
//! sweep finds no pair overlapping by more than [`MAX_OVERLAP`] of the
//! smaller radius, or when the near pairs are apart and no bubble moved
//! that far (nor strays), or after [`SWEEPS`] sweeps or [`ITERATIONS`]
//! rounds, or when a round shrinks the summed overlap by less than 1%
//! ([`STALL`]) with no pair deeper than [`DEEP`]. A step starts from where
//! the last one left the bubbles apart, so most steps end on their first
//! sweep.
//!
//! Most pairs a full sweep meets are far apart (centres at least [`NEAR`]
//! times their summed radii apart): the sweep goes voxel by voxel (a voxel
//! of one bubble, the most in a sparse crowd, with that bubble's next
//! position held through all its pairs), and only the pairs not far apart
//! go through the push ([`FullSweep`]). A round over the near list after
//! another over the same list passes over the pairs neither of whose
//! bubbles a push has moved since that round found them apart ([`Track`]).
//! Both give the bits of the plain way ([`separate_in`] with `QUICK`
//! false, which the tests compare).
//!
//! The sort also puts the store in that order (a refinement of the sort
//! stage's rows), so the rounds read the bubbles in sequence: a counting
//! sort by row of voxels, then each row by (x, id), or a comparison sort
//! when the bubbles' rows are too many (far apart). Pairs are
//! handled in that order, so the result depends on ids, positions and
//! velocities only, never on store order or thread count.

mod push;
#[cfg(test)]
mod tests;
mod voxels;

use alloc::vec::Vec;

use crate::bubbles::Bubbles;
use crate::grid::{CellKey, CellMapping};
use crate::math::Vec3;
use crate::params::Container;
use push::{FAST, FullSweep, Moved, Push, Track, list};
use voxels::{Around, sort_cells, sweep, sweep_voxels};

/// The overlap (of the smaller radius) a pair may keep: the iterations stop
/// once no pair overlaps by more.
const MAX_OVERLAP: f32 = 0.05;

/// Most rounds of pushing apart in one step (one sort of the bubbles): full
/// sweeps and rounds over the list of near pairs together.
const ITERATIONS: usize = 64;

/// Most sweeps in one step: the first, and one each time the rounds over
/// the near pairs have brought them apart, to find the pairs those pushes
/// brought together.
const SWEEPS: usize = 8;

/// A pair is near, and joins the list the later rounds go over, when its
/// centres are closer than this factor of their summed radii.
const NEAR: f32 = 1.25;

/// The list of near pairs holds at most this many a bubble (8 B a pair);
/// a sweep finds the pairs beyond it.
const PAIRS_PER_BUBBLE: usize = 4;

/// A pair side by side (its line of centres within this sine of level, 30
/// degrees) is pushed apart along that line plus this much of up, the
/// smaller one down (about 27 degrees steeper for a level pair).
const TILT: f32 = 0.5;

/// The rounds stop when the summed overlap shrinks by less than this factor
/// from one round to the next.
const STALL: f32 = 0.99;

/// ... unless a pair still overlaps by more than this of its smaller
/// radius: a stall says a crowd is pressed together, not that a deep pair
/// is resolved.
const DEEP: f32 = 0.25;

/// Each push is this many times the overlap (projected successive
/// over-relaxation: Erleben, "Numerical methods for linear
/// complementarity problems in physics-based animation", SIGGRAPH 2013
/// course notes; it converges for factors between 0 and 2). A pair pushed
/// once ends apart by half its overlap, which its neighbours' pushes close
/// in a crowd; the rounds a crowd needs fall by about 40% (1.7 saves more
/// and leaves larger gaps; `BENCHMARKS.md`, session 15).
const OVER_RELAX: f32 = 1.5;

/// Reused buffers of the separation stage: the voxel of each bubble the
/// rounds meet, in store order once sorted (12 B a bubble), the near
/// pairs a sweep found (8 B a pair, at most [`PAIRS_PER_BUBBLE`] a bubble;
/// many in a crowd, a fraction of a pair a bubble with bubbles apart), the
/// sort's counters, one a row of voxels (at most a quarter of the bubbles
/// and 64), and the round of each bubble's last push ([`Track`], 1 B a
/// bubble).
#[derive(Clone, Debug, Default)]
pub(crate) struct SeparateScratch {
    cells: Vec<CellKey>,
    pairs: Vec<(u32, u32)>,
    rows: Vec<u32>,
    pushed: Vec<u8>,
}

impl SeparateScratch {
    /// The voxels' buffer, free between separations (each sort fills it
    /// anew): the sort stage moves the store's columns through it
    /// ([`Bubbles::permute_with`]).
    pub(crate) fn spare(&mut self) -> &mut Vec<CellKey> {
        &mut self.cells
    }
}

/// Pushes the bubbles' next positions (`x + v dt`) apart, by changing their
/// velocities; returns the number of rounds run. `contact` (the container)
/// keeps the spheres inside, and in 2D (`flat`) bubbles never move off
/// their plane. Nothing happens when `dt` is 0. The last `fresh` bubbles
/// (this step's new ones) stay at the end of the store, and out of the
/// rounds. The rounds: sweeps and passes over the near pairs (the module's
/// documentation).
#[inline]
#[allow(clippy::too_many_arguments)]
pub(crate) fn separate(
    bubbles: &mut Bubbles,
    mapping: &CellMapping,
    contact: Option<&Container>,
    flat: Option<usize>,
    up: usize,
    (dt, fresh): (f32, usize),
    s: &mut SeparateScratch,
    dest: &mut Vec<u32>,
) -> u32 {
    separate_in::<true>(bubbles, mapping, contact, flat, up, (dt, fresh), s, dest)
}

/// [`separate`], with `QUICK` false the plain way its faster paths must
/// match bit for bit (the tests hold them to it): every pair of the full
/// sweeps through [`Push::pair`] ([`voxels::sweep`]), and every pair of
/// the near list at every round.
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn separate_in<const QUICK: bool>(
    bubbles: &mut Bubbles,
    mapping: &CellMapping,
    contact: Option<&Container>,
    flat: Option<usize>,
    up: usize,
    (dt, fresh): (f32, usize),
    s: &mut SeparateScratch,
    dest: &mut Vec<u32>,
) -> u32 {
    if bubbles.len() < 2 || dt.partial_cmp(&0.0) != Some(core::cmp::Ordering::Greater) {
        return 0;
    }
    let ctx = Push {
        contact,
        flat,
        up,
        dt,
    };
    // Voxels at least as large as the largest bubble across: two bubbles
    // that touch, neither straying, are then in neighbouring voxels
    // (`CellMapping::strays_from`). The water's voxels unless bubbles are
    // larger than half of one (a `radius_max` over half of `cell_size`).
    let coarse;
    let mapping = match sort_scale(bubbles.radii(), mapping) {
        1 => mapping,
        k => {
            coarse = mapping.coarsened(k);
            &coarse
        }
    };
    let (mut rounds, mut sweeps) = (0u32, 0usize);
    // Sorted again (and swept in full) when a bubble strays from its voxel
    // (`CellMapping::strays_from`): the sweeps meet the pairs of
    // neighbouring voxels only.
    let mut again = false;
    'sorted: loop {
        sort_cells(bubbles, mapping, (dt, fresh), s, dest, again);
        again = true;
        // The summed overlap of the last full sweep (a sweep after a sort meets
        // pairs the ones before could not).
        let mut last_sweep = f32::INFINITY;
        let cap = PAIRS_PER_BUBBLE * s.cells.len();
        let SeparateScratch {
            cells,
            pairs,
            pushed,
            ..
        } = &mut *s;
        // The rounds meet the first `cells.len()` bubbles only: every array at
        // that length, so that one bounds test covers them all.
        let met = cells.len();
        let (pos, vel, radii, ids) = bubbles.separation_mut();
        let (pos, vel, radii, ids) = (&pos[..met], &mut vel[..met], &radii[..met], &ids[..met]);
        // The sort's buffer is free now: how far each bubble moved (`Moved`).
        dest.clear();
        dest.resize(met, 0);
        let moved = &mut dest[..met];
        // The round in which a push last moved each bubble (`Track`).
        pushed.clear();
        pushed.resize(met, 0);
        let pushed = &mut pushed[..met];
        // Whether a bubble's next position strays from its voxel far enough
        // that the sweeps could miss a pair it is in. One that no push has
        // moved since the sort (`pushed` 0) is where the sort put it, inside
        // its voxel.
        let strays = |vel: &[Vec3], pushed: &[u8]| {
            (0..met).any(|k| {
                pushed[k] != 0 && mapping.strays_from(pos[k] + vel[k] * dt, radii[k], cells[k])
            })
        };
        // The next sweep meets every pair (else only the fast bubbles' pairs),
        // and whether the list holds every near pair the sweeps met.
        let (mut full, mut capped) = (true, false);
        let mut first = true;
        'step: while sweeps < SWEEPS && (rounds as usize) < ITERATIONS {
            if !first && strays(vel, pushed) {
                continue 'sorted;
            }
            first = false;
            sweeps += 1;
            rounds += 1;
            let mut last = f32::INFINITY;
            if full {
                // Every pair of neighbouring voxels, listing the near ones.
                pairs.clear();
                moved.fill(0);
                let mut full_sweep = FullSweep {
                    track: Track::at(moved, pushed, rounds),
                    pairs,
                    cap,
                    capped: false,
                    worst: 0.0,
                    total: 0.0,
                };
                if QUICK {
                    sweep_voxels(cells, |own, after| {
                        full_sweep.voxel(&ctx, (pos, vel, radii, ids), cells, (own, after));
                    });
                } else {
                    sweep(cells, |a, b| {
                        full_sweep.meet(&ctx, (pos, vel, radii, ids), a as usize, b as usize);
                    });
                }
                let FullSweep {
                    worst,
                    total,
                    capped: c,
                    ..
                } = full_sweep;
                capped = c;
                // Done, or stalled: a crowd pressed together gains little from
                // more rounds this step.
                if worst <= MAX_OVERLAP || (total > STALL * last_sweep && worst <= DEEP) {
                    break;
                }
                last_sweep = total;
                last = total;
            } else {
                // Only the pairs a fast bubble is in: the others cannot have
                // come near since the full sweep (`Moved`), and the near ones
                // are on the list already.
                for (m, &r) in moved.iter_mut().zip(radii.iter()) {
                    if *m & FAST != 0 || Moved::distance(*m) >= Moved::LIMIT * r {
                        *m = FAST;
                    }
                }
                let fast = |m: &[u32], i: u32| m[i as usize] & FAST != 0;
                pairs.retain(|&(a, b)| !fast(moved, a) && !fast(moved, b));
                let mut around = Around::new();
                for i in 0..cells.len() as u32 {
                    if !fast(moved, i) {
                        continue;
                    }
                    around.visit(cells, i as usize, |j| {
                        let j = j as u32;
                        // A pair of two fast bubbles once, from the first.
                        if j == i || (j < i && moved[j as usize] & FAST != 0) {
                            return;
                        }
                        let (a, b) = (i.min(j), i.max(j));
                        let (_, near) = ctx.pair(
                            pos,
                            vel,
                            radii,
                            ids,
                            &mut Track::at(moved, pushed, rounds),
                            (a as usize, b as usize),
                        );
                        if near {
                            list(pairs, cap, &mut capped, (a, b));
                        }
                    });
                }
            }
            full = capped;
            // Rounds over the near pairs until they are apart.
            for k in 1..ITERATIONS / SWEEPS {
                rounds += 1;
                let (mut worst, mut total) = (0.0f32, 0.0f32);
                // After a round over this same list, a pair neither of whose
                // bubbles a push has moved in that round or since is as it
                // was when that round found it apart (`Track`).
                let since = if k > 1 { rounds as u8 - 1 } else { 0 };
                for &(a, b) in pairs.iter() {
                    if QUICK && pushed[a as usize] < since && pushed[b as usize] < since {
                        continue;
                    }
                    let (o, _) = ctx.pair(
                        pos,
                        vel,
                        radii,
                        ids,
                        &mut Track::at(moved, pushed, rounds),
                        (a as usize, b as usize),
                    );
                    if o > worst {
                        worst = o;
                    }
                    total += o;
                }
                if worst <= MAX_OVERLAP {
                    // Apart. Done if no pair off the list can overlap
                    // (`Moved`); else the next sweep checks them.
                    let still = |(&m, &r): (&u32, &f32)| Moved::distance(m) < Moved::LIMIT * r;
                    if !capped && moved.iter().zip(radii.iter()).all(still) {
                        if sweeps < SWEEPS && strays(vel, pushed) {
                            continue 'sorted;
                        }
                        break 'step;
                    }
                    break;
                }
                if total > STALL * last && worst <= DEEP {
                    break 'step;
                }
                last = total;
            }
        }
        break;
    }
    rounds
}

/// Most times the water's voxel the voxels of the sort may be, on each axis:
/// bubbles more than [`SCALE_MAX`] voxels across (a `radius_max` of more
/// than 8 `cell_size`) can be missed by the sweeps, which would otherwise
/// meet a crowd of small ones as one voxel's pairs.
const SCALE_MAX: u32 = 16;

/// How many times the water's voxel the voxels of the sort are: the least
/// whole number at which the largest radius is at most half a voxel, from
/// 1 to [`SCALE_MAX`].
fn sort_scale(radii: &[f32], mapping: &CellMapping) -> u32 {
    let largest = radii.iter().fold(0.0f32, |m, &r| if r > m { r } else { m });
    let across = 2.0 * f64::from(largest) / mapping.cell_size();
    if across <= 1.0 {
        1
    } else {
        // `across` is finite (radii are) and above 1.
        libm::ceil(across).min(f64::from(SCALE_MAX)) as u32
    }
}
