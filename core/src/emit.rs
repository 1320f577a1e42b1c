//! Stage 4: emission. By default ([`crate::Emission::Trapped`]) the voxels
//! whose air was cut off from the open air at this frame (found by
//! `crate::air`) become bubbles holding their volume: [`emit_trapped`]. The
//! paper's rule ([`crate::Emission::Paper`]): an empty voxel (no water, no
//! bubble) under enough water traps air and a bubble appears at its centre;
//! sites that the culling rule would call isolated, or whose centre is
//! outside the container, are skipped ([`find_sites`], [`emit`]).

use alloc::vec::Vec;

use crate::air::Air;
use crate::bubbles::{Bubble, Bubbles};
use crate::context::StepContext;
use crate::grid::{CellKey, Grid};
use crate::math::Vec3;
use crate::neighbourhood::Neighbourhood;
use crate::params::Params;
use crate::rng::{VoxelStream, emission_units};

/// Result of one emission pass.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct EmitCounts {
    pub emitted: u64,
    pub capped: u64,
    /// Air in the bubbles born (m^3).
    pub air: f64,
    /// Air of the bubbles not born for `max_bubbles` (m^3).
    pub air_capped: f64,
}

/// Finds the voxels that trap air, in ascending key order, into `out`.
///
/// A candidate is a voxel below some water voxel. Each candidate is examined
/// once, by the first water voxel (in offset order) of the layer above it.
#[inline(never)]
pub(crate) fn find_sites(grid: &Grid, nb: &Neighbourhood, params: &Params, out: &mut Vec<CellKey>) {
    out.clear();
    let above = nb.above();
    for &water in grid.water_keys() {
        // Under the surface every candidate is full: skip them at once.
        if grid.all_occupied_behind(water, above) {
            continue;
        }
        for (j, &o) in above.iter().enumerate() {
            let site = water - o;
            if grid.is_occupied(site) {
                continue;
            }
            // Is `water` the first water voxel above `site`? Offsets before j
            // must be dry.
            if above[..j].iter().any(|&p| grid.is_water(site + p)) {
                continue;
            }
            let n = 1 + grid.count_water(site, &above[j + 1..]);
            if n < params.emit_water_above_min {
                continue;
            }
            // A site the cull would call isolated would only flicker for one
            // frame: the original emitted it and deleted it next frame.
            let dry = nb.block().len() as u32 - grid.count_solid(site, nb.block());
            if dry >= params.isolated_dry_min {
                continue;
            }
            let centre = grid.mapping().centre(site);
            if grid.container().is_some_and(|b| !b.contains(centre)) {
                continue;
            }
            // Far from the origin an f32 may not resolve a voxel: a bubble
            // whose centre rounds into another voxel is not emitted.
            if grid.mapping().cell_of(centre) != Some(site) {
                continue;
            }
            out.push(site);
        }
    }
    out.sort_unstable_by_key(|k| (k.x, k.y, k.z));
}

/// Spawns one bubble per site (until `max_bubbles`), ids in site order.
#[inline(never)]
pub(crate) fn emit(
    bubbles: &mut Bubbles,
    ctx: &StepContext<'_>,
    next_id: &mut u64,
    sites: &[CellKey],
) -> EmitCounts {
    let (grid, nb, params, frame) = (ctx.grid, ctx.nb, ctx.params, ctx.frame);
    let mut counts = EmitCounts::default();
    for &site in sites {
        let [u, v] = emission_units(params.seed, frame, site);
        let radius = params.radius_from(u, v);
        if bubbles.len() >= params.max_bubbles {
            counts.capped += 1;
            counts.air_capped += crate::math::ball_volume(radius);
            continue;
        }
        let velocity = grid.surroundings(site, nb.block()).mean_velocity;
        let mut position = grid.mapping().centre(site);
        if params.contact
            && let Some(c) = grid.container()
        {
            // The sphere clear of the floor and walls, as long as its centre
            // stays in its voxel (it does for radii up to half a voxel).
            let q = c.clamp_sphere(position, radius, params.flat_axis());
            if grid.mapping().cell_of(q) == Some(site) {
                position = q;
            }
        }
        // A bubble the cull would call escaped would flicker for a frame.
        if params.escape && crate::cull::escaped(ctx, site, position, radius) {
            continue;
        }
        push_new(bubbles, next_id, &mut counts, position, velocity, radius);
    }
    counts
}

/// Appends a new bubble with the next id, and counts it.
#[inline]
fn push_new(
    bubbles: &mut Bubbles,
    next_id: &mut u64,
    counts: &mut EmitCounts,
    position: crate::math::Vec3,
    velocity: crate::math::Vec3,
    radius: f32,
) {
    append_born(bubbles, next_id, position, velocity, radius);
    counts.emitted += 1;
    counts.air += crate::math::ball_volume(radius);
}

