//! The bubble store: struct-of-arrays columns with a `Vec`-like API and
//! swap-remove deletion that reports which element moved.

mod views;

use alloc::vec::Vec;

use crate::math::{IVec3, Vec3};
pub(crate) use views::{FateView, MotionView, SeparationView, VelocityView};

/// Declares [`Bubble`] and [`Bubbles`] from one list of fields: each field
/// is a member of the value and a column of the store, and every method
/// that touches all columns (capacity, push, get, swap-remove, swap,
/// truncate, the length check) is generated from the list, so a new field
/// is one line.
macro_rules! columns {
    ($( $(#[$doc:meta])* $field:ident : $ty:ty ),+ $(,)?) => {
        /// One bubble, as a plain value (the store keeps its fields in
        /// columns).
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Bubble {
            $( $(#[$doc])* pub $field: $ty, )+
        }

        /// Bubbles in struct-of-arrays layout: one column per field of
        /// [`Bubble`], all of one length.
        #[derive(Clone, Debug, Default, PartialEq)]
        pub struct Bubbles {
            $( $field: Vec<$ty>, )+
        }

        impl Bubbles {
            /// An empty store with room for `n` bubbles.
            #[must_use]
            pub fn with_capacity(n: usize) -> Self {
                Self { $( $field: Vec::with_capacity(n), )+ }
            }

            /// Number of bubbles the columns hold without reallocating.
            #[must_use]
            pub fn capacity(&self) -> usize {
                usize::MAX $( .min(self.$field.capacity()) )+
            }

            /// Reserves room for `additional` more bubbles.
            pub fn reserve(&mut self, additional: usize) {
                $( self.$field.reserve(additional); )+
            }

            /// Appends a bubble.
            pub fn push(&mut self, b: Bubble) {
                $( self.$field.push(b.$field); )+
                self.check();
            }

            /// Shortens the store to `len` bubbles.
            pub fn truncate(&mut self, len: usize) {
                $( self.$field.truncate(len); )+
                self.check();
            }

            /// Every column has the store's length (checked in debug
            /// builds).
            #[inline]
            fn check(&self) {
                let n = self.position.len();
                debug_assert!(
                    true $( && self.$field.len() == n )+,
                    "bubble columns differ in length"
                );
            }

            /// Bubble `i` as a value (`i` in range).
            #[inline]
            fn row(&self, i: usize) -> Bubble {
                Bubble { $( $field: self.$field[i], )+ }
            }

            /// Overwrites bubble `i` (`i` in range).
            #[inline]
            fn set_row(&mut self, i: usize, b: Bubble) {
                $( self.$field[i] = b.$field; )+
            }

            /// Removes bubble `i` from every column by swap-remove.
            fn swap_remove_row(&mut self, i: usize) {
                $( self.$field.swap_remove(i); )+
            }

            /// Swaps bubbles `i` and `j`, every column.
            fn swap_rows(&mut self, i: usize, j: usize) {
                $( self.$field.swap(i, j); )+
            }
        }
    };
}

columns! {
    /// Centre (m).
    position: Vec3,
    /// Velocity (m/s) used for the next step; also what renderers need for
    /// motion blur.
    velocity: Vec3,
    /// Radius (m).
    radius: f32,
    /// Time since emission (s).
    age: f32,
    /// Unique id, never reused within a simulation.
    id: u64,
    /// A foam point riding the surface (with `Params::foam`), not a bubble.
    foam: bool,
}

impl Bubbles {
    /// An empty store.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of bubbles.
    #[inline]
    #[must_use]
    pub fn len(&self) -> usize {
        self.check();
        self.position.len()
    }

    /// True when there are no bubbles.
    #[inline]
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The bubble at `index`, if any.
    #[must_use]
    pub fn get(&self, index: usize) -> Option<Bubble> {
        (index < self.len()).then(|| self.row(index))
    }

    /// Removes the bubble at `index` by moving the last bubble into its place.
    /// Returns the old index of the bubble that moved (`None` when `index`
    /// was the last one), so anything indexing the store can be patched.
    ///
    /// # Panics
    /// When `index >= len()`, like [`Vec::swap_remove`].
    pub fn swap_remove(&mut self, index: usize) -> Option<usize> {
        let last = self.len() - 1;
        assert!(index <= last, "swap_remove index {index} out of range");
        self.swap_remove_row(index);
        self.check();
        (index != last).then_some(last)
    }

    /// Overwrites bubble `index` (no-op when out of range).
    pub(crate) fn set(&mut self, index: usize, b: Bubble) {
        if index < self.len() {
            self.set_row(index, b);
        }
    }

    /// Reorders the store so that the bubble at `i` moves to `dest[i]`, in
    /// place, by swaps (each puts one bubble in its final place). `dest`
    /// must be a permutation of `0..len()`; it is used as scratch and left
    /// as the identity. If it is not a permutation, `false` is returned and
    /// the store holds the same bubbles in some order.
    pub fn permute_to(&mut self, dest: &mut [u32]) -> bool {
        let n = self.len();
        if dest.len() != n || u32::try_from(n).is_err() {
            return false;
        }
        // A permutation needs fewer than n swaps; more means it is not one.
        let mut budget = n;
        for i in 0..n {
            loop {
                let j = dest[i] as usize;
                if j == i {
                    break;
                }
                if j >= n || dest[j] as usize == j || budget == 0 {
                    return false;
                }
                budget -= 1;
                self.swap_rows(i, j);
                dest.swap(i, j);
            }
        }
        true
    }

    /// Puts the bubble at `src[k]` at place `k`, for every `k`; leaves
    /// `src` as the identity. Returns false (the store then in some
    /// order) when `src` is not a permutation of `0..len`.
    pub fn permute_from(&mut self, src: &mut [u32]) -> bool {
        let n = self.len();
        if src.len() != n || u32::try_from(n).is_err() {
            return false;
        }
        for start in 0..n {
            if src[start] as usize == start {
                continue;
            }
            // Each cycle once: the place `j` takes the bubble at `src[j]`.
            let mut j = start;
            loop {
                let k = src[j] as usize;
                if k >= n || (k != start && src[k] as usize == k) {
                    return false;
                }
                src[j] = j as u32;
                if k == start {
                    break;
                }
                self.swap_rows(j, k);
                j = k;
            }
        }
        true
    }

    /// [`Bubbles::permute_to`] (`to`: the bubble at `i` moves to `map[i]`)
    /// or [`Bubbles::permute_from`] (place `k` takes the bubble at
    /// `map[k]`), a column at a time through `spare` (12 B a bubble, kept by
    /// the caller): each column's words go to their places in `spare`, then
    /// back into the column in order. The same store as the swaps, with no
    /// chain of dependent loads: the swaps follow each cycle of the
    /// permutation one bubble after the other, every step a cache miss in
    /// each column once the store is out of cache, while here every load
    /// and store is independent and the reads or the writes are in
    /// sequence. `map` is left as it is. False, with the store unchanged,
    /// when `map` is not a permutation of `0..len()`.
    pub(crate) fn permute_with(&mut self, map: &[u32], to: bool, spare: &mut Vec<IVec3>) -> bool {
        let n = self.len();
        if map.len() != n || u32::try_from(n).is_err() {
            return false;
        }
        spare.clear();
        // Exactly what a store of this size needs, as the sorts' buffers.
        spare.reserve(n);
        spare.resize(n, IVec3::ZERO);
        // A permutation marks each place once: n marks, none on a marked
        // one. Moving to places, the ids' words carry the mark (in `z`).
        let id_words = |id: u64| IVec3::new(id as u32 as i32, (id >> 32) as u32 as i32, 1);
        for (i, &m) in map.iter().enumerate() {
            match spare.get_mut(m as usize) {
                Some(w) if w.z == 0 => *w = if to { id_words(self.id[i]) } else { IVec3::Z },
                _ => return false,
            }
        }
        let id = &mut self.id;
        if !to {
            place(map, to, spare, |i| id_words(id[i]));
        }
        for (v, &w) in id.iter_mut().zip(spare.iter()) {
            *v = u64::from(w.x as u32) | (u64::from(w.y as u32) << 32);
        }
        for column in [&mut self.position, &mut self.velocity] {
            place(map, to, spare, |i| words_of(column[i]));
            for (v, &w) in column.iter_mut().zip(spare.iter()) {
                *v = vec_of(w);
            }
        }
        let (radius, age, foam) = (&mut self.radius, &mut self.age, &mut self.foam);
        place(map, to, spare, |i| {
            IVec3::new(
                radius[i].to_bits() as i32,
                age[i].to_bits() as i32,
                i32::from(foam[i]),
            )
        });
        for (((r, a), f), &w) in radius
            .iter_mut()
            .zip(age.iter_mut())
            .zip(foam.iter_mut())
            .zip(spare.iter())
        {
            *r = f32::from_bits(w.x as u32);
            *a = f32::from_bits(w.y as u32);
            *f = w.z != 0;
        }
        true
    }

    /// Keeps the bubbles for which `keep` returns true. Order of the kept
    /// bubbles is preserved.
    pub fn retain(&mut self, mut keep: impl FnMut(&Bubble) -> bool) {
        let mut write = 0;
        for read in 0..self.len() {
            let b = self.row(read);
            if keep(&b) {
                self.set_row(write, b);
                write += 1;
            }
        }
        self.truncate(write);
    }

    /// Keeps the bubbles whose entry of `keep` (one a bubble, in store
    /// order) is true, in their order.
    pub(crate) fn retain_marked(&mut self, keep: &[bool]) {
        let mut i = 0;
        self.retain(|_| {
            let k = keep[i];
            i += 1;
            k
        });
    }

    /// Removes every bubble, keeping the storage.
    pub fn clear(&mut self) {
        self.truncate(0);
    }

    /// Iterates over the bubbles as values, in store order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = Bubble> + '_ {
        (0..self.len()).map(|i| self.row(i))
    }

    /// Centres (m).
    #[must_use]
    pub fn positions(&self) -> &[Vec3] {
        &self.position
    }

    /// Velocities (m/s).
    #[must_use]
    pub fn velocities(&self) -> &[Vec3] {
        &self.velocity
    }

    /// Radii (m).
    #[must_use]
    pub fn radii(&self) -> &[f32] {
        &self.radius
    }

    /// Ages (s).
    #[must_use]
    pub fn ages(&self) -> &[f32] {
        &self.age
    }

    /// Ids.
    #[must_use]
    pub fn ids(&self) -> &[u64] {
        &self.id
    }

    /// Which are foam points rather than bubbles.
    #[must_use]
    pub fn foams(&self) -> &[bool] {
        &self.foam
    }

    /// Turns bubble `index` into a foam point of age 0.
    pub(crate) fn make_foam(&mut self, index: usize) {
        self.foam[index] = true;
        self.age[index] = 0.0;
    }

    /// The columns the engine moves: positions, velocities and ages. Radii
    /// and ids are not handed out mutably.
    pub(crate) fn motion_mut(&mut self) -> MotionView<'_> {
        MotionView {
            position: &mut self.position,
            velocity: &mut self.velocity,
            age: &mut self.age,
            radius: &self.radius,
        }
    }

    /// Mutable velocities with read-only positions, radii and ids.
    pub(crate) fn separation_mut(&mut self) -> SeparationView<'_> {
        SeparationView {
            position: &self.position,
            velocity: &mut self.velocity,
            radius: &self.radius,
            id: &self.id,
        }
    }

    /// Mutable velocities with read-only positions, radii and foam flags.
    pub(crate) fn velocities_mut(&mut self) -> VelocityView<'_> {
        VelocityView {
            position: &self.position,
            velocity: &mut self.velocity,
            radius: &self.radius,
            foam: &self.foam,
        }
    }

    /// The columns the cull's fates read.
    pub(crate) fn fates_view(&self) -> FateView<'_> {
        FateView {
            position: &self.position,
            radius: &self.radius,
            id: &self.id,
            foam: &self.foam,
            age: &self.age,
        }
    }
}

