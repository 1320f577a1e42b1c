//! Engine parameters: units, defaults, validation.
//!
//! All lengths are metres, all times seconds, all speeds metres per second.
//! The neighbour-count thresholds default to the values of the original method
//! (J. Green, 2006); [`Params::for_dimension`] rescales them for 2D.

mod canonical;
mod enums;
pub mod named;
#[cfg(test)]
mod tests;
mod validate;
mod words;

pub use crate::geometry::{Aabb, Container};
pub use enums::{
    Dimension, Emission, Entrainment, Motion, Purity, RadiusDistribution, Shape, Surface, UpAxis,
};
pub(crate) use validate::DT_MAX;
pub use validate::ParamError;
use validate::err;
pub use words::{Choice, RadiusLaw};

use crate::math::Vec3;

/// Parameters of the bubble engine. Public fields, each with its unit; start
/// from [`Params::default`] or [`Params::from_spacing`] and check with
/// [`Params::validate`] (which [`crate::BubbleSim::new`] calls).
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    /// Edge length of a voxel (m). Default 0.1 m; [`Params::from_spacing`]
    /// uses twice the water particle spacing, so that a voxel inside the bulk
    /// always holds particles.
    pub cell_size: f32,
    /// A point on a voxel corner (m). Default the origin. Move it near the
    /// scene for far-from-origin scenes if you need full f32 precision.
    pub grid_origin: Vec3,
    /// Which axis is up. Default +Y.
    pub up: UpAxis,
    /// 3D or 2D neighbourhoods. Default 3D. Use [`Params::for_dimension`] to
    /// switch and rescale the thresholds together.
    pub dimension: Dimension,
    /// The container (m). Bubbles never leave it; bubbles found outside are
    /// culled. `None` (the default) means an unbounded domain.
    pub bounds: Option<Aabb>,
    /// The container's shape within `bounds`. Default [`Shape::Box`].
    pub shape: Shape,
    /// Smallest radius of a new bubble (m). Default 0.0125 m.
    pub radius_min: f32,
    /// Largest radius of a new bubble (m). Default 0.05 m. New radii lie in
    /// `[radius_min, radius_max]`, drawn by `radius_distribution`.
    pub radius_max: f32,
    /// How new radii are drawn. Default [`RadiusDistribution::Uniform`].
    pub radius_distribution: RadiusDistribution,
    /// Merge overlapping bubbles: the pair becomes one bubble with the summed
    /// volume (`r = cbrt(r1^3 + r2^3)`), at the volume-weighted centre, with
    /// the volume-weighted velocity (momentum kept), the older age and the
    /// smaller id. A bubble merges at most once per step; pairs are taken in
    /// id order. Overlaps are looked for in the 3x3x3 voxels around a bubble.
    /// Default false (the paper's).
    pub merge: bool,
    /// Push overlapping bubbles apart (default true): bubbles in tap or sea
    /// water bounce rather than coalesce, and spheres do not pass through
    /// each other. At the end of a step, the bubbles' next positions are
    /// pushed apart (through their velocities) until no pair overlaps by
    /// more than 5% of the smaller radius: the air of a pocket, born packed
    /// at its own volume, takes a few steps to spread, since a pair that
    /// overlaps parts no faster than the larger of the two rises (so it
    /// takes the same seconds at any frame rate), and a raft pressed
    /// together at the surface keeps some overlaps. With `merge`, the
    /// pairs that merge do, first; a pair whose merged radius would pass
    /// `radius_max` does not (aerate has no break-up, which bounds bubble
    /// sizes in a real flow), and is pushed apart. `false` is the paper's
    /// rule (bubbles ignore each other; merges have no size limit).
    pub separate: bool,
    /// Interpolate the water velocity trilinearly between voxel centres (over
    /// the water voxels among the 8 around a bubble, weights renormalised)
    /// instead of taking the bubble's voxel's, so bubbles do not jump at
    /// voxel borders. Default false (the paper's). Under
    /// [`Motion::Physical`] with [`Surface::Particles`] a bubble under an
    /// eighth of a voxel in radius
    /// (sub-grid entrainment's, at physical sizes) takes the interpolated
    /// velocity either way: a voxel's mean is no velocity of its scale.
    pub interpolate_velocity: bool,
    /// At the surface, a bubble whose burst draw comes up turns into a foam
    /// point instead of vanishing: it rides the water (carried by its
    /// velocity; floated back up when under water), is not burst again, and
    /// is removed when its foam age reaches `foam_lifetime` or it ends up
    /// isolated. Outputs mark it with `type = 1`. Default false.
    pub foam: bool,
    /// Life of a foam point (s). Default 2 s.
    pub foam_lifetime: f32,
    /// An empty voxel spawns a bubble when at least this many of the voxels in
    /// the layer above it hold water. Paper: 6 of 9 (3D); 2 of 3 in 2D.
    pub emit_water_above_min: u32,
    /// A bubble in a dry voxel is culled as isolated when at least this many
    /// voxels of the block around it (its own included: 27 in 3D, 9 in 2D)
    /// hold no water (with `walls_are_water`, voxels beyond the container
    /// count as water). Paper: 20 of 27; 7 of 9 in 2D.
    pub isolated_dry_min: u32,
    /// A bubble in a dry voxel is at the surface when at least this many
    /// voxels of the layer above it are dry... Paper: 6 of 9; 2 of 3 in 2D.
    pub surface_dry_above_min: u32,
    /// ...and at least this many voxels of the layer below it hold water.
    /// Paper: 6 of 9; 2 of 3 in 2D.
    pub surface_water_below_min: u32,
    /// Where the surface is and how long bubbles last there. Default
    /// [`Surface::Particles`] (the particles' surface, a life in seconds by
    /// radius and purity); [`Surface::Paper`] is the paper's voxel layers
    /// and rate, scaled by `radius_max`.
    pub surface: Surface,
    /// [`Surface::Paper`] only. Burst rate of a bubble of radius
    /// `radius_max` at the surface (1/s); the rate is proportional to the
    /// radius, and the chance to burst during a step of `dt` seconds is
    /// `1 - exp(-rate * dt)`. Default 10 /s, about the paper's per-frame
    /// odds at 25 frames per second.
    pub burst_rate: f32,
    /// [`Surface::Particles`] only. Mean life (s, physical, not scaled with
    /// the scene) at the surface of a bubble of 1 mm radius in contaminated
    /// water. Default 5 s, from measured lives (see
    /// [`spec::surface_life`](crate::spec::surface_life)). Lives grow in
    /// proportion to the radius (a 1 cm bubble lasts 50 s on average) and are
    /// half as long in [`crate::Purity::Clean`] water; raise it for soapy or
    /// organic water (minutes), lower it for a surface that pops at once.
    pub surface_life: f32,
    /// The motion model. Default [`Motion::Physical`].
    pub motion: Motion,
    /// Water purity, for [`Motion::Physical`]'s rise speeds. Default
    /// [`crate::Purity::Contaminated`].
    pub purity: Purity,
    /// [`Motion::Paper`] only. Buoyancy (1/s): a bubble mostly surrounded by water rises, relative to
    /// the water, at `buoyancy * radius` m/s, the paper's model (it used 100
    /// in its own scene units). Default 10 /s.
    pub buoyancy: f32,
    /// Buoyancy applies when at least this many voxels of the block around the
    /// bubble (its own included) hold water (or are walls, with
    /// `walls_are_water`). Paper: 20 of 27; 7 of 9 in 2D.
    pub buoyancy_water_min: u32,
    /// Also let bubbles in a water voxel burst when that voxel is at the
    /// surface (the same test: enough dry voxels above, water below).
    /// Default true. `false` is the paper's rule (only bubbles in dry voxels
    /// burst), under which bubbles that reach the top layer of water, where
    /// buoyancy no longer acts, float there for ever.
    pub burst_in_surface_water: bool,
    /// Count the voxels beyond the container's walls as water in the
    /// isolation and buoyancy tests (default true). The walls enclose the
    /// water: a bubble on the floor is surrounded, not isolated, and rises.
    /// `false` is the paper's rule, under which bubbles near the floor lose
    /// their buoyancy and stay there. No effect without `bounds`.
    pub walls_are_water: bool,
    /// A bubble meets the container by its sphere (default true): its
    /// centre is kept a radius away from the floor and the walls, so no
    /// sphere enters them. `false` is the paper's rule: only the centre is
    /// kept inside. No effect without `bounds`.
    pub contact: bool,
    /// A bubble (or foam point) with no water voxel within its radius plus
    /// half a voxel (one particle spacing at the default cell of two) has
    /// escaped to the air and leaves (default true; counted with the
    /// isolated ones). `false` is the paper's rule, under which only
    /// bubbles with most of their block dry leave, and bubbles under an
    /// overhang or beside a wall hover in air. Voxel boxes are what is
    /// measured, up to 4 voxels around the bubble's own (a bubble whose
    /// reach is longer keeps the isolation rule alone).
    pub escape: bool,
    /// Where bubbles are born. Default [`Emission::Trapped`] (air cut off
    /// from the open air, its volume kept); [`Emission::Paper`] is the
    /// paper's rule.
    pub emission: Emission,
    /// Radius of the sphere a water particle covers (m), for
    /// [`Emission::Trapped`]: a voxel any such sphere overlaps is water, so
    /// gaps between particles, lattice holes and the thin slices of water
    /// along a floor are not air. The test takes each particle at the centre
    /// of its `1/32` of a voxel on each axis. Default 0.025 m (a quarter of
    /// the default cell); [`Params::from_spacing`] uses half the spacing (the
    /// spheres then touch). 0 counts particle centres only; half of `cell_size` or
    /// more acts as half of it (a sphere covers its voxel's neighbours, no
    /// further).
    pub particle_radius: f32,
    /// Sub-grid entrainment where water plunges into the pool. Default
    /// [`Entrainment::Off`].
    pub entrainment: Entrainment,
    /// [`Entrainment::Plunging`] only: the onset velocity (m/s). Water
    /// that falls through the free surface slower than this, relative to
    /// the water beside it, entrains no air. Default 1 m/s: reported
    /// onsets of plunging jets are 0.74 to 1.58 m/s, rising with the
    /// jet's free length (Ervine, McKeogh & Elsawy 1980; Cummings &
    /// Chanson 1999).
    pub entrain_onset: f32,
    /// Largest number of live bubbles; emission stops there, and the air
    /// of the births not made is counted (`StepStats::air_capped`). Default
    /// 1,000,000 (about 64 MB): a pour at physical sizes makes 10^5 to 10^6
    /// bubbles, and a coarse cache's pockets at physical sizes far more.
    pub max_bubbles: usize,
    /// Seed of every random decision. Default 0.
    pub seed: u64,
}

