//! Keeping bubbles apart (`Params::separate`).
//!
//! Bubbles in tap or sea water rarely coalesce: surfactants hold a film of
//! water between two bubbles that touch, and they bounce. So by default
//! bubbles neither merge nor pass through each other.
//!
//! The stage runs last in a step, on each bubble's next position `x + v dt`.
//! Overlapping pairs are pushed apart along their line of centres, pair after
//! pair (Gauss-Seidel rounds, as in position-based dynamics), and each push
//! goes into the velocity ([`Push::pair`]). A pair apart is kept apart; a
//! pair that overlaps now parts at a physical speed at most ([`Parting`]),
//! so an overlap takes the same seconds to part at any step. The rounds are sweeps over
//! neighbouring voxels and passes over a list of near pairs ([`Rounds`]), in
//! voxels fitted to the largest bubble ([`sort_scale`]).
//! Pairs are met in (voxel, id) order, so the result depends on ids,
//! positions and velocities only, never on store order or thread count.
//! Foam points and this step's new bubbles are left alone. A bubble wholly
//! inside another is air inside air: it is joined into that one, not pushed
//! out through it ([`join_engulfed`]).
//!
//! Layout: `mod.rs` holds the stage and its phases, `join.rs` the joins of
//! air inside air, `push.rs` the pair kernel and what a push records,
//! `scale.rs` the voxels the sort uses, `voxels.rs` the sort and the sweeps'
//! cursors, `wide.rs` the large bubbles' windows.

mod join;
mod push;
mod scale;
#[cfg(test)]
mod tests;
mod voxels;
mod wide;

use alloc::vec::Vec;

use join::{join_engulfed, join_limit};

use crate::bubbles::{Bubbles, SeparationView};
use crate::grid::{CellKey, CellMapping};
use crate::math::Vec3;
use crate::params::Container;
pub(crate) use push::Parting;
use push::{FAST, FullSweep, Moved, Push, Track, far, list};
#[cfg(test)]
use scale::Scale;
pub(crate) use scale::sort_scale;
pub(crate) use voxels::sweep as sweep_pairs;
use voxels::{Around, sort_cells, sweep, sweep_voxels};
pub(crate) use wide::{Wide, Windows};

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

/// Most sorts a step takes again because a pushed bubble strayed from its
/// voxel. In a crowd of a broad spread of sizes (a pour at physical sizes)
/// a step asked for up to 7; each is a sort and a full sweep, and the
/// pairs the strays meet late are met at the next step anyway.
const RESORTS: usize = 1;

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
/// in a crowd, so a crowd needs fewer rounds; larger factors leave larger
/// gaps (`BENCHMARKS.md` compares them).
const OVER_RELAX: f32 = 1.5;

/// Reused buffers of the separation stage: the voxel of each bubble the
/// rounds meet, in store order once sorted (12 B a bubble), the near
/// pairs a sweep found (8 B a pair, at most [`PAIRS_PER_BUBBLE`] a bubble;
/// many in a crowd, a fraction of a pair a bubble with bubbles apart), the
/// sort's counters, one a row of voxels (at most half the bubbles and
/// 64), the round of each bubble's last push ([`Track`], 1 B a
/// bubble), the cursors of the large bubbles' windows ([`Wide`], at
/// most 11^2), the pairs of the last full sweep one of which lies inside
/// the other (8 B a pair) with which bubbles are kept as they are joined
/// (1 B a bubble, only when there are such pairs), and the joins of the
/// last separation.
#[derive(Clone, Debug, Default)]
pub(crate) struct SeparateScratch {
    cells: Vec<CellKey>,
    pairs: Vec<(u32, u32)>,
    engulfed: Vec<(u32, u32)>,
    keep: Vec<bool>,
    joined: u64,
    carry: Carry,
    rows: Vec<u32>,
    pushed: Vec<u8>,
    windows: Windows,
}

impl SeparateScratch {
    /// The voxels' buffer, free between separations (each sort fills it
    /// anew): the sort stage moves the store's columns through it
    /// ([`Bubbles::permute_with`]).
    pub(crate) fn spare(&mut self) -> &mut Vec<CellKey> {
        &mut self.cells
    }

    /// The bubbles the last separation joined into the bubble they lay
    /// inside ([`join_engulfed`]).
    pub(crate) fn joined(&self) -> u64 {
        self.joined
    }
}