impl FromIterator<Bubble> for Bubbles {
    fn from_iter<T: IntoIterator<Item = Bubble>>(iter: T) -> Self {
        let mut s = Bubbles::new();
        for b in iter {
            s.push(b);
        }
        s
    }
}

/// Puts `pack(i)` for each bubble `i` at its place in `spare`: at `map[i]`
/// (`to`), or at each `k` with `map[k] == i` (for [`Bubbles::permute_with`]).
#[inline]
fn place(map: &[u32], to: bool, spare: &mut [IVec3], pack: impl Fn(usize) -> IVec3) {
    if to {
        for (i, &d) in map.iter().enumerate() {
            spare[d as usize] = pack(i);
        }
    } else {
        for (w, &s) in spare.iter_mut().zip(map) {
            *w = pack(s as usize);
        }
    }
}

/// A vector's bits as words (for [`Bubbles::permute_with`]).
#[inline]
fn words_of(v: Vec3) -> IVec3 {
    IVec3::new(
        v.x.to_bits() as i32,
        v.y.to_bits() as i32,
        v.z.to_bits() as i32,
    )
}

/// The vector of [`words_of`]'s words, bit for bit.
#[inline]
fn vec_of(w: IVec3) -> Vec3 {
    Vec3::new(
        f32::from_bits(w.x as u32),
        f32::from_bits(w.y as u32),
        f32::from_bits(w.z as u32),
    )
}

#[cfg(test)]
mod tests;