impl Default for Params {
    fn default() -> Self {
        Self {
            cell_size: 0.1,
            grid_origin: Vec3::ZERO,
            up: UpAxis::Y,
            dimension: Dimension::Three,
            bounds: None,
            shape: Shape::Box,
            motion: Motion::Physical,
            purity: Purity::Contaminated,
            radius_min: 0.0125,
            radius_max: 0.05,
            radius_distribution: RadiusDistribution::Uniform,
            merge: false,
            separate: true,
            interpolate_velocity: false,
            foam: false,
            foam_lifetime: 2.0,
            emit_water_above_min: 6,
            isolated_dry_min: 20,
            surface_dry_above_min: 6,
            surface_water_below_min: 6,
            surface: Surface::Particles,
            burst_rate: 10.0,
            surface_life: 5.0,
            buoyancy: 10.0,
            buoyancy_water_min: 20,
            burst_in_surface_water: true,
            walls_are_water: true,
            contact: true,
            escape: true,
            emission: Emission::Trapped,
            particle_radius: 0.025,
            entrainment: Entrainment::Off,
            entrain_onset: 1.0,
            max_bubbles: 1_000_000,
            seed: 0,
        }
    }
}

impl Params {
    /// Parameters scaled to a water particle spacing (m): the cell size is
    /// twice the spacing, new radii lie in `[spacing / 4, spacing]` and a
    /// particle covers a sphere of half the spacing. Everything else is the
    /// default.
    ///
    /// # Errors
    /// When `spacing` is not finite and positive.
    pub fn from_spacing(spacing: f32) -> Result<Self, ParamError> {
        if !(spacing.is_finite() && spacing > 0.0) {
            return Err(err("spacing", f64::from(spacing), "must be finite and > 0"));
        }
        let p = Self {
            cell_size: 2.0 * spacing,
            radius_min: 0.25 * spacing,
            radius_max: spacing,
            particle_radius: 0.5 * spacing,
            ..Self::default()
        };
        p.validate()?;
        Ok(p)
    }