/// What a pass that ends to join bubbles leaves to the pass that resumes
/// after the joins, besides the near list, how far each bubble moved and
/// the round of its last push (compacted with the store): the summed
/// overlap of its last full sweep, and whether the list was full.
#[derive(Clone, Copy, Debug, Default)]
struct Carry {
    last_sweep: f32,
    capped: bool,
}

/// What one separation reads besides the bubbles and its buffers.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Separation<'a> {
    /// The water's voxels (coarsened inside for bubbles larger than half
    /// of one, refined for bubbles far smaller: [`sort_scale`]).
    pub mapping: &'a CellMapping,
    /// The largest radius bubbles are born with (m), `Params::radius_max`:
    /// the voxels of the sort are refined to it ([`sort_scale`]).
    pub radius_max: f32,
    /// The container, which keeps the spheres inside.
    pub contact: Option<&'a Container>,
    /// In 2D, the axis bubbles never move along.
    pub flat: Option<usize>,
    /// The up axis.
    pub up: usize,
    /// The step's time step (s): nothing happens when it is 0.
    pub dt: f32,
    /// How fast a pair may part.
    pub parting: Parting<'a>,
    /// The last `fresh` bubbles of the store are this step's new ones: they
    /// stay at the end, and out of the rounds.
    pub fresh: usize,
}

/// Pushes the bubbles' next positions (`x + v dt`) apart by changing their
/// velocities; returns the number of rounds run.
#[inline]
pub(crate) fn separate(
    bubbles: &mut Bubbles,
    sep: &Separation<'_>,
    s: &mut SeparateScratch,
    dest: &mut Vec<u32>,
) -> u32 {
    separate_in::<true>(bubbles, sep, s, dest)
}

/// [`separate`], with `QUICK` false the plain way its faster paths must
/// match bit for bit (the tests hold them to it): every pair of the full
/// sweeps through [`Push::pair`] ([`voxels::sweep`]), and every pair of
/// the near list at every round.
///
/// Each pass sorts the bubbles by voxel ([`sort_cells`]) and runs
/// [`Rounds::run`]; a bubble that strays from its voxel ends the pass and
/// asks for another sort.
#[inline(never)]
fn separate_in<const QUICK: bool>(
    bubbles: &mut Bubbles,
    sep: &Separation<'_>,
    s: &mut SeparateScratch,
    dest: &mut Vec<u32>,
) -> u32 {
    s.joined = 0;
    if bubbles.len() < 2 || sep.dt.partial_cmp(&0.0) != Some(core::cmp::Ordering::Greater) {
        return 0;
    }
    // Voxels at least as large as the largest bubble across: two bubbles
    // that touch, neither straying, are then in neighbouring voxels.
    let scale = sort_scale(bubbles.radii(), sep.radius_max, sep.mapping);
    let largest = bubbles.radii().iter().fold(0.0f32, |m, &r| m.max(r));
    let (scaled, wide) = scale.of(sep.mapping);
    let sep = Separation {
        mapping: &scaled,
        ..*sep
    };
    let mut count = Count::default();
    let mut again = false;
    let mut resume = false;
    let mut resorts = 0;
    loop {
        if !resume {
            sort_cells(bubbles, &sep, s, dest, again);
            again = true;
        }
        let rounds = Rounds::new(bubbles, &sep, wide, s, dest, resume);
        let next = rounds.run::<QUICK>(&mut count, resorts < RESORTS);
        let (joins, grew) = join_engulfed(bubbles, &sep, s, dest, (count.rounds, largest));
        s.joined += joins;
        resume = !grew;
        match next {
            Next::Join => {}
            Next::Resort => {
                resorts += 1;
                resume = false;
            }
            Next::Sweep | Next::Done => return count.rounds,
        }
    }
}

/// What a fast sweep's pairs with large bubbles change: how far each
/// bubble moved, the round of its last push, the velocities, the near
/// list and whether it is full.
type FastState<'s> = (
    &'s mut [u32],
    &'s mut [u8],
    &'s mut [Vec3],
    &'s mut Vec<(u32, u32)>,
    &'s mut bool,
);

/// What a phase of the rounds leads to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Next {
    /// Another sweep: the near pairs are apart, but pairs off the list may
    /// overlap.
    Sweep,
    /// A bubble strayed from its voxel: sort again and sweep in full (once
    /// a step, [`RESORTS`]).
    Resort,
    /// A full sweep found bubbles wholly inside others: join them
    /// ([`join_engulfed`]), then resume: a fast sweep meets the joined
    /// bubbles' pairs.
    Join,
    /// The step ends.
    Done,
}

