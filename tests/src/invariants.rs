//! The method's invariants after one step (properties 1 to 3), checked from
//! the outside: the water voxels are recomputed from the input, the
//! neighbourhoods rebuilt here. Used by the property tests and the fuzzers.

use std::collections::{HashMap, HashSet};

use aerate_core::spec::CellMapping;
use aerate_core::spec::{quantize_velocity, velocity_quantum};
use aerate_core::{BubbleSim, Dimension, Emission, IVec3, Params, Shape, StepStats, Vec3};

/// Water voxels of a frame: the voxels of particles that are finite, in the
/// key range, and whose velocity is in the accepted range.
#[must_use]
pub fn water_cells(p: &Params, positions: &[Vec3], velocities: &[Vec3]) -> HashSet<IVec3> {
    let mapping = CellMapping::new(p);
    let inv_q = 1.0 / velocity_quantum(p.cell_size);
    positions
        .iter()
        .zip(velocities)
        .filter(|(x, v)| x.is_finite() && v.is_finite() && quantize_velocity(**v, inv_q).is_some())
        .filter_map(|(x, _)| mapping.cell_of(*x))
        .collect()
}

/// The particle test of being in water, worked out by brute force: the
/// engine's rule (`core/src/wet.rs`) from the outside.
struct Wet {
    on: bool,
    spacing: f32,
    full: u32,
    counts: HashMap<IVec3, u32>,
    /// The finite particles in water voxels.
    points: Vec<Vec3>,
    flat: Option<usize>,
}

impl Wet {
    fn new(p: &Params, positions: &[Vec3], velocities: &[Vec3]) -> Self {
        let on = p.escape
            && p.surface == aerate_core::Surface::Particles
            && p.motion == aerate_core::Motion::Physical;
        let h = p.cell_size;
        let side = if p.particle_radius > 0.0 {
            (2.0 * p.particle_radius).min(h)
        } else {
            0.5 * h
        };
        let spacing = side;
        let f = h / spacing;
        let full = match p.dimension {
            Dimension::Three => f * f * f,
            Dimension::Two => f * f,
        };
        let mapping = CellMapping::new(p);
        let inv_q = 1.0 / velocity_quantum(h);
        let mut counts: HashMap<IVec3, u32> = HashMap::new();
        for (x, v) in positions.iter().zip(velocities) {
            if x.is_finite()
                && v.is_finite()
                && quantize_velocity(*v, inv_q).is_some()
                && let Some(k) = mapping.cell_of(*x)
            {
                *counts.entry(k).or_default() += 1;
            }
        }
        let points = positions
            .iter()
            .filter(|x| x.is_finite())
            .filter(|x| {
                mapping
                    .cell_of(**x)
                    .is_some_and(|k| counts.contains_key(&k))
            })
            .copied()
            .collect();
        Self {
            on,
            spacing,
            full: (full + 0.5).max(1.0) as u32,
            counts,
            points,
            flat: p.flat_axis(),
        }
    }

    /// Bulk water: a full voxel's particles, or half of them with water
    /// beside every face.
    fn in_bulk(&self, k: IVec3) -> bool {
        let n = self.counts.get(&k).copied().unwrap_or(0);
        if n == 0 {
            return false;
        }
        n >= self.full
            || (2 * n >= self.full
                && (0..3).filter(|&a| Some(a) != self.flat).all(|a| {
                    let mut e = IVec3::ZERO;
                    e[a] = 1;
                    self.counts.contains_key(&(k + e)) && self.counts.contains_key(&(k - e))
                }))
    }

    /// Whether the rule keeps a bubble at `x` of radius `r` in voxel `k`.
    fn holds(&self, mapping: &CellMapping, k: IVec3, x: Vec3, r: f32) -> bool {
        if !self.on || self.in_bulk(k) {
            return true;
        }
        let reach = r + self.spacing;
        let (Some(lo), Some(hi)) = (
            mapping.cell_of(x - Vec3::splat(reach)),
            mapping.cell_of(x + Vec3::splat(reach)),
        ) else {
            return true;
        };
        if (hi - lo).max_element() > 8 {
            return true;
        }
        self.points.iter().any(|&q| {
            let mut d = q - x;
            if let Some(a) = self.flat {
                d[a] = 0.0;
            }
            d.length_squared() <= reach * reach
        })
    }
}

