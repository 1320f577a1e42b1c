//! Measuring the particle spacing of a water cloud, to derive parameters
//! when the user gives none.

use alloc::vec::Vec;

use crate::grid::FixedHashMap;
use crate::math::{IVec3, Vec3, floor_f64, sqrt_f32};

/// Largest number of particles whose nearest neighbour is measured.
const SAMPLES: usize = 4096;

/// From this many particles on, the farthest 1% on each side of each axis
/// are left out of the measurement.
const ROBUST_MIN: usize = 200;

/// A number a cell, by key: a table over the box of keys from zero to
/// `dims - 1` when it holds at most [`CELLS_PER_POINT`] slots a particle
/// (the search grids' boxes do, unless the particles are far apart: two
/// pools, a sheet thinner than a cell), else a hash map. A key outside the
/// box has no cell: no particle is there.
enum Cells {
    Table { dims: [i64; 3], slots: Vec<u32> },
    Map(FixedHashMap<IVec3, u32>),
}

/// Most table slots a particle [`Cells`] takes before it uses a map.
const CELLS_PER_POINT: i64 = 4;

/// Table slots any cloud may take beyond [`CELLS_PER_POINT`] a particle.
const SLACK_CELLS: i64 = 4096;

impl Cells {
    /// No cell in the table.
    const NONE: u32 = u32::MAX;

    fn new(dims: [i64; 3], points: usize, seed: u64) -> Self {
        let volume = dims[0].saturating_mul(dims[1]).saturating_mul(dims[2]);
        if volume <= (points as i64).saturating_mul(CELLS_PER_POINT) + SLACK_CELLS {
            return Self::Table {
                dims,
                slots: alloc::vec![Self::NONE; volume as usize],
            };
        }
        Self::Map(FixedHashMap::with_hasher(
            foldhash::fast::FixedState::with_seed(seed),
        ))
    }

    /// The table slot of `k`, if it is in the box.
    #[inline]
    fn slot(dims: &[i64; 3], k: IVec3) -> Option<usize> {
        let (x, y, z) = (i64::from(k.x), i64::from(k.y), i64::from(k.z));
        let inside =
            (0..dims[0]).contains(&x) && (0..dims[1]).contains(&y) && (0..dims[2]).contains(&z);
        inside.then(|| (x + dims[0] * (y + dims[1] * z)) as usize)
    }

    #[inline]
    fn get(&self, k: IVec3) -> Option<u32> {
        match self {
            Self::Table { dims, slots } => Self::slot(dims, k)
                .map(|s| slots[s])
                .filter(|&c| c != Self::NONE),
            Self::Map(m) => m.get(&k).copied(),
        }
    }

    /// `k`'s number, given `next` if it has none yet (and is in the box).
    #[inline]
    fn number(&mut self, k: IVec3, next: u32) -> Option<u32> {
        match self {
            Self::Table { dims, slots } => {
                let slot = &mut slots[Self::slot(dims, k)?];
                if *slot == Self::NONE {
                    *slot = next;
                }
                Some(*slot)
            }
            Self::Map(m) => Some(*m.entry(k).or_insert(next)),
        }
    }
}

/// Each axis's keys from zero to the one of `hi` (`key` is monotonic).
fn key_dims(hi_key: IVec3) -> [i64; 3] {
    [
        i64::from(hi_key.x) + 1,
        i64::from(hi_key.y) + 1,
        i64::from(hi_key.z) + 1,
    ]
}