/// Rounds and sweeps run in one step, over all its sorts: [`ITERATIONS`]
/// and [`SWEEPS`] bound them.
#[derive(Clone, Copy, Debug, Default)]
struct Count {
    rounds: u32,
    sweeps: usize,
}

impl Count {
    /// Whether the step may run another sweep.
    fn sweep_left(&self) -> bool {
        self.sweeps < SWEEPS && (self.rounds as usize) < ITERATIONS
    }
}

/// The rounds over one sort of the bubbles. The first sweep meets every
/// pair of neighbouring voxels and lists the near ones; the rounds after it
/// go over that list until it is apart; then a sweep meets the pairs of the
/// bubbles that moved far enough to have come into contact off the list
/// ([`Moved`]). A bubble a push carries out of its voxel can meet bubbles
/// of voxels that are not neighbours: then the bubbles are sorted again.
///
/// The step ends when a full sweep finds no pair overlapping by more than
/// [`MAX_OVERLAP`] of the smaller radius; when the near pairs are apart
/// and no bubble moved far enough to matter; after [`SWEEPS`] sweeps or
/// [`ITERATIONS`] rounds; or when a round shrinks the summed overlap by
/// less than 1% ([`STALL`]) with no pair deeper than [`DEEP`]. A step
/// starts from where the last one left the bubbles apart, so most steps end
/// on their first sweep.
///
/// The rounds meet the first `cells.len()` bubbles only: every column is
/// cut to that length, so that one bounds test covers them all.
struct Rounds<'a> {
    push: Push<'a>,
    mapping: &'a CellMapping,
    pos: &'a [Vec3],
    vel: &'a mut [Vec3],
    radii: &'a [f32],
    ids: &'a [u64],
    /// Each bubble's voxel, in store order.
    cells: &'a [CellKey],
    /// The near pairs of the last sweeps.
    pairs: &'a mut Vec<(u32, u32)>,
    /// The pairs of the last full sweep one of which lies inside the other.
    engulfed: &'a mut Vec<(u32, u32)>,
    /// How far each bubble moved ([`Moved`]).
    moved: &'a mut [u32],
    /// The round in which a push last moved each bubble ([`Track`]).
    pushed: &'a mut [u8],
    /// The most pairs the list holds.
    cap: usize,
    /// Whether a near pair found the list full: the list may miss pairs,
    /// and the next sweep meets every pair.
    capped: bool,
    /// The summed overlap of the last full sweep.
    last_sweep: f32,
    /// The large bubbles' pairs beyond the neighbouring voxels.
    wide: Wide,
    /// How many of the bubbles met are large.
    large: usize,
    /// The cursors of their windows.
    windows: &'a mut Windows,
    /// What a pass that ends to join bubbles leaves to the next.
    carry: &'a mut Carry,
    /// Whether the pass resumes after joins: its first sweep is a fast one.
    resumed: bool,
}

impl<'a> Rounds<'a> {
    /// The rounds over the store as [`sort_cells`] left it, or (`resume`)
    /// as the joins after the last pass left it ([`join_engulfed`]): the
    /// near list, how far each bubble moved (in `dest`) and the rounds of
    /// the last pushes carry on.
    fn new(
        bubbles: &'a mut Bubbles,
        sep: &Separation<'a>,
        wide: Wide,
        s: &'a mut SeparateScratch,
        dest: &'a mut Vec<u32>,
        resume: bool,
    ) -> Self {
        let cap = PAIRS_PER_BUBBLE * s.cells.len();
        let SeparateScratch {
            cells,
            pairs,
            engulfed,
            pushed,
            windows,
            carry,
            ..
        } = s;
        let met = cells.len();
        let SeparationView {
            position: pos,
            velocity: vel,
            radius: radii,
            id: ids,
        } = bubbles.separation_mut();
        // The sort's buffer is free now: it holds how far each bubble moved.
        if !resume {
            dest.clear();
            dest.resize(met, 0);
            pushed.clear();
            pushed.resize(met, 0);
            *carry = Carry {
                last_sweep: f32::INFINITY,
                capped: false,
            };
        }
        let Carry {
            last_sweep, capped, ..
        } = *carry;
        Self {
            push: Push {
                contact: sep.contact,
                flat: sep.flat,
                up: sep.up,
                dt: sep.dt,
                parting: sep.parting,
                join_limit: join_limit(sep.radius_max),
            },
            mapping: sep.mapping,
            pos: &pos[..met],
            vel: &mut vel[..met],
            radii: &radii[..met],
            ids: &ids[..met],
            cells: &cells[..met],
            pairs,
            engulfed,
            moved: &mut dest[..met],
            pushed: &mut pushed[..met],
            cap,
            capped,
            last_sweep,
            wide,
            large: radii[..met].iter().filter(|&&r| wide.is_large(r)).count(),
            windows,
            carry,
            resumed: resume,
        }
    }