/// The block (own cell included) and the layer above, as offsets.
#[must_use]
pub fn shapes(p: &Params) -> (Vec<IVec3>, Vec<IVec3>) {
    let up = p.up.index();
    let flat = (p.dimension == Dimension::Two).then(|| p.up.horizontal().1);
    let mut block = Vec::new();
    for dx in -1..=1 {
        for dy in -1..=1 {
            for dz in -1..=1 {
                let o = IVec3::new(dx, dy, dz);
                if flat.is_none_or(|a| o[a] == 0) {
                    block.push(o);
                }
            }
        }
    }
    let above = block.iter().copied().filter(|o| o[up] == 1).collect();
    (block, above)
}

/// How many of `offs` around `k` are in `cells`.
#[must_use]
pub fn count(cells: &HashSet<IVec3>, k: IVec3, offs: &[IVec3]) -> u32 {
    offs.iter().filter(|&&o| cells.contains(&(k + o))).count() as u32
}

/// How many of `offs` around `k` hold water or lie wholly beyond the
/// container (those count as water with `Params::walls_are_water`).
#[must_use]
pub fn count_solid(p: &Params, water: &HashSet<IVec3>, k: IVec3, offs: &[IVec3]) -> u32 {
    let mapping = CellMapping::new(p);
    let range = p.bounds.filter(|_| p.walls_are_water).map(|b| {
        (
            mapping.cell_of(b.min).unwrap_or(IVec3::splat(i32::MIN)),
            mapping.cell_of(b.max).unwrap_or(IVec3::splat(i32::MAX)),
        )
    });
    offs.iter()
        .filter(|&&o| {
            let c = k + o;
            water.contains(&c)
                || range.is_some_and(|(lo, hi)| (0..3).any(|a| c[a] < lo[a] || c[a] > hi[a]))
                || (range.is_some() && !in_cylinder(p, mapping.centre(c), 0.0))
        })
        .count() as u32
}

/// True when `x` is within the cylinder of a [`Shape::Cylinder`] container
/// (plus `slack`, m); always true for a box, without bounds, or in 2D.
/// Written here from the definition, not through the engine's `Container`.
#[must_use]
pub fn in_cylinder(p: &Params, x: Vec3, slack: f32) -> bool {
    axis_offset(p, x).is_none_or(|(da, dc, r)| {
        let (da, dc) = (f64::from(da), f64::from(dc));
        (da * da + dc * dc).sqrt() <= f64::from(r + slack)
    })
}

/// Whether a voxel centre `x` is inside a cylinder container, by the
/// engine's definition of a wall voxel: the squared distance from the axis
/// at most the squared radius, in f32 (a centre exactly on the wall, which
/// shifted grid origins make common, is inside). `in_cylinder` measures in
/// f64 with a slack, for the distances the other invariants allow.
#[must_use]
pub fn centre_in_cylinder(p: &Params, x: Vec3) -> bool {
    axis_offset(p, x).is_none_or(|(da, dc, r)| da * da + dc * dc <= r * r)
}

/// For a cylinder container: `x`'s offset from the axis on the two
/// horizontal axes, and the radius (the cylinder inscribed in the bounds);
/// `None` for any other container, or none.
fn axis_offset(p: &Params, x: Vec3) -> Option<(f32, f32, f32)> {
    let b = p.bounds?;
    if p.shape != Shape::Cylinder || p.dimension == Dimension::Two {
        return None;
    }
    let (a, c) = p.up.horizontal();
    let (ca, cc) = (0.5 * (b.min[a] + b.max[a]), 0.5 * (b.min[c] + b.max[c]));
    let r = 0.5 * (b.max[a] - b.min[a]).min(b.max[c] - b.min[c]);
    Some((x[a] - ca, x[c] - cc, r))
}

