//! Spare vectors for the readers of a sequence: the memory of a frame that
//! was stepped comes back, and the next frame's cloud is decoded into it,
//! so a run does not map fresh pages in for every frame (a frame of
//! millions of particles would fault hundreds of megabytes in each time).

use aerate_core::Vec3;

use super::{PointCloud, Values};
use crate::water::Water;

/// Most vectors of one kind kept: a frame needs a positions vector and its
/// attributes' (RealFlow has 12 float channels, a CSV from Houdini may have
/// dozens of columns); beyond this many, a frame's extra columns are new
/// vectors. Kept vectors cost nothing until used.
const KEEP: usize = 32;

/// Vectors whose memory a decoder may reuse (their contents are not kept).
#[derive(Debug, Default)]
pub struct Spare {
    points: Vec<Vec<[f32; 3]>>,
    floats: Vec<Vec<f32>>,
    ints: Vec<Vec<i64>>,
    /// The text readers' columns, parsed as f64 before they are stored.
    doubles: Vec<Vec<f64>>,
}

/// An empty vector with room for `n` values: the spare one of the least
/// room that has enough (so a frame's small columns leave its large
/// vectors to what needs them), else a new one.
fn take<T>(spares: &mut Vec<Vec<T>>, n: usize) -> Vec<T> {
    let best = (0..spares.len())
        .filter(|&k| spares[k].capacity() >= n)
        .min_by_key(|&k| spares[k].capacity());
    match best {
        Some(k) => {
            let mut v = spares.swap_remove(k);
            v.clear();
            v
        }
        None => Vec::with_capacity(n),
    }
}

/// Keeps `v` (emptied) unless it holds no memory or enough are kept; then
/// the one of least room goes.
fn keep<T>(spares: &mut Vec<Vec<T>>, mut v: Vec<T>) {
    if v.capacity() == 0 {
        return;
    }
    v.clear();
    if spares.len() < KEEP {
        spares.push(v);
        return;
    }
    if let Some(k) = (0..spares.len()).min_by_key(|&k| spares[k].capacity())
        && spares[k].capacity() < v.capacity()
    {
        spares[k] = v;
    }
}

impl Spare {
    /// An empty positions vector with room for `n`.
    pub fn points(&mut self, n: usize) -> Vec<[f32; 3]> {
        take(&mut self.points, n)
    }

    /// An empty float vector with room for `n`.
    pub fn floats(&mut self, n: usize) -> Vec<f32> {
        take(&mut self.floats, n)
    }

    /// An empty vector of `n` 3-vectors' room, from a spare float vector
    /// whose room is a whole number of them (as a water's velocities give
    /// back), else a new one.
    pub fn vectors(&mut self, n: usize) -> Vec<Vec3> {
        let f = take(&mut self.floats, n.saturating_mul(3));
        match bytemuck::allocation::try_cast_vec::<f32, Vec3>(f) {
            Ok(v) if v.capacity() >= n => v,
            Ok(v) => {
                keep(&mut self.floats, bytemuck::allocation::cast_vec(v));
                Vec::with_capacity(n)
            }
            Err((_, f)) => {
                keep(&mut self.floats, f);
                Vec::with_capacity(n)
            }
        }
    }

    /// Keeps the memory of a vector of 3-vectors (as floats).
    pub fn give_vectors(&mut self, v: Vec<Vec3>) {
        if let Ok(f) = bytemuck::allocation::try_cast_vec::<Vec3, f32>(v) {
            keep(&mut self.floats, f);
        }
    }

    /// An empty f64 vector with room for `n` (a text reader's column).
    pub fn doubles(&mut self, n: usize) -> Vec<f64> {
        take(&mut self.doubles, n)
    }

    /// Keeps the memory of a text reader's column.
    pub fn give_doubles(&mut self, v: Vec<f64>) {
        keep(&mut self.doubles, v);
    }

    /// An empty integer vector with room for `n`.
    pub fn ints(&mut self, n: usize) -> Vec<i64> {
        take(&mut self.ints, n)
    }

    /// Keeps the memory of a cloud's vectors.
    pub fn give_cloud(&mut self, cloud: PointCloud) {
        keep(&mut self.points, cloud.positions);
        for a in cloud.attributes {
            match a.values {
                Values::Float(v) => keep(&mut self.floats, v),
                Values::Int(v) => keep(&mut self.ints, v),
            }
        }
    }

    /// Keeps the memory of a frame's water (as the vectors a cloud is made
    /// of: the same bytes, cast).
    pub fn give_water(&mut self, water: Water) {
        if let Ok(p) = bytemuck::allocation::try_cast_vec::<Vec3, [f32; 3]>(water.positions) {
            keep(&mut self.points, p);
        }
        self.give_vectors(water.velocities);
        if let Some(ids) = water.ids
            && let Ok(v) = bytemuck::allocation::try_cast_vec::<u64, i64>(ids)
        {
            keep(&mut self.ints, v);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn memory_comes_back_and_is_bounded() {
        let mut s = Spare::default();
        let w = Water {
            positions: vec![Vec3::ONE; 1000],
            velocities: vec![Vec3::ZERO; 1000],
            ids: Some(vec![7; 1000]),
        };
        let at = w.positions.as_ptr() as usize;
        s.give_water(w);
        let p = s.points(1000);
        assert!(p.is_empty() && p.capacity() >= 1000);
        assert_eq!(p.as_ptr() as usize, at, "the same memory");
        assert!(s.floats(3000).capacity() >= 3000);
        assert!(s.ints(1000).capacity() >= 1000);
        // Too small a spare is not used, and the kept ones are bounded.
        s.give_cloud(PointCloud {
            positions: vec![[0.0; 3]; 10],
            attributes: Vec::new(),
        });
        assert!(s.points(11).capacity() >= 11);
        for k in 0..KEEP + 8 {
            keep(&mut s.floats, vec![0.0f32; k + 1]);
        }
        assert_eq!(s.floats.len(), KEEP);
        assert!(s.floats.iter().all(|v| v.capacity() > 8 && v.is_empty()));
    }
}