    /// Sweeps, each followed by rounds over the near pairs, until the
    /// bubbles are apart, the rounds stall, a bubble strays (with `resort`),
    /// or `count` reaches its bounds. A full sweep that finds bubbles inside
    /// others, with a sweep left, ends the pass there, for them to be joined
    /// first.
    fn run<const QUICK: bool>(mut self, count: &mut Count, resort: bool) -> Next {
        // A pass resumed after joins has met every pair once: a fast sweep
        // meets the joined bubbles' pairs, unless the list was full.
        let mut full = !self.resumed || self.capped;
        let mut first = true;
        while count.sweep_left() {
            if !first && resort && self.strays() {
                return Next::Resort;
            }
            first = false;
            count.sweeps += 1;
            count.rounds += 1;
            let last = if full {
                let sweep = self.full_sweep::<QUICK>(count.rounds);
                if !self.engulfed.is_empty() && count.sweep_left() {
                    *self.carry = Carry {
                        last_sweep: self.last_sweep,
                        capped: self.capped,
                    };
                    return Next::Join;
                }
                match sweep {
                    Some(total) => total,
                    None => return Next::Done,
                }
            } else {
                self.fast_sweep(count.rounds);
                f32::INFINITY
            };
            full = self.capped;
            match self.near_rounds::<QUICK>(count, last, resort) {
                Next::Sweep => {}
                next => return next,
            }
        }
        Next::Done
    }

    /// Whether a bubble's next position strays from its voxel far enough
    /// that the sweeps could miss a pair it is in
    /// ([`CellMapping::strays_from`]). One that no push has moved since the
    /// sort (`pushed` 0) is where the sort put it, inside its voxel.
    fn strays(&self) -> bool {
        let dt = self.push.dt;
        (0..self.cells.len()).any(|k| {
            self.pushed[k] != 0
                && self.mapping.strays_from(
                    self.pos[k] + self.vel[k] * dt,
                    self.wide.stray_radius(self.radii[k]),
                    self.cells[k],
                )
        })
    }

    /// Every pair of neighbouring voxels (round `round`), listing the near
    /// ones: the summed overlap, or `None` when the step is done (no pair
    /// overlaps by more than [`MAX_OVERLAP`]), or stalled (a crowd pressed
    /// together gains little from more rounds this step).
    fn full_sweep<const QUICK: bool>(&mut self, round: u32) -> Option<f32> {
        let Self {
            push,
            pos,
            vel,
            radii,
            ids,
            cells,
            pairs,
            engulfed,
            moved,
            pushed,
            cap,
            wide,
            windows,
            ..
        } = self;
        let (pos, vel, radii, ids, cells) = (*pos, &mut **vel, *radii, *ids, *cells);
        pairs.clear();
        engulfed.clear();
        moved.fill(0);
        let mut full = FullSweep {
            track: Track::at(moved, pushed, round),
            pairs,
            engulfed,
            cap: *cap,
            capped: false,
            worst: 0.0,
            total: 0.0,
        };
        if QUICK {
            sweep_voxels(cells, |own, after| {
                full.voxel(push, (pos, vel, radii, ids), cells, (own, after));
            });
        } else {
            sweep(cells, |a, b| {
                full.meet(push, (pos, vel, radii, ids), a as usize, b as usize);
            });
        }
        // Then the large bubbles' pairs beyond the neighbouring voxels.
        let dt = push.dt;
        wide.visit(cells, radii, windows, |a, b| {
            let (pa, pb) = (pos[a] + vel[a] * dt, pos[b] + vel[b] * dt);
            if !far((pa, radii[a]), (pb, radii[b])) {
                full.meet(push, (pos, vel, radii, ids), a, b);
            }
        });
        let FullSweep {
            worst,
            total,
            capped,
            ..
        } = full;
        self.capped = capped;
        if worst <= MAX_OVERLAP || (total > STALL * self.last_sweep && worst <= DEEP) {
            return None;
        }
        self.last_sweep = total;
        Some(total)
    }

