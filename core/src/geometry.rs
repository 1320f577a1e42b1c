//! Boxes and the container: where bubbles may be.

use crate::math::Vec3;

/// An axis-aligned box, in metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Lowest corner (m).
    pub min: Vec3,
    /// Highest corner (m).
    pub max: Vec3,
}

impl Aabb {
    /// A box from two corners.
    #[must_use]
    pub fn new(min: Vec3, max: Vec3) -> Self {
        Self { min, max }
    }

    /// True when `p` lies inside the box or on its faces.
    #[inline]
    #[must_use]
    pub fn contains(&self, p: Vec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }

    /// The smallest box around the finite points (NaN and infinite ones are
    /// left out), or `None` when there are none.
    #[must_use]
    pub fn of_finite(points: impl IntoIterator<Item = Vec3>) -> Option<Self> {
        points
            .into_iter()
            .filter(|p| p.is_finite())
            .fold(None, |b: Option<Self>, p| {
                Some(b.map_or(Self::new(p, p), |b| Self::new(b.min.min(p), b.max.max(p))))
            })
    }

    /// The smallest box around both.
    #[must_use]
    pub fn union(self, other: Self) -> Self {
        Self::new(self.min.min(other.min), self.max.max(other.max))
    }
}

/// The container resolved from [`Params::bounds`] and [`Params::shape`]:
/// inside tests and clamping in one place.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Container {
    /// The box (m).
    pub aabb: Aabb,
    /// For a cylinder: the two horizontal axes, the axis position on them
    /// and the radius (m).
    pub cylinder: Option<([usize; 2], [f32; 2], f32)>,
}

impl Container {
    /// True when `p` is inside the container or on its walls.
    #[inline]
    #[must_use]
    pub fn contains(&self, p: Vec3) -> bool {
        self.aabb.contains(p) && self.within_radius(p)
    }

    /// True when `p` is within the cylinder's radius of its axis (always
    /// true for a box).
    #[inline]
    #[must_use]
    pub fn within_radius(&self, p: Vec3) -> bool {
        match self.cylinder {
            None => true,
            Some(([a, b], c, r)) => {
                let (da, db) = (p[a] - c[0], p[b] - c[1]);
                da * da + db * db <= r * r
            }
        }
    }

    /// The nearest point to `p` where a sphere of radius `r` centred there
    /// lies inside the container: the container shrunk by `r` (to its
    /// middle where it is narrower than the sphere). `flat` is an axis left
    /// as [`Container::clamp`] leaves it (2D mode's flattened axis).
    #[inline(always)]
    #[must_use]
    pub fn clamp_sphere(&self, p: Vec3, r: f32, flat: Option<usize>) -> Vec3 {
        let (min, max) = (self.aabb.min, self.aabb.max);
        let (mut lo, mut hi) = (min + r, max - r);
        if let Some(a) = flat.filter(|&a| a < 3) {
            lo[a] = min[a];
            hi[a] = max[a];
        }
        // Within `lo..=hi` on each axis, or the middle where the room is
        // narrower than the sphere (or a bound is NaN).
        let axis = |x: f32, lo: f32, hi: f32, min: f32, max: f32| {
            if lo <= hi {
                x.clamp(lo, hi)
            } else {
                0.5 * (min + max)
            }
        };
        let q = Vec3::new(
            axis(p.x, lo.x, hi.x, min.x, max.x),
            axis(p.y, lo.y, hi.y, min.y, max.y),
            axis(p.z, lo.z, hi.z, min.z, max.z),
        );
        match self.cylinder {
            None => q,
            Some((axes, c, radius)) => within_radius_of(q, axes, c, (radius - r).max(0.0)),
        }
    }

    /// The nearest point to `p` inside the container (`p` itself if inside).
    #[inline]
    #[must_use]
    pub fn clamp(&self, p: Vec3) -> Vec3 {
        let q = p.clamp(self.aabb.min, self.aabb.max);
        match self.cylinder {
            None => q,
            Some((axes, c, r)) => within_radius_of(q, axes, c, r),
        }
    }
}