/// With `Params::contact`: how far a bubble's sphere reaches into the
/// container's floor or walls (m; 0 when it is clear of them), on the axes
/// where the container is wider than the sphere, the flattened 2D axis aside.
#[must_use]
pub fn sphere_overlap(p: &Params, x: Vec3, r: f32) -> f32 {
    let Some(b) = p.bounds else { return 0.0 };
    let flat = (p.dimension == Dimension::Two).then(|| p.up.horizontal().1);
    let mut worst = 0.0f32;
    for a in 0..3 {
        if Some(a) == flat || b.max[a] - b.min[a] < 2.0 * r {
            continue;
        }
        worst = worst.max(b.min[a] - (x[a] - r)).max((x[a] + r) - b.max[a]);
    }
    if p.shape == Shape::Cylinder && p.dimension == Dimension::Three {
        let (a, c) = p.up.horizontal();
        let (ca, cc) = (0.5 * (b.min[a] + b.max[a]), 0.5 * (b.min[c] + b.max[c]));
        let big = 0.5 * (b.max[a] - b.min[a]).min(b.max[c] - b.min[c]);
        if big >= r {
            let d = (x[a] - ca).hypot(x[c] - cc);
            worst = worst.max(d + r - big);
        }
    }
    worst
}

/// Checks, after a step on this water:
/// 1. no bubble was emitted in a water voxel, or in a voxel that already held
///    a bubble (emitted bubbles are the last `stats.emitted` of the store);
///    with `Emission::Trapped`, every emitted bubble is in enclosed air
///    ([`enclosed_cells`], recomputed here), any number to a voxel; the
///    sub-grid source's (`Entrainment::Plunging`, the last
///    `stats.entrained` of them) are the other way round: each in a water
///    voxel, under the surface, any number to a voxel;
/// 2. (the paper's emission) every emitted bubble has at least the
///    threshold of water voxels above;
/// 3. no bubble is outside the container, none is isolated (bubbles in
///    enclosed air, or with trapped air at a pocket's edge, aside);
/// 4. with `Params::contact`, no bubble's sphere enters the floor or walls
///    (a new bubble may stay at its voxel's centre when its sphere cannot
///    clear them without leaving the voxel);
/// 5. with `Params::escape`, every bubble has a water voxel within its
///    radius plus half a voxel (while that reach is under a voxel);
///
/// and that every bubble is finite, its radius in range, 2D bubbles in the plane.
///
/// # Errors
/// A message naming the first broken invariant.
pub fn check_step(
    sim: &BubbleSim,
    stats: &StepStats,
    positions: &[Vec3],
    velocities: &[Vec3],
) -> Result<(), String> {
    check_step_within(sim, stats, positions, velocities, usize::MAX)
}

