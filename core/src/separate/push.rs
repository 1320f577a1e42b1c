//! One push and what it records: the pair kernel of the rounds
//! ([`Push::pair`]), the full sweep's per-voxel loops ([`FullSweep`]),
//! and how far each bubble moved ([`Moved`], [`Track`]).

use alloc::vec::Vec;
use core::ops::Range;

use super::voxels::Span;
use super::{ITERATIONS, NEAR, OVER_RELAX, TILT};
use crate::grid::CellKey;
use crate::math::{Vec3, comp, set_comp};
use crate::params::Container;
use crate::rise::RiseTable;

/// How far a bubble's next position moved in this step's rounds, one
/// `u32` a bubble: the bits of an f32 distance (m), the sum of the moves'
/// components, so never less than the distance moved, plus the [`FAST`]
/// flag.
///
/// A sweep lists every pair closer than [`NEAR`] times its summed radii.
/// A pair off the list was at least `NEAR - 1` of its summed radii further
/// apart than touching when the sweep met it, so it can overlap later only
/// if its bubbles moved that far since, together; neither did if each
/// moved less than [`Moved::LIMIT`] of its own radius. A bubble is slow
/// while it has moved less than that since the full sweep (which met every
/// pair): its distance counts from there. A fast one (flagged) is met again
/// with all its neighbours at each later sweep, and its distance counts
/// from the last one. So once the near pairs are apart and every distance
/// is under the limit, no pair overlaps by more than [`super::MAX_OVERLAP`], and
/// the sweeps after the first meet only the fast bubbles' pairs.
pub(super) struct Moved;

/// [`Moved`]'s flag of a fast bubble.
pub(super) const FAST: u32 = 1 << 31;

impl Moved {
    /// The distance a bubble may move, of its radius, and stay slow.
    pub(super) const LIMIT: f32 = NEAR - 1.0;

    /// The distance in `m`.
    #[inline(always)]
    pub(super) fn distance(m: u32) -> f32 {
        f32::from_bits(m & !FAST)
    }

    /// Adds the move from `from` to `to` to `m`.
    #[inline(always)]
    pub(super) fn add(m: &mut u32, to: Vec3, from: Vec3) {
        let d = (to - from).abs();
        *m = (Self::distance(*m) + (d.x + d.y + d.z)).to_bits() | (*m & FAST);
    }
}

/// Lists a near pair, or notes that the list (at most `cap` pairs) is full.
#[inline(always)]
pub(super) fn list(pairs: &mut Vec<(u32, u32)>, cap: usize, capped: &mut bool, pair: (u32, u32)) {
    if pairs.len() < cap {
        pairs.push(pair);
    } else {
        *capped = true;
    }
}

/// What a push records: how far each bubble moved ([`Moved`]), and the
/// round in which a push last moved it (`pushed`, 0 before the first:
/// rounds count from 1, at most [`ITERATIONS`], so a byte holds them).
/// A pair of the near list that a round found apart, neither of whose
/// bubbles a push has moved in that round or since, is still apart: the
/// rounds over the list pass over it.
pub(super) struct Track<'a> {
    pub(super) moved: &'a mut [u32],
    pub(super) pushed: &'a mut [u8],
    pub(super) round: u8,
}

const _: () = assert!(ITERATIONS < 256);

impl<'a> Track<'a> {
    /// What the pushes of round `round` record.
    #[inline(always)]
    pub(super) fn at(moved: &'a mut [u32], pushed: &'a mut [u8], round: u32) -> Self {
        Self {
            moved,
            pushed,
            round: round as u8,
        }
    }
}

/// A sweep over every pair of neighbouring voxels ([`super::voxels::sweep_voxels`]):
/// each pair in [`super::voxels::sweep`]'s order, through [`Push::pair`] unless
/// its spheres are far apart (then it does nothing), with the next
/// position of the bubble a loop holds computed once for its pairs (again
/// after a push). It lists the near pairs, and sums the overlaps. (The bubbles'
/// columns are passed to each call, not kept here: in locals, their
/// pointers stay in registers through the loops.)
pub(super) struct FullSweep<'a> {
    pub(super) track: Track<'a>,
    pub(super) pairs: &'a mut Vec<(u32, u32)>,
    /// The pairs one of whose spheres lies inside the other's ([`engulfs`]):
    /// not pushed, joined after the rounds.
    pub(super) engulfed: &'a mut Vec<(u32, u32)>,
    /// The most pairs the list holds.
    pub(super) cap: usize,
    /// Whether a near pair found the list full.
    pub(super) capped: bool,
    /// The worst overlap met, of the smaller radius.
    pub(super) worst: f32,
    /// The summed overlaps.
    pub(super) total: f32,
}