    /// `self` with bubble sizes in physical units, whatever the spacing:
    /// radii from the measured spectrum of entrained bubbles
    /// ([`RadiusDistribution::Spectrum`], joined at a 1 mm Hinze radius)
    /// over 0.1 to 5 mm.
    #[must_use]
    pub fn with_physical_sizes(mut self) -> Self {
        self.radius_min = crate::spectrum::PHYSICAL_RADIUS_MIN;
        self.radius_max = crate::spectrum::PHYSICAL_RADIUS_MAX;
        self.radius_distribution = RadiusDistribution::Spectrum {
            hinze: crate::spectrum::HINZE_RADIUS,
        };
        self
    }

    /// The radius of a new bubble from two uniforms in `[0, 1)` (the
    /// emission stream's), by [`Params::radius_distribution`].
    #[must_use]
    pub fn radius_from(&self, u: f32, v: f32) -> f32 {
        let (lo, hi) = (self.radius_min, self.radius_max);
        match self.radius_distribution {
            RadiusDistribution::Uniform => lo + u * (hi - lo),
            RadiusDistribution::LogNormal { median, sigma } => {
                // Box-Muller; 1 - u is in (0, 1], so the log is finite.
                let z = crate::math::sqrt_f32(-2.0 * crate::math::ln_f32(1.0 - u))
                    * crate::math::cos_f32(core::f32::consts::TAU * v);
                (median * crate::math::exp_f32(sigma * z)).clamp(lo, hi)
            }
            RadiusDistribution::Spectrum { hinze } => {
                crate::spectrum::spectrum_radius(u, lo, hi, hinze)
            }
        }
    }