/// [`check_step`], recomputing the enclosed air only while the reference's
/// box (the covered voxels' key box grown by two) holds at most `max_box`
/// voxels; beyond that, the engine's own ([`BubbleSim::is_enclosed_air`],
/// which `tests/integration/oracle.rs` holds equal to the reference) stands
/// in. The fuzz targets use it: their sparse scenes flood boxes of millions
/// of voxels, seconds a run under coverage instrumentation.
///
/// # Errors
/// A message naming the first broken invariant.
pub fn check_step_within(
    sim: &BubbleSim,
    stats: &StepStats,
    positions: &[Vec3],
    velocities: &[Vec3],
    max_box: usize,
) -> Result<(), String> {
    let p = sim.params();
    let mapping = CellMapping::new(p);
    let water = water_cells(p, positions, velocities);
    let (block, above) = shapes(p);
    let bubbles = sim.bubbles();
    let n = bubbles.len();
    if stats.alive as usize != n {
        return Err(format!("stats say {} alive, store holds {n}", stats.alive));
    }
    let new_from = n
        .checked_sub(stats.emitted as usize)
        .ok_or("more emitted than alive")?;
    let mut old: HashMap<IVec3, u32> = HashMap::new();
    for pos in &bubbles.positions()[..new_from] {
        let k = mapping
            .cell_of(*pos)
            .ok_or("bubble outside the key range")?;
        *old.entry(k).or_default() += 1;
    }
    let mut new_cells = HashSet::new();
    let trapped = p.emission == Emission::Trapped;
    let covered = if trapped && !stats.air_skipped {
        covered_cells(p, positions, velocities)
    } else {
        HashSet::new()
    };
    let reference = if trapped && !stats.air_skipped {
        (key_box_volume(&covered, 2) <= max_box).then(|| enclosed_cells(p, &covered))
    } else {
        Some(HashSet::new())
    };
    let is_enclosed = |k: IVec3| match &reference {
        Some(set) => set.contains(&k),
        None => sim.is_enclosed_air(k),
    };
    let entrained_from = n
        .checked_sub(stats.entrained as usize)
        .filter(|&e| e >= new_from)
        .ok_or("more entrained than emitted")?;
    for &pos in &bubbles.positions()[entrained_from..] {
        let k = mapping
            .cell_of(pos)
            .ok_or("entrained bubble outside the key range")?;
        if !water.contains(&k) {
            return Err(format!("entrained bubble born in {k}, not a water voxel"));
        }
    }
    for &pos in &bubbles.positions()[new_from..entrained_from] {
        let k = mapping
            .cell_of(pos)
            .ok_or("new bubble outside the key range")?;
        if water.contains(&k) {
            return Err(format!("bubble emitted in water voxel {k}"));
        }
        if trapped {
            // Trapped air: only in enclosed air, any number to a voxel.
            if !is_enclosed(k) {
                return Err(format!("bubble emitted in {k}, not enclosed air"));
            }
            continue;
        }
        if old.contains_key(&k) || !new_cells.insert(k) {
            return Err(format!("bubble emitted in occupied voxel {k}"));
        }
        let a = count(&water, k, &above);
        if a < p.emit_water_above_min {
            return Err(format!(
                "bubble emitted in {k} with only {a} water voxels above"
            ));
        }
    }
    let wet = Wet::new(p, positions, velocities);
    for (i, b) in bubbles.iter().enumerate() {
        if !(b.position.is_finite() && b.velocity.is_finite() && b.age.is_finite()) {
            return Err(format!("bubble {} not finite: {b:?}", b.id));
        }
        // Merged bubbles may grow past radius_max.
        let max = if p.merge { f32::INFINITY } else { p.radius_max };
        if !(b.radius >= p.radius_min && b.radius <= max) {
            return Err(format!("bubble {} radius {} out of range", b.id, b.radius));
        }
        if let Some(bx) = &p.bounds
            && (!bx.contains(b.position)
                || !in_cylinder(p, b.position, 1e-6 * bx.max.abs().max_element().max(1.0)))
        {
            return Err(format!(
                "bubble {} outside the container at {}",
                b.id, b.position
            ));
        }
        let k = mapping
            .cell_of(b.position)
            .ok_or("bubble outside the key range")?;
        if p.contact {
            let overlap = sphere_overlap(p, b.position, b.radius);
            let slack = 1e-5
                * p.bounds
                    .map_or(1.0, |bx| bx.max.abs().max_element().max(1.0));
            let at_centre = b.age == 0.0 && b.position == mapping.centre(k);
            if overlap > slack && !at_centre {
                return Err(format!(
                    "bubble {} (radius {}, age {}, merge {}) reaches {overlap} m into the container at {}",
                    b.id, b.radius, b.age, p.merge, b.position
                ));
            }
        }
        // In enclosed air, or at a pocket's edge (a voxel the particles'
        // spheres cover, beside enclosed air), a bubble is neither isolated
        // nor escaped.
        if is_enclosed(k) || (covered.contains(&k) && block.iter().any(|o| is_enclosed(k + *o))) {
            continue;
        }
        let reach = b.radius + 0.5 * p.cell_size;
        if p.escape && reach < p.cell_size && !water.contains(&k) {
            let flat = (p.dimension == Dimension::Two).then(|| p.up.horizontal().1);
            let near = block.iter().any(|o| {
                let n = k + *o;
                water.contains(&n) && {
                    let c = mapping.centre(n);
                    let d2: f32 = (0..3)
                        .filter(|&a| Some(a) != flat)
                        .map(|a| {
                            ((b.position[a] - c[a]).abs() - 0.5 * p.cell_size)
                                .max(0.0)
                                .powi(2)
                        })
                        .sum();
                    d2 <= reach * reach
                }
            });
            if !near {
                return Err(format!(
                    "bubble {} at {} has no water within {reach} m",
                    b.id, b.position
                ));
            }
        }
        // The default model's test by particles, on the bubbles that met
        // this step's cull (not those born after it): a water particle
        // within the radius plus a spacing, unless in bulk water or in a
        // water voxel of a pocket's wall.
        let wall = water.contains(&k) && block.iter().any(|o| is_enclosed(k + *o));
        if i < new_from && !wall && !wet.holds(&mapping, k, b.position, b.radius) {
            return Err(format!(
                "bubble {} at {} (radius {}) has no water particle within its radius plus {} m",
                b.id, b.position, b.radius, wet.spacing
            ));
        }
        if !water.contains(&k) {
            let dry = block.len() as u32 - count_solid(p, &water, k, &block);
            if dry >= p.isolated_dry_min {
                return Err(format!("bubble {} isolated: {dry} dry voxels around", b.id));
            }
        }
        if p.dimension == Dimension::Two {
            let a = p.up.horizontal().1;
            if b.position[a] != p.grid_origin[a] || b.velocity[a] != 0.0 {
                return Err(format!("2D bubble {} left the plane", b.id));
            }
        }
    }
    Ok(())
}