/// The box holding the particles, all but the farthest 1% on each side of
/// each axis from [`ROBUST_MIN`] particles on.
fn robust_box(points: &[Vec3]) -> (Vec3, Vec3) {
    let n = points.len();
    if n < ROBUST_MIN {
        let (mut lo, mut hi) = (points[0], points[0]);
        for p in points {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        return (lo, hi);
    }
    let cut = n / 100;
    let (mut lo, mut hi) = (Vec3::ZERO, Vec3::ZERO);
    // The values as integers in `f32::total_cmp`'s order (its own
    // transform, which is its own inverse), so the selection compares
    // integers.
    let order = |bits: i32| bits ^ (((bits >> 31) as u32) >> 1) as i32;
    let mut axis_values: Vec<i32> = Vec::with_capacity(n);
    for a in 0..3 {
        axis_values.clear();
        axis_values.extend(points.iter().map(|p| order(p[a].to_bits() as i32)));
        let (_, low, rest) = axis_values.select_nth_unstable(cut);
        lo[a] = f32::from_bits(order(*low) as u32);
        let k = n - 1 - cut - (cut + 1);
        let (_, high, _) = rest.select_nth_unstable(k);
        hi[a] = f32::from_bits(order(*high) as u32);
    }
    (lo, hi)
}

/// The particle spacing (m): the cube root of the volume per particle in the
/// water's interior (the square root of the area per particle for a flat
/// cloud), or, where the water has no interior (a thin sheet, spray), the
/// median nearest-neighbour distance over up to 4096 evenly spaced
/// particles. `None` when fewer than two finite particles are given or no
/// sampled particle has a neighbour. For a lattice both are its spacing; in
/// a disordered fluid (SPH, FLIP) the nearest neighbour is up to a third
/// nearer, and the volume per particle is the one that sizes the voxels. From 200 particles on, the farthest
/// 1% on each side of each axis are left out, so stray particles do not
/// change the result (nor slow it down).
///
/// Neighbours are searched in a grid whose cell is the spacing a uniform
/// fill of the bounding box would have, so a dense pool is measured exactly
/// and a thin sheet (whose box is mostly empty) is not underestimated.
#[must_use]
pub fn estimate_spacing(positions: &[Vec3]) -> Option<f32> {
    let (finite, lo, hi) = robust_points(positions)?;
    let (cell, flat) = search_cell(lo, hi, finite.len())?;
    let nn = median_nearest(&finite, lo, hi, cell)?;
    // The volume per particle in the water's interior is the spacing's
    // definition; the nearest neighbour is nearer in a disordered fluid
    // (SPH, FLIP) than in the lattice it started from, so it is only the
    // fallback for water with no interior (a sheet, spray).
    Some(interior_spacing(&finite, (lo, hi), nn, &flat).unwrap_or(nn))
}

/// The finite particles within the box of all but the farthest 1% a side on
/// each axis (from [`ROBUST_MIN`] particles on), and that box; `None` when
/// fewer than two are left.
fn robust_points(positions: &[Vec3]) -> Option<(Vec<Vec3>, Vec3, Vec3)> {
    let finite: Vec<Vec3> = positions
        .iter()
        .copied()
        .filter(|p| p.is_finite())
        .collect();
    if finite.len() < 2 {
        return None;
    }
    // The box of all but the farthest 1% a side on each axis: a few stray
    // particles far away (common in SPH caches) neither inflate the search
    // grid's cell (which would put every particle in one cell) nor count.
    let (lo, hi) = robust_box(&finite);
    let finite: Vec<Vec3> = if finite.len() >= ROBUST_MIN {
        finite
            .into_iter()
            .filter(|p| p.cmpge(lo).all() && p.cmple(hi).all())
            .collect()
    } else {
        finite
    };
    if finite.len() < 2 {
        return None;
    }
    Some((finite, lo, hi))
}

/// The search grid's cell (m) for `n` particles in the box `lo..hi`: the
/// spacing a uniform fill of it would have, a flat extent (a 2D cloud)
/// taken as one layer; and which axes are flat. `None` when every axis is.
fn search_cell(lo: Vec3, hi: Vec3, n: usize) -> Option<(f64, [bool; 3])> {
    let ext = (hi - lo).max(Vec3::splat(1e-12));
    // Treat flat extents (a 2D cloud) as one layer thick.
    let n = n as f64;
    let mut volume = 1.0f64;
    let mut dims = 0;
    let mut flat = [true; 3];
    for a in 0..3 {
        if f64::from(ext[a]) > 1e-9 * f64::from(ext.max_element()) {
            volume *= f64::from(ext[a]);
            dims += 1;
            flat[a] = false;
        }
    }
    if dims == 0 {
        return None;
    }
    let cell = crate::math::pow_f64(volume / n, 1.0 / f64::from(dims)).max(1e-9);
    Some((cell, flat))
}

/// The median nearest-neighbour distance over up to [`SAMPLES`] evenly
/// spaced particles of `finite` (all in the box `lo..=hi`), searched in a
/// grid of `cell`; `None` when no sampled particle has a neighbour.
fn median_nearest(finite: &[Vec3], lo: Vec3, hi: Vec3, cell: f64) -> Option<f32> {
    let inv = 1.0 / cell;
    let key = |p: Vec3| {
        IVec3::new(
            floor_f64(f64::from(p.x - lo.x) * inv) as i32,
            floor_f64(f64::from(p.y - lo.y) * inv) as i32,
            floor_f64(f64::from(p.z - lo.z) * inv) as i32,
        )
    };
    // Only the cells around the sampled particles are searched: only their
    // particles are listed (a cache of millions of particles lists a few
    // hundred thousand), each cell's in index order. The cells are numbered
    // as first met; a cell's particles are a range of `members`, counted
    // first, then filled (not a vector a cell).
    let stride = finite.len().div_ceil(SAMPLES).max(1);
    // Every particle is in the robust box, so its keys run from zero to
    // those of `hi`.
    let mut numbers = Cells::new(key_dims(key(hi)), finite.len(), 7);
    let mut count = 0u32;
    for i in (0..finite.len()).step_by(stride) {
        let k = key(finite[i]);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if numbers.number(k + IVec3::new(dx, dy, dz), count) == Some(count) {
                        count += 1;
                    }
                }
            }
        }
    }
    // Each particle's cell, `NONE` outside the searched ones.
    const NONE: u32 = u32::MAX;
    let cell: Vec<u32> = finite
        .iter()
        .map(|p| numbers.get(key(*p)).unwrap_or(NONE))
        .collect();
    let mut starts = alloc::vec![0u32; count as usize + 1];
    for &c in cell.iter().filter(|&&c| c != NONE) {
        starts[c as usize + 1] += 1;
    }
    for c in 1..starts.len() {
        starts[c] += starts[c - 1];
    }
    let mut members = alloc::vec![0u32; starts[count as usize] as usize];
    let mut fill = starts.clone();
    for (i, &c) in cell.iter().enumerate().filter(|(_, c)| **c != NONE) {
        members[fill[c as usize] as usize] = i as u32;
        fill[c as usize] += 1;
    }
    let mut nearest: Vec<f32> = Vec::with_capacity(SAMPLES);
    for i in (0..finite.len()).step_by(stride) {
        let p = finite[i];
        let k = key(p);
        let mut best = f32::INFINITY;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(c) = numbers.get(k + IVec3::new(dx, dy, dz)) {
                        let list =
                            &members[starts[c as usize] as usize..starts[c as usize + 1] as usize];
                        for &j in list {
                            if j as usize != i {
                                let d = (finite[j as usize] - p).length_squared();
                                if d > 0.0 && d < best {
                                    best = d;
                                }
                            }
                        }
                    }
                }
            }
        }
        if best.is_finite() {
            nearest.push(sqrt_f32(best));
        }
    }
    if nearest.is_empty() {
        return None;
    }
    nearest.sort_unstable_by(f32::total_cmp);
    Some(nearest[nearest.len() / 2])
}