    /// The radius whose quantile in [`Params::radius_distribution`] is `q`
    /// (in `[0, 1]`): `radius_min + q (radius_max - radius_min)` for the
    /// uniform law, `median exp(sigma z(q))` clamped to the range for the
    /// log-normal (`z` the standard normal quantile), the inverse of the
    /// cumulative count for the spectrum. Trapped air is split
    /// with evenly spread quantiles, so its bubble count varies little.
    #[must_use]
    pub fn radius_at(&self, q: f32) -> f32 {
        let (lo, hi) = (self.radius_min, self.radius_max);
        match self.radius_distribution {
            RadiusDistribution::Uniform => lo + q.clamp(0.0, 1.0) * (hi - lo),
            RadiusDistribution::LogNormal { median, sigma } => {
                let z = crate::math::normal_quantile(f64::from(q)) as f32;
                (median * crate::math::exp_f32(sigma * z)).clamp(lo, hi)
            }
            RadiusDistribution::Spectrum { hinze } => {
                crate::spectrum::spectrum_radius(q, lo, hi, hinze)
            }
        }
    }

    /// The container ([`Params::bounds`] shaped by [`Params::shape`]), or
    /// `None` for an unbounded domain.
    #[must_use]
    pub(crate) fn container(&self) -> Option<Container> {
        let aabb = self.bounds?;
        let cylinder = match (self.shape, self.dimension) {
            (Shape::Cylinder, Dimension::Three) => {
                let (a, b) = self.up.horizontal();
                let c = [
                    0.5 * (aabb.min[a] + aabb.max[a]),
                    0.5 * (aabb.min[b] + aabb.max[b]),
                ];
                let r = 0.5 * (aabb.max[a] - aabb.min[a]).min(aabb.max[b] - aabb.min[b]);
                Some(([a, b], c, r))
            }
            _ => None,
        };
        Some(Container { aabb, cylinder })
    }

    /// The axis that 2D mode flattens (the second horizontal axis: z for y
    /// up, y for z up), or `None` in 3D.
    #[must_use]
    pub fn flat_axis(&self) -> Option<usize> {
        match self.dimension {
            Dimension::Three => None,
            Dimension::Two => Some(self.up.horizontal().1),
        }
    }

    /// Switches to `dimension` and sets the five neighbour thresholds to the
    /// paper's values for it (3D: 6 of 9, 20 of 27; 2D: 2 of 3, 7 of 9).
    #[must_use]
    pub fn for_dimension(mut self, dimension: Dimension) -> Self {
        self.dimension = dimension;
        let (layer, block) = match dimension {
            Dimension::Three => (6, 20),
            Dimension::Two => (2, 7),
        };
        self.emit_water_above_min = layer;
        self.surface_dry_above_min = layer;
        self.surface_water_below_min = layer;
        self.isolated_dry_min = block;
        self.buoyancy_water_min = block;
        self
    }
}
