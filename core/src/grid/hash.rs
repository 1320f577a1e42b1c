//! The hash path: voxels in a hash map, for sparse scenes, and the adding of
//! partial grids binned on other threads.

use super::Grid;
use super::key::CellKey;
use super::quantize::{Acc, Skipped, quantize_velocity};
use crate::math::Vec3;

impl Grid {
    /// Adds particles to the voxel counts and sums without clearing or
    /// computing means: the building block of parallel classification (each
    /// thread accumulates a chunk into its own grid, then [`Grid::merge`]
    /// adds the grids and [`Grid::finish`] computes the means). Sums are
    /// integers, so any split gives the same result.
    pub fn accumulate(&mut self, positions: &[Vec3], velocities: &[Vec3]) -> Skipped {
        debug_assert_eq!(positions.len(), velocities.len());
        let mut skipped = Skipped::default();
        let mut last: Option<(CellKey, u32)> = None;
        for (&p, &v) in positions.iter().zip(velocities) {
            if !(p.is_finite() && v.is_finite()) {
                skipped.non_finite += 1;
                continue;
            }
            let (Some(key), Some(q)) = (
                self.mapping.cell_of(p),
                quantize_velocity(v, self.inv_quantum),
            ) else {
                skipped.out_of_range += 1;
                continue;
            };
            // Solvers usually sort particles spatially: consecutive particles
            // often share a voxel, so remember the last one.
            let index = match last {
                Some((k, i)) if k == key => i,
                _ => {
                    let i = self.index_or_insert(key);
                    last = Some((key, i));
                    i
                }
            };
            let acc = &mut self.accs[index as usize];
            acc.water += 1;
            for (s, qa) in acc.sum.iter_mut().zip(q) {
                *s += qa;
            }
            if let Some(table) = &self.reach_table {
                acc.reach |= table.bits(self.mapping.sub_voxel(p));
            }
        }
        skipped
    }

    /// Adds another grid's counts and sums (of the same mapping) into this one.
    pub fn merge(&mut self, other: &Grid) {
        debug_assert_eq!(self.mapping, other.mapping);
        for (key, o) in other.keys.iter().zip(&other.accs) {
            if o.water == 0 {
                continue;
            }
            let i = self.index_or_insert(*key) as usize;
            self.accs[i].add(o);
        }
    }

    /// Computes every voxel's mean velocity after [`Grid::accumulate`] and
    /// [`Grid::merge`].
    pub fn finish(&mut self) {
        self.water_cells = self.accs.len();
        self.build_dense();
        self.compute_means();
    }

    pub(super) fn compute_means(&mut self) {
        let quantum = self.quantum;
        self.cells.clear();
        self.cells.extend(self.accs.iter().map(|a| a.mean(quantum)));
        self.reach.clear();
        self.reach.extend(self.accs.iter().map(|a| a.reach));
    }

    pub(super) fn index_or_insert(&mut self, key: CellKey) -> u32 {
        let next = self.accs.len() as u32;
        let index = *self.map.entry(key).or_insert(next);
        if index == next {
            self.keys.push(key);
            self.accs.push(Acc::default());
        }
        index
    }
}