/// Appends a bubble born now (age 0, not foam) with the next id: every
/// source's birth.
#[inline]
pub(crate) fn append_born(
    bubbles: &mut Bubbles,
    next_id: &mut u64,
    position: crate::math::Vec3,
    velocity: crate::math::Vec3,
    radius: f32,
) {
    bubbles.push(Bubble {
        position,
        velocity,
        radius,
        age: 0.0,
        id: *next_id,
        foam: false,
    });
    *next_id += 1;
}

/// Most bubbles one voxel's trapped air becomes: a bound on the draws when
/// `radius_min` is tiny. At physical sizes (0.1 to 5 mm, the spectrum's
/// mean bubble about 4e-9 m^3) an 8 cm voxel's air needs about 128,000;
/// `Params::max_bubbles` bounds them all first.
pub const MAX_BUBBLES_PER_VOXEL: u32 = 1 << 20;

/// `1 / phi`, the golden ratio's inverse: the step between the quantiles
/// of the radii that split one voxel's air.
const GOLDEN: f32 = 0.618_034;

/// [`Emission::Trapped`](crate::Emission::Trapped): the air's sites
/// ([`Air::sites`]) become bubbles. The sites are taken in order, each
/// adding its volume (the voxel's part inside the container's box, plus its
/// border air, [`Air::border_air`]: the air of the partly wet voxels beside
/// it) to the air left; at each, the
/// bubbles that the air left can hold are emitted there, radii
/// [`Params::radius_at`] the quantiles `frac(q0 + k / phi)` (`q0` the first
/// draw of the first site's stream, [`VoxelStream::trapped`];
/// `k = 0, 1, ...` over the frame); what a site cannot hold carries to the
/// next. The last site's
/// rest becomes one bubble of that volume (dropped if its radius would be
/// below `radius_min`), so the bubbles hold the frame's trapped air to
/// within one `radius_min` bubble. Each bubble is placed uniformly
/// where its sphere fits in that part (in its middle on an axis where it
/// does not). Ids in site order, then draw order. Once
/// [`Params::max_bubbles`] bubbles are alive, the frame's later sites are
/// not drawn: each counts once in `capped`, and their air in `air_capped`.
#[inline(never)]
pub(crate) fn emit_trapped(
    bubbles: &mut Bubbles,
    ctx: &StepContext<'_>,
    next_id: &mut u64,
    air: &Air,
) -> EmitCounts {
    let (sites, border_air) = (air.sites(), air.border_air());
    let (grid, nb, params, frame) = (ctx.grid, ctx.nb, ctx.params, ctx.frame);
    use crate::math::cbrt_f32;
    const FOUR_THIRDS_PI: f32 = 4.0 / 3.0 * core::f32::consts::PI;
    let mut counts = EmitCounts::default();
    let flat = params.flat_axis();
    let mapping = grid.mapping();
    let Some(&first) = sites.first() else {
        return counts;
    };
    // Quantiles `frac(q0 + k / phi)` over the frame's sites in order: each
    // uniform, together evenly spread, so that the count a volume of air
    // makes hardly varies with where the voxels fall.
    let mut q = VoxelStream::trapped(params.seed, frame, first).unit();
    let mut left = 0.0f32;
    // The frame's trapped air, for the tally of what could not be placed.
    let mut offered = 0.0f64;
    for (i, &site) in sites.iter().enumerate() {
        let centre = mapping.centre(site);
        // In 2D the plane itself may lie outside the container: nothing
        // there is inside (the cull would take it at once).
        if grid.container().is_some_and(|c| !c.contains(centre)) {
            continue;
        }
        let velocity = grid.surroundings(site, nb.block()).mean_velocity;
        let part = SitePart::of(ctx, site);
        let (lo, hi, volume) = (part.lo, part.hi, part.volume);
        let mut rng = VoxelStream::trapped(params.seed, frame, site);
        // The first draw is the quantile phase (the first site's is used).
        let _ = rng.unit();
        let air = volume + border_air.get(i).copied().unwrap_or(0.0);
        left += air;
        offered += f64::from(air);
        let last_site = i + 1 == sites.len();
        // The budget reached: this site's air is not born, and no more is
        // drawn this frame (the tally below counts its air).
        if bubbles.len() >= params.max_bubbles {
            counts.capped += 1;
            continue;
        }
        for _ in 0..MAX_BUBBLES_PER_VOXEL {
            let mut radius = params.radius_at(q);
            let mut v_bubble = FOUR_THIRDS_PI * radius * radius * radius;
            if v_bubble > left {
                // Carried to the next site; the last site's rest makes one
                // bubble of its own volume, if that is not below radius_min.
                if !last_site || cbrt_f32(left / FOUR_THIRDS_PI) < params.radius_min {
                    break;
                }
                radius = cbrt_f32(left / FOUR_THIRDS_PI);
                v_bubble = left;
            }
            q += GOLDEN;
            if q >= 1.0 {
                q -= 1.0;
            }
            // A sphere wider than the voxel's part inside the container is
            // made to fit it (down to radius_min); the air it leaves stays.
            let fit = (0..3)
                .filter(|&a| Some(a) != flat)
                .map(|a| 0.5 * (hi[a] - lo[a]))
                .fold(f32::INFINITY, f32::min);
            if radius > fit {
                radius = fit.max(params.radius_min);
                v_bubble = FOUR_THIRDS_PI * radius * radius * radius;
            }
            left -= v_bubble;
            let w = [rng.unit(), rng.unit(), rng.unit()];
            let position = part.place(ctx, site, radius, w);
            push_new(bubbles, next_id, &mut counts, position, velocity, radius);
            if bubbles.len() >= params.max_bubbles {
                break;
            }
            if left <= 0.0 {
                break;
            }
        }
    }
    // Air no bubble took: the budget reached, a voxel's most bubbles
    // reached, or a last remnant under radius_min.
    counts.air_capped += (offered - counts.air - counts.air_capped).max(0.0);
    counts
}