/// The spacing from the number of particles per interior cell: cells of
/// three nearest-neighbour distances, those whose whole 3x3x3 block (3x3
/// on a flat cloud) holds particles, and the cube (square) root of their
/// volume per particle. `None` when fewer than 8 cells are interior.
fn interior_spacing(
    points: &[Vec3],
    (lo, hi): (Vec3, Vec3),
    nn: f32,
    flat: &[bool; 3],
) -> Option<f32> {
    let cell = 3.0 * f64::from(nn);
    let inv = 1.0 / cell;
    let key = |p: Vec3| {
        let mut k = IVec3::ZERO;
        for a in 0..3 {
            if !flat[a] {
                k[a] = floor_f64(f64::from(p[a] - lo[a]) * inv) as i32;
            }
        }
        k
    };
    // Each cell's particles, numbered as first met.
    let mut numbers = Cells::new(key_dims(key(hi)), points.len(), 11);
    let mut counts: Vec<u32> = Vec::new();
    let mut keys: Vec<IVec3> = Vec::new();
    for p in points {
        let k = key(*p);
        let c = numbers.number(k, counts.len() as u32)? as usize;
        if c == counts.len() {
            counts.push(0);
            keys.push(k);
        }
        counts[c] += 1;
    }
    let dims = flat.iter().filter(|f| !**f).count() as i32;
    // Integer sums: the same whatever the order of the cells.
    let (mut cells, mut particles) = (0u64, 0u64);
    for (k, &n) in keys.iter().zip(&counts) {
        let mut interior = true;
        'block: for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let o = IVec3::new(dx, dy, dz);
                    if (0..3).any(|a| flat[a] && o[a] != 0) {
                        continue;
                    }
                    if numbers.get(*k + o).is_none() {
                        interior = false;
                        break 'block;
                    }
                }
            }
        }
        if interior {
            cells += 1;
            particles += u64::from(n);
        }
    }
    if cells < 8 {
        return None;
    }
    let per_particle =
        crate::math::pow_f64(cell, f64::from(dims)) * cells as f64 / particles as f64;
    Some(crate::math::pow_f64(per_particle, 1.0 / f64::from(dims)) as f32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lattice_spacing_is_measured() {
        let mut p = Vec::new();
        for i in 0..20 {
            for j in 0..10 {
                for k in 0..15 {
                    p.push(Vec3::new(i as f32, j as f32, k as f32) * 0.04 + 3.0);
                }
            }
        }
        let s = estimate_spacing(&p).unwrap();
        assert!((s - 0.04).abs() < 1e-4, "{s}");
        // A flat (2D) layer.
        let flat: Vec<Vec3> = p.iter().filter(|q| q.z == p[0].z).copied().collect();
        assert!((estimate_spacing(&flat).unwrap() - 0.04).abs() < 1e-4);
        assert_eq!(estimate_spacing(&[Vec3::ZERO]), None);
        assert_eq!(estimate_spacing(&[Vec3::NAN, Vec3::ONE]), None);
    }

    #[test]
    fn the_cell_table_and_the_map_number_cells_alike() {
        // The same keys numbered in a table and in a map (a box too large
        // for a table): the same numbers, and keys outside the table's box
        // have none.
        let dims = [7, 5, 3];
        let mut table = Cells::new(dims, 100, 1);
        let mut map = Cells::new([1 << 20, 1 << 20, 1 << 20], 100, 1);
        assert!(matches!(table, Cells::Table { .. }) && matches!(map, Cells::Map(_)));
        let mut next = crate::math::test_units(3);
        let mut count = 0;
        for _ in 0..400 {
            let k = IVec3::new(
                (next() * 7.0) as i32,
                (next() * 5.0) as i32,
                (next() * 3.0) as i32,
            );
            let (a, b) = (table.number(k, count), map.number(k, count));
            assert_eq!(a, b, "{k}");
            if a == Some(count) {
                count += 1;
            }
            assert_eq!(table.get(k), map.get(k));
        }
        assert!(count > 50 && count <= 105, "{count}");
        for k in [
            IVec3::new(-1, 0, 0),
            IVec3::new(7, 0, 0),
            IVec3::new(0, 5, 2),
        ] {
            assert_eq!(table.get(k), None);
            assert_eq!(table.number(k, 999), None);
        }
    }

    #[test]
    fn a_thin_sheet_is_not_overestimated() {
        // Two layers 0.01 apart, spread over a 1 m square: the box is mostly empty.
        let mut p = Vec::new();
        for i in 0..100 {
            for k in 0..100 {
                for j in 0..2 {
                    p.push(Vec3::new(
                        i as f32 * 0.01,
                        j as f32 * 0.01 + i as f32 * 0.005,
                        k as f32 * 0.01,
                    ));
                }
            }
        }
        let s = estimate_spacing(&p).unwrap();
        assert!((s - 0.01).abs() < 2e-3, "{s}");
    }

    #[test]
    fn stray_particles_change_nothing() {
        let mut p = Vec::new();
        for i in 0..40 {
            for j in 0..10 {
                for k in 0..25 {
                    p.push(Vec3::new(i as f32, j as f32, k as f32) * 0.04);
                }
            }
        }
        let clean = estimate_spacing(&p).unwrap();
        // A few particles squirted far away, one at a million metres.
        p.extend([
            Vec3::new(1e6, 0.0, 0.0),
            Vec3::new(0.0, 50.0, 0.0),
            Vec3::splat(-3e4),
        ]);
        assert_eq!(estimate_spacing(&p), Some(clean));
        assert!((clean - 0.04).abs() < 1e-4, "{clean}");
    }

    #[test]
    fn jittered_and_random_samples_give_the_volume_per_particle() {
        // FLIP-like: 8 particles jittered in each cell of 0.04 m, so the
        // volume per particle is (0.02 m)^3; and uniform random points at
        // the same density. The nearest neighbour is far nearer in both.
        let mut state = 0x1234_5678u64;
        let mut unit = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 40) as f32 / (1u64 << 24) as f32
        };
        let mut jittered = Vec::new();
        for i in 0..30 {
            for j in 0..15 {
                for k in 0..20 {
                    let corner = Vec3::new(i as f32, j as f32, k as f32) * 0.04;
                    for _ in 0..8 {
                        jittered.push(corner + Vec3::new(unit(), unit(), unit()) * 0.04);
                    }
                }
            }
        }
        let s = estimate_spacing(&jittered).unwrap();
        assert!((s - 0.02).abs() < 0.001, "jittered: {s}");
        let random: Vec<Vec3> = (0..jittered.len())
            .map(|_| Vec3::new(1.2 * unit(), 0.6 * unit(), 0.8 * unit()))
            .collect();
        let s = estimate_spacing(&random).unwrap();
        assert!((s - 0.02).abs() < 0.001, "random: {s}");
    }
}