    /// The pairs a fast bubble is in (round `round`): the others cannot
    /// have come near since the full sweep ([`Moved`]), and the near ones
    /// are on the list already.
    fn fast_sweep(&mut self, round: u32) {
        let Self {
            push,
            pos,
            vel,
            radii,
            ids,
            cells,
            pairs,
            moved,
            pushed,
            cap,
            capped,
            wide,
            large,
            windows,
            ..
        } = self;
        let (pos, vel, radii, ids, cells) = (*pos, &mut **vel, *radii, *ids, *cells);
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
                let (_, near) = push.pair(
                    pos,
                    vel,
                    radii,
                    ids,
                    &mut Track::at(moved, pushed, round),
                    (a as usize, b as usize),
                );
                if near {
                    list(pairs, *cap, capped, (a, b));
                }
            });
        }
        // The large bubbles' pairs beyond the neighbouring voxels, with a
        // fast bubble in them: from the large bubbles' windows, or from the
        // fast bubbles' when they are fewer.
        if wide.reach == 0 {
            return;
        }
        let many = moved.iter().filter(|&&m| m & FAST != 0).count() >= *large;
        let mut state = (&mut **moved, &mut **pushed, vel, &mut **pairs, &mut *capped);
        let from = |s: &FastState<'_>, a: usize| {
            if many {
                wide.is_large(radii[a])
            } else {
                s.0[a] & FAST != 0
            }
        };
        wide.visit_from(cells, radii, windows, &mut state, from, |s, a, b| {
            let (moved, pushed, vel, pairs, capped) = s;
            if many && moved[a] & FAST == 0 && moved[b] & FAST == 0 {
                return;
            }
            let (_, near) = push.pair(
                pos,
                vel,
                radii,
                ids,
                &mut Track::at(moved, pushed, round),
                (a, b),
            );
            if near {
                list(pairs, *cap, capped, (a as u32, b as u32));
            }
        });
    }

    /// Rounds over the near pairs until they are apart, after a sweep
    /// whose summed overlap was `last`. Apart, the step is done unless a
    /// pair off the list may overlap ([`Moved`]: then another sweep) or a
    /// bubble strays (with `resort`: [`Rounds::resort_if_strayed`]). A stall
    /// ends the step.
    fn near_rounds<const QUICK: bool>(
        &mut self,
        count: &mut Count,
        mut last: f32,
        resort: bool,
    ) -> Next {
        for k in 1..ITERATIONS / SWEEPS {
            count.rounds += 1;
            let (worst, total) = self.near_round::<QUICK>(count.rounds, k > 1);
            if worst <= MAX_OVERLAP {
                if !self.capped && self.all_slow() {
                    return self.resort_if_strayed(resort && count.sweeps < SWEEPS);
                }
                return Next::Sweep;
            }
            if total > STALL * last && worst <= DEEP {
                return Next::Done;
            }
            last = total;
        }
        Next::Sweep
    }

    /// One round (`round`) over the near pairs: the worst overlap (of the
    /// smaller radius) and the summed overlap. After a round over this
    /// same list (`again`), a pair neither of whose bubbles a push has
    /// moved in that round or since is as it was when that round found it
    /// apart ([`Track`]), and is passed over.
    #[inline(always)]
    fn near_round<const QUICK: bool>(&mut self, round: u32, again: bool) -> (f32, f32) {
        let Self {
            push,
            pos,
            vel,
            radii,
            ids,
            pairs,
            moved,
            pushed,
            ..
        } = self;
        let (pos, vel, radii, ids) = (*pos, &mut **vel, *radii, *ids);
        let (mut worst, mut total) = (0.0f32, 0.0f32);
        let since = if again { round as u8 - 1 } else { 0 };
        for &(a, b) in pairs.iter() {
            if QUICK && pushed[a as usize] < since && pushed[b as usize] < since {
                continue;
            }
            let (o, _) = push.pair(
                pos,
                vel,
                radii,
                ids,
                &mut Track::at(moved, pushed, round),
                (a as usize, b as usize),
            );
            if o > worst {
                worst = o;
            }
            total += o;
        }
        (worst, total)
    }

    /// Whether every bubble moved less than [`Moved::LIMIT`] of its radius
    /// since the full sweep: then no pair off the list can overlap.
    fn all_slow(&self) -> bool {
        let slow = |(&m, &r): (&u32, &f32)| Moved::distance(m) < Moved::LIMIT * r;
        self.moved.iter().zip(self.radii.iter()).all(slow)
    }

    /// The step ends apart, unless a bubble strays from its voxel and the
    /// step may sort again (`resort`).
    fn resort_if_strayed(&self, resort: bool) -> Next {
        if resort && self.strays() {
            Next::Resort
        } else {
            Next::Done
        }
    }
}