/// The part of a trapped-air site's voxel inside the container's box, which
/// holds its air: its corners (m; the voxel's on a flattened 2D axis) and
/// its volume (m^3, a voxel's depth on that axis).
struct SitePart {
    centre: Vec3,
    lo: Vec3,
    hi: Vec3,
    volume: f32,
}

impl SitePart {
    /// The part of voxel `site`.
    fn of(ctx: &StepContext<'_>, site: CellKey) -> Self {
        let h = ctx.params.cell_size;
        let flat = ctx.params.flat_axis();
        let centre = ctx.grid.mapping().centre(site);
        let (mut lo, mut hi) = (centre - 0.5 * h, centre + 0.5 * h);
        if let Some(c) = ctx.grid.container() {
            for axis in 0..3 {
                if Some(axis) != flat {
                    lo[axis] = lo[axis].max(c.aabb.min[axis]);
                    hi[axis] = hi[axis].min(c.aabb.max[axis]).max(lo[axis]);
                }
            }
        }
        let mut volume = 1.0f32;
        for axis in 0..3 {
            volume *= if Some(axis) == flat {
                h
            } else {
                hi[axis] - lo[axis]
            };
        }
        Self {
            centre,
            lo,
            hi,
            volume,
        }
    }

    /// Where a bubble of radius `radius` goes in the part of voxel `site`:
    /// uniformly where its sphere fits (`w`, three uniform draws), in the
    /// middle on an axis where it does not, and kept in the voxel and the
    /// container.
    fn place(&self, ctx: &StepContext<'_>, site: CellKey, radius: f32, w: [f32; 3]) -> Vec3 {
        let Self { centre, lo, hi, .. } = *self;
        let (params, mapping) = (ctx.params, ctx.grid.mapping());
        let flat = params.flat_axis();
        let mut position = centre;
        for axis in 0..3 {
            if Some(axis) == flat {
                continue;
            }
            let room = hi[axis] - lo[axis] - 2.0 * radius;
            position[axis] = if room > 0.0 {
                lo[axis] + radius + w[axis] * room
            } else {
                0.5 * (lo[axis] + hi[axis])
            };
        }
        if mapping.cell_of(position) != Some(site) {
            position = centre;
        }
        if let Some(c) = ctx.grid.container() {
            // A cylinder's wall cuts the voxel: the sphere inside (with
            // contact; else its centre). Where that would leave the
            // voxel, the same from the voxel's centre, else the centre
            // itself (a voxel that is not wall has it inside).
            let inside = |p: Vec3| {
                if params.contact {
                    c.clamp_sphere(p, radius, flat)
                } else {
                    c.clamp(p)
                }
            };
            let q = inside(position);
            position = if mapping.cell_of(q) == Some(site) {
                q
            } else {
                let q = inside(centre);
                if mapping.cell_of(q) == Some(site) {
                    q
                } else {
                    centre
                }
            };
            // 2D bubbles stay in the plane.
            if let Some(a) = flat {
                position[a] = centre[a];
            }
        }
        position
    }
}