/// The voxels that particles' spheres cover ([`Params::particle_radius`],
/// at most half a voxel): each binned particle's voxel and its neighbours
/// whose box lies within the radius of the particle snapped to the centre
/// of its `1/32` of a voxel on each axis (the engine's sub-voxel lattice).
#[must_use]
pub fn covered_cells(p: &Params, positions: &[Vec3], velocities: &[Vec3]) -> HashSet<IVec3> {
    let mapping = CellMapping::new(p);
    // In voxels, as the engine's table: the radius rounded to f32 first.
    let r = f64::from((p.particle_radius / p.cell_size).min(0.5));
    let flat = (p.dimension == Dimension::Two).then(|| p.up.horizontal().1);
    let origin = [p.grid_origin.x, p.grid_origin.y, p.grid_origin.z].map(f64::from);
    let inv = 1.0 / f64::from(p.cell_size);
    let (block, _) = shapes(p);
    let inv_q = 1.0 / velocity_quantum(p.cell_size);
    let mut out = HashSet::new();
    for (x, v) in positions.iter().zip(velocities) {
        // The particles the grid bins (as `water_cells`).
        if !v.is_finite() || quantize_velocity(*v, inv_q).is_none() {
            continue;
        }
        let Some(k) = mapping.cell_of(*x) else {
            continue;
        };
        out.insert(k);
        if r <= 0.0 {
            continue;
        }
        // The snapped position's fractions across voxel `k`.
        let f: [f64; 3] = std::array::from_fn(|a| {
            let t = (f64::from(x[a]) - origin[a]) * inv;
            ((t * 32.0).floor() - 32.0 * f64::from(k[a]) + 0.5) / 32.0
        });
        for o in &block {
            let d2: f64 = (0..3)
                .filter(|&a| Some(a) != flat)
                .map(|a| match o[a] {
                    -1 => f[a] * f[a],
                    1 => (1.0 - f[a]) * (1.0 - f[a]),
                    _ => 0.0,
                })
                .sum();
            if d2 < r * r {
                out.insert(k + *o);
            }
        }
    }
    out
}

/// Voxels in the key box of `keys` grown by `grow` on every axis (0 for
/// none), saturating.
fn key_box_volume(keys: &HashSet<IVec3>, grow: i32) -> usize {
    let Some((lo, hi)) = key_box(keys) else {
        return 0;
    };
    (0..3).fold(1usize, |v, a| {
        let d = (i64::from(hi[a]) - i64::from(lo[a]) + 1 + 2 * i64::from(grow)) as usize;
        v.saturating_mul(d)
    })
}

/// The smallest and largest key on each axis, or `None` for no keys.
fn key_box(keys: &HashSet<IVec3>) -> Option<(IVec3, IVec3)> {
    let first = *keys.iter().next()?;
    Some(
        keys.iter()
            .fold((first, first), |(lo, hi), k| (lo.min(*k), hi.max(*k))),
    )
}