/// The columns of the bubbles the rounds meet: positions, velocities,
/// radii and ids.
pub(super) type Columns<'a, 'b> = (&'a [Vec3], &'b mut [Vec3], &'a [f32], &'a [u64]);

/// Whether one of spheres at `pa` and `pb` lies wholly inside the other
/// (their centres at most the difference of their radii apart, so never
/// for equal radii), and their summed volume's `r^3` is within `limit`
/// ([`Push::join_limit`]). No film of water parts two such bubbles: they
/// are one bubble of air, and [`super::separate`] joins them rather than
/// pushing the smaller out through the larger.
#[inline(always)]
pub(super) fn engulfs((pa, ra): (Vec3, f32), (pb, rb): (Vec3, f32), limit: f32) -> bool {
    let gap = ra - rb;
    gap != 0.0 && (pb - pa).length_squared() <= gap * gap && ra * ra * ra + rb * rb * rb <= limit
}

/// Whether spheres at `pa` and `pb` are at least [`NEAR`] times their
/// summed radii apart: [`Push::pair`]'s tests as it makes them, so such a
/// pair is one it finds apart and not near.
#[inline(always)]
pub(super) fn far((pa, ra): (Vec3, f32), (pb, rb): (Vec3, f32)) -> bool {
    let reach = ra + rb;
    (pb - pa).length_squared() >= NEAR * NEAR * reach * reach
}

impl FullSweep<'_> {
    /// A pair not far apart: pushed apart if it overlaps, listed if near.
    /// Out of line: most pairs are far, and their loops keep their values
    /// in registers.
    #[inline(never)]
    pub(super) fn meet(
        &mut self,
        ctx: &Push<'_>,
        (pos, vel, radii, ids): Columns<'_, '_>,
        a: usize,
        b: usize,
    ) {
        let dt = ctx.dt;
        if engulfs(
            (pos[a] + vel[a] * dt, radii[a]),
            (pos[b] + vel[b] * dt, radii[b]),
            ctx.join_limit,
        ) {
            self.engulfed.push((a as u32, b as u32));
            return;
        }
        let (o, near) = ctx.pair(pos, vel, radii, ids, &mut self.track, (a, b));
        if near {
            list(self.pairs, self.cap, &mut self.capped, (a as u32, b as u32));
        }
        // `f32::max` without its NaN test (an overlap is a number).
        if o > self.worst {
            self.worst = o;
        }
        self.total += o;
    }

    /// The pairs of one voxel: its own (`a` before `b`), then each bubble
    /// `b` of the spans after it with each `a` of the voxel.
    #[inline(always)]
    pub(super) fn voxel(
        &mut self,
        ctx: &Push<'_>,
        (pos, vel, radii, ids): Columns<'_, '_>,
        cells: &[CellKey],
        (own, after): (Range<usize>, &[Span; 5]),
    ) {
        let dt = ctx.dt;
        // Bubble `k`'s next position and radius, as `Push::pair` has them.
        let next = |vel: &[Vec3], k: usize| (pos[k] + vel[k] * dt, radii[k]);
        if own.len() == 1 {
            // A voxel of one bubble (most, in a sparse crowd): its next
            // position held through all its pairs.
            let i = own.start;
            let mut pi = next(vel, i);
            for span in after {
                for j in span.iter(cells) {
                    if !far(pi, next(vel, j)) {
                        self.meet(ctx, (pos, vel, radii, ids), i, j);
                        pi = next(vel, i);
                    }
                }
            }
            return;
        }
        for i in own.clone() {
            let mut pi = next(vel, i);
            for j in i + 1..own.end {
                if !far(pi, next(vel, j)) {
                    self.meet(ctx, (pos, vel, radii, ids), i, j);
                    pi = next(vel, i);
                }
            }
        }
        for span in after {
            for j in span.iter(cells) {
                let mut pj = next(vel, j);
                for i in own.clone() {
                    if !far(next(vel, i), pj) {
                        self.meet(ctx, (pos, vel, radii, ids), i, j);
                        pj = next(vel, j);
                    }
                }
            }
        }
    }
}

/// What a push needs besides the bubbles.
#[derive(Clone, Copy)]
pub(super) struct Push<'a> {
    pub(super) contact: Option<&'a Container>,
    pub(super) flat: Option<usize>,
    pub(super) up: usize,
    pub(super) dt: f32,
    pub(super) parting: Parting<'a>,
    /// The largest `r^3` a join may make: `radius_max^3`, with room for
    /// rounding (as merging tests it), so no join passes `radius_max`.
    pub(super) join_limit: f32,
}

