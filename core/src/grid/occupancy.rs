//! Which voxels hold a bubble: bits in the dense index, or a sorted list of
//! keys beyond it.

use super::Grid;
use super::dense::{BUBBLE_BIT, NO_CELL};
use super::key::CellKey;
use crate::math::Vec3;

impl Grid {
    /// Records which voxels hold a bubble (replacing what was recorded).
    pub fn set_bubbles(&mut self, positions: &[Vec3]) {
        // Clear the previous bubble bits (a fresh index has none), then set
        // the new ones. Voxels the dense index does not cover go to a sorted
        // list: all of them on the hash path, few or none on the dense one
        // (so it costs no memory per bubble there).
        if self.dense.on && self.bubble_bits {
            for e in &mut self.dense.slots {
                *e &= !BUBBLE_BIT;
            }
        }
        self.bubble_keys.clear();
        for &p in positions {
            let Some(k) = self.mapping.cell_of(p) else {
                continue;
            };
            match self.slot(k) {
                Some(s) => self.dense.slots[s] |= BUBBLE_BIT,
                None => self.bubble_keys.push(k),
            }
        }
        self.bubble_bits = self.dense.on;
        self.bubble_keys.sort_unstable_by_key(|k| (k.x, k.y, k.z));
    }

    /// True when voxel `key` holds a bubble (as of [`Grid::set_bubbles`]).
    #[must_use]
    pub fn has_bubble(&self, key: CellKey) -> bool {
        if let Some(s) = self.slot(key) {
            return self.dense.slots[s] & BUBBLE_BIT != 0;
        }
        self.bubble_keys
            .binary_search_by_key(&(key.x, key.y, key.z), |k| (k.x, k.y, k.z))
            .is_ok()
    }

    /// True when voxel `key` holds water or a bubble (one look-up with the
    /// dense index).
    #[inline]
    #[must_use]
    pub fn is_occupied(&self, key: CellKey) -> bool {
        if self.dense.on {
            return self
                .slot(key)
                .is_some_and(|s| self.dense.slots[s] != NO_CELL);
        }
        self.is_water(key) || self.has_bubble(key)
    }
}
