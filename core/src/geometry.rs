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
        let mut q = p;
        for axis in 0..3 {
            let (min, max) = (self.aabb.min[axis], self.aabb.max[axis]);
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
        if let Some(([a, b], c, radius)) = self.cylinder {
            let room = (radius - r).max(0.0);
            let (da, db) = (q[a] - c[0], q[b] - c[1]);
            let d2 = da * da + db * db;
            if d2 > room * room {
                let k = room * (1.0 - 1e-5) / crate::math::sqrt_f32(d2);
                q[a] = c[0] + da * k;
                q[b] = c[1] + db * k;
            }
        }
        q
    }

    /// The nearest point to `p` inside the container (`p` itself if inside).
    #[inline]
    #[must_use]
    pub fn clamp(&self, p: Vec3) -> Vec3 {
        let mut q = p.clamp(self.aabb.min, self.aabb.max);
        if let Some(([a, b], c, r)) = self.cylinder {
            let (da, db) = (q[a] - c[0], q[b] - c[1]);
            let d2 = da * da + db * db;
            if d2 > r * r {
                // Slightly inside, so that rounding cannot leave it out.
                let k = r * (1.0 - 1e-5) / crate::math::sqrt_f32(d2);
                q[a] = c[0] + da * k;
                q[b] = c[1] + db * k;
            }
        }
        q
    }
}