/// `q` pulled toward the axis at `c` (on the two `axes`) until it is within
/// `room` of it, or `q` itself when it is: the cylinder's part of
/// [`Container::clamp`] and [`Container::clamp_sphere`]. Indexed by axis
/// through an array, so that the box's path before it keeps `q` in
/// registers.
#[inline]
fn within_radius_of(q: Vec3, [a, b]: [usize; 2], c: [f32; 2], room: f32) -> Vec3 {
    let mut q = q.to_array();
    let (da, db) = (q[a] - c[0], q[b] - c[1]);
    let d2 = da * da + db * db;
    if d2 > room * room {
        // Slightly inside, so that rounding cannot leave it out.
        let k = room * (1.0 - 1e-5) / crate::math::sqrt_f32(d2);
        q[a] = c[0] + da * k;
        q[b] = c[1] + db * k;
    }
    Vec3::from_array(q)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The clamp as first written, an axis at a time: the reference.
    fn clamp_sphere_by_axis(c: &Container, p: Vec3, r: f32, flat: Option<usize>) -> Vec3 {
        let mut q = p;
        for axis in 0..3 {
            let (min, max) = (c.aabb.min[axis], c.aabb.max[axis]);
            let (lo, hi) = if Some(axis) == flat {
                (min, max)
            } else {
                (min + r, max - r)
            };
            q[axis] = if lo <= hi {
                q[axis].clamp(lo, hi)
            } else {
                0.5 * (min + max)
            };
        }
        if let Some(([a, b], centre, radius)) = c.cylinder {
            let room = (radius - r).max(0.0);
            let (da, db) = (q[a] - centre[0], q[b] - centre[1]);
            let d2 = da * da + db * db;
            if d2 > room * room {
                let k = room * (1.0 - 1e-5) / crate::math::sqrt_f32(d2);
                q[a] = centre[0] + da * k;
                q[b] = centre[1] + db * k;
            }
        }
        q
    }

    #[test]
    fn clamp_sphere_keeps_spheres_in_and_leaves_the_flat_axis_unshrunk() {
        let c = Container {
            aabb: Aabb::new(Vec3::ZERO, Vec3::new(1.0, 0.1, 1.0)),
            cylinder: None,
        };
        // x and z shrunk by the radius; y narrower than the sphere: its middle.
        let q = c.clamp_sphere(Vec3::new(-1.0, 5.0, 2.0), 0.1, None);
        assert_eq!(q, Vec3::new(0.1, 0.05, 0.9));
        // A flat z keeps the box's own bounds: 0.95 stays, 2 goes to 1.
        assert_eq!(
            c.clamp_sphere(Vec3::new(0.5, 0.05, 0.95), 0.1, Some(2)).z,
            0.95
        );
        assert_eq!(
            c.clamp_sphere(Vec3::new(0.5, 0.05, 2.0), 0.1, Some(2)).z,
            1.0
        );
        let cyl = Container {
            aabb: Aabb::new(Vec3::ZERO, Vec3::ONE),
            cylinder: Some(([0, 2], [0.5, 0.5], 0.5)),
        };
        let q = cyl.clamp_sphere(Vec3::new(1.0, 0.5, 0.5), 0.1, None);
        let d = Vec3::new(q.x - 0.5, 0.0, q.z - 0.5).length();
        assert!(d < 0.4 && d > 0.399, "{d}");
    }

    #[test]
    fn clamp_sphere_gives_the_bits_of_the_clamp_by_axis() {
        let mut next = crate::math::test_units(11);
        let mut checked = 0;
        for case in 0..4000 {
            let lo = Vec3::new(next(), next(), next()) * 4.0 - 2.0;
            // Some boxes narrower than the spheres on an axis, some flat.
            let size = Vec3::new(next(), next(), next()) * if case % 3 == 0 { 0.2 } else { 3.0 };
            let cylinder = (case % 4 == 1).then(|| {
                let axes = if case % 8 == 1 { [0, 2] } else { [0, 1] };
                (
                    [axes[0], axes[1]],
                    [lo[axes[0]] + 0.5, lo[axes[1]] + 0.5],
                    next(),
                )
            });
            let c = Container {
                aabb: Aabb::new(lo, lo + size),
                cylinder,
            };
            let mut p = Vec3::new(next(), next(), next()) * 8.0 - 4.0;
            if case % 5 == 0 {
                p = lo; // on a corner, where -0.0 and ties meet
            }
            if case % 7 == 0 {
                p.y = -0.0;
            }
            let r = next() * 0.3;
            let flat = [None, Some(0), Some(1), Some(2)][case % 4];
            let (got, want) = (
                c.clamp_sphere(p, r, flat),
                clamp_sphere_by_axis(&c, p, r, flat),
            );
            for axis in 0..3 {
                assert_eq!(
                    got[axis].to_bits(),
                    want[axis].to_bits(),
                    "case {case} axis {axis}"
                );
            }
            checked += usize::from(got != p);
        }
        assert!(checked > 2000, "{checked} points moved: the cases clamp");
    }
}