/// The dry voxels that no path through the faces of dry voxels joins to
/// the open air: a flood from the faces of the covered voxels' key box
/// grown by two. Voxels whose centre lies beyond the container's floor or
/// walls are wall; those above its top are air.
#[must_use]
pub fn enclosed_cells(p: &Params, covered: &HashSet<IVec3>) -> HashSet<IVec3> {
    let mapping = CellMapping::new(p);
    let flat = (p.dimension == Dimension::Two).then(|| p.up.horizontal().1);
    let up = p.up.index();
    let Some((mut lo, mut hi)) = key_box(covered) else {
        return HashSet::new();
    };
    for a in 0..3 {
        if Some(a) != flat {
            lo[a] -= 2;
            hi[a] += 2;
        }
    }
    // Wall: beyond the keys from `cell_of(min + h/2)` to `cell_of(max -
    // h/2)` (the voxels whose centre is inside, ties as f32 rounds them) on
    // the sides and below; above the top, sky.
    let half = Vec3::splat(0.5 * p.cell_size);
    let range = p.bounds.map(|b| {
        (
            mapping
                .cell_of(b.min + half)
                .unwrap_or(IVec3::splat(i32::MIN / 2)),
            mapping
                .cell_of(b.max - half)
                .unwrap_or(IVec3::splat(i32::MAX / 2)),
        )
    });
    // The test stays within the container grown by one voxel: a layer of
    // wall beside and below it, a layer of sky above it (any path through
    // the sky comes down through that layer, whose dry voxels are open).
    // It always reaches down to the wall below, so that no face of the box
    // under the water seeds the flood.
    if let Some((wlo, whi)) = range {
        for a in 0..3 {
            if Some(a) == flat {
                continue;
            }
            // Down to the floor's layer: air below water that spans the
            // container is enclosed, so no face under the water seeds.
            lo[a] = if a == up {
                wlo[a] - 1
            } else {
                lo[a].max(wlo[a] - 1)
            };
            hi[a] = hi[a].min(whi[a] + 1);
            hi[a] = hi[a].max(lo[a]);
        }
    }
    let wall = |k: IVec3| -> bool {
        let Some((wlo, whi)) = range else {
            return false;
        };
        if k[up] > whi[up] {
            return false;
        }
        let outside = (0..3).any(|a| Some(a) != flat && (k[a] < wlo[a] || k[a] > whi[a]));
        outside || !centre_in_cylinder(p, mapping.centre(k))
    };
    // A dense array over the box (the test runs on boxes of millions of
    // voxels, where hash sets took seconds): 0 dry and unknown, then water,
    // wall and open air.
    const DRY: u8 = 0;
    const WATER: u8 = 1;
    const WALL: u8 = 2;
    const OPEN: u8 = 3;
    let dim: [usize; 3] = std::array::from_fn(|a| (hi[a] - lo[a] + 1) as usize);
    let index = |k: IVec3| -> usize {
        (k.x - lo.x) as usize + dim[0] * ((k.y - lo.y) as usize + dim[1] * (k.z - lo.z) as usize)
    };
    let key = |i: usize| -> IVec3 {
        let (x, y, z) = (i % dim[0], (i / dim[0]) % dim[1], i / (dim[0] * dim[1]));
        lo + IVec3::new(x as i32, y as i32, z as i32)
    };
    let mut state = vec![DRY; dim[0] * dim[1] * dim[2]];
    for (i, st) in state.iter_mut().enumerate() {
        if wall(key(i)) {
            *st = WALL;
        }
    }
    for k in covered {
        if (0..3).all(|a| k[a] >= lo[a] && k[a] <= hi[a]) {
            state[index(*k)] = WATER;
        }
    }
    let mut stack = Vec::new();
    for (i, st) in state.iter_mut().enumerate() {
        let k = key(i);
        let face = (0..3).any(|a| Some(a) != flat && (k[a] == lo[a] || k[a] == hi[a]));
        if face && *st == DRY {
            *st = OPEN;
            stack.push(k);
        }
    }
    while let Some(k) = stack.pop() {
        for a in 0..3 {
            if Some(a) == flat {
                continue;
            }
            for s in [-1, 1] {
                let mut n = k;
                n[a] += s;
                if n[a] < lo[a] || n[a] > hi[a] {
                    continue;
                }
                let j = index(n);
                if state[j] == DRY {
                    state[j] = OPEN;
                    stack.push(n);
                }
            }
        }
    }
    let enclosed: HashSet<IVec3> = (0..state.len())
        .filter(|&i| state[i] == DRY)
        .map(key)
        .collect();
    enclosed
}