/// How fast two overlapping bubbles may part (m/s): as fast as the larger of
/// the two rises through still water. What drives two touching bubbles
/// apart is buoyancy and the flow, and buoyancy alone moves a bubble at
/// most at its rise speed. A pair apart is kept apart at any speed (that
/// is the contact); a pair that overlaps (born packed in a pocket's air, or
/// pressed into a raft) parts at this speed at most, so it takes the same
/// seconds at any step.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Parting<'a> {
    /// The rise speed of [`crate::Motion::Physical`].
    Physical(&'a RiseTable),
    /// The paper's rise speed: `buoyancy * radius`, in m/s per m.
    Paper(f32),
}

impl Parting<'_> {
    /// The most separating speed (m/s) of a pair of radii `ra`, `rb`.
    #[inline(always)]
    fn speed(self, ra: f32, rb: f32) -> f32 {
        let r = ra.max(rb);
        match self {
            Self::Physical(rise) => rise.speed(r),
            Self::Paper(buoyancy) => buoyancy * r,
        }
    }
}

impl Push<'_> {
    /// Pushes the next positions of the pair `(a, b)` apart if their spheres
    /// overlap (each by its share: the other's part of their summed volume),
    /// through their velocities, as far as [`Parting`] allows this step;
    /// returns the overlap before the push that this step may part, of the
    /// smaller radius (0 when apart, or parting as fast as allowed), and
    /// whether the pair is near (centres closer than [`NEAR`] times their
    /// summed radii).
    #[inline(always)]
    pub(super) fn pair(
        &self,
        pos: &[Vec3],
        vel: &mut [Vec3],
        radii: &[f32],
        ids: &[u64],
        m: &mut Track<'_>,
        (a, b): (usize, usize),
    ) -> (f32, bool) {
        let (ra, rb) = (radii[a], radii[b]);
        let (pa, pb) = (pos[a] + vel[a] * self.dt, pos[b] + vel[b] * self.dt);
        let d = pb - pa;
        let reach = ra + rb;
        let d2 = d.length_squared();
        if d2 >= reach * reach {
            return (0.0, d2 < NEAR * NEAR * reach * reach);
        }
        let dist = crate::math::sqrt_f32(d2);
        let overlap = reach - dist;
        // Coincident centres part along up, the smaller id below.
        let mut n = if dist > 1e-12 * reach {
            d / dist
        } else {
            let mut u = Vec3::ZERO;
            u[self.up] = if ids[a] < ids[b] { 1.0 } else { -1.0 };
            u
        };
        // Side by side (a raft held at the surface, whose centres share a
        // height): the smaller one also goes down, under the other, as
        // the only way out of a crowd pressed against a lid.
        let n_up = comp(n, self.up);
        if n_up.abs() < TILT {
            set_comp(&mut n, self.up, n_up + if rb < ra { -TILT } else { TILT });
            n = n.normalize_or_zero();
        }
        if let Some(axis) = self.flat {
            set_comp(&mut n, axis, 0.0);
        }
        // A pair that overlaps now parts no faster than `Parting` allows:
        // its centres may come at most that far apart this step. One apart
        // now is kept apart, as far again as its overlap (over-relaxed).
        let now = (pos[b] - pos[a]).length();
        let reachable = now + self.parting.speed(ra, rb) * self.dt;
        let amount = if reachable < reach {
            reachable - dist
        } else {
            overlap * OVER_RELAX
        };
        if amount.partial_cmp(&0.0) != Some(core::cmp::Ordering::Greater) {
            // Parting as fast as it may already: left to the steps after.
            return (0.0, true);
        }
        let (va, vb) = (ra * ra * ra, rb * rb * rb);
        let (wa, wb) = (va / (va + vb), vb / (va + vb));
        let mut na = pa - n * (amount * wb);
        let mut nb = pb + n * (amount * wa);
        if let Some(c) = self.contact {
            na = c.clamp_sphere(na, ra, self.flat);
            nb = c.clamp_sphere(nb, rb, self.flat);
        }
        vel[a] = (na - pos[a]) / self.dt;
        vel[b] = (nb - pos[b]) / self.dt;
        Moved::add(&mut m.moved[a], pos[a] + vel[a] * self.dt, pa);
        Moved::add(&mut m.moved[b], pos[b] + vel[b] * self.dt, pb);
        m.pushed[a] = m.round;
        m.pushed[b] = m.round;
        // The overlap this step may part, of the smaller radius.
        (overlap.min(amount) / ra.min(rb), true)
    }
}
