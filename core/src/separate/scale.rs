//! The voxels the sort of pushing apart (and merging) uses: the water's,
//! coarsened for bubbles over half a voxel, or fitted to bubbles at
//! physical sizes, with the few large ones met through windows ([`Wide`]).

use super::Wide;
use crate::grid::CellMapping;

/// Most times the water's voxel the voxels of the sort may be, on each axis:
/// bubbles more than [`SCALE_MAX`] voxels across (a `radius_max` of more
/// than 8 `cell_size`) can be missed by the sweeps, which would otherwise
/// meet a crowd of small ones as one voxel's pairs.
const SCALE_MAX: u32 = 16;

/// Most times smaller than the water's voxel the voxels of the sort may
/// be, on each axis: bubbles at physical sizes (0.1 to 5 mm) in voxels of
/// centimetres are sorted in voxels of about their own size.
const REFINE_MAX: u32 = 64;

/// Of the bubbles the rounds meet, at most one in this many is large (over
/// half a voxel of the sort: [`Wide`]) with bubbles at physical sizes.
const LARGE_SHARE: usize = 64;

/// With bubbles at physical sizes, a voxel of the sort is at least the
/// largest bubble across over this: a large bubble reaches a few voxels.
const WIDE_MAX: f64 = 4.0;

/// The voxels of the sort, against the water's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Scale {
    /// The water's own.
    Water,
    /// This many times as large on each axis.
    Coarse(u32),
    /// Voxels of this edge (m), smaller than the water's, with large
    /// bubbles reaching this many voxels ([`Wide`]; 0 with none).
    Fine(f64, i32),
}

impl Scale {
    /// The voxels of the sort, from the water's, and the large bubbles'
    /// reach.
    pub(crate) fn of(self, water: &CellMapping) -> (CellMapping, Wide) {
        match self {
            Self::Water => (*water, Wide::NONE),
            Self::Coarse(k) => (water.coarsened(k), Wide::NONE),
            Self::Fine(edge, reach) => {
                let mapping = water.with_cell_size(edge);
                if reach == 0 {
                    return (mapping, Wide::NONE);
                }
                // Half a voxel, rounded down to an f32: a bubble not over
                // it is at most half a voxel.
                let mut large = (0.5 * edge) as f32;
                if f64::from(large) > 0.5 * edge {
                    large = f32::from_bits(large.to_bits() - 1);
                }
                (mapping, Wide { large, reach, edge })
            }
        }
    }
}

/// The radius under which all but one in [`LARGE_SHARE`] of `radii` lie
/// (every radius not under it is in the largest share): the top of a
/// bin of a histogram by the bits of the radii, four bins an octave
/// (the exponent and two bits of the mantissa). 0 for no radii.
fn radius_quantile(radii: &[f32]) -> f32 {
    let mut bins = [0u32; 1 << 10];
    for &r in radii {
        // Radii are positive and finite: the sign bit is 0.
        bins[(r.to_bits() >> 21) as usize & 1023] += 1;
    }
    let allowed = radii.len() / LARGE_SHARE;
    let mut above = 0usize;
    for (b, &count) in bins.iter().enumerate().rev() {
        above += count as usize;
        if above > allowed {
            return f32::from_bits((b as u32 + 1) << 21);
        }
    }
    0.0
}

/// The voxels of the sort. Where the largest radius in the store is over
/// half the water's voxel, the least whole multiple of the water's voxel at which the
/// largest radius is at most half a voxel (up to [`SCALE_MAX`]). Where
/// `radius_max` is over a quarter of it (spacing-scaled radii), the
/// water's voxel. Else (bubbles at physical sizes, 0.1 to 5 mm, in voxels of centimetres) a
/// voxel as wide as the bubbles but one in [`LARGE_SHARE`] ([`radius_quantile`]),
/// at least the largest across over [`WIDE_MAX`] and a [`REFINE_MAX`]th of
/// the water's voxel: a voxel holds a few bubbles, not hundreds, and the
/// few large ones meet the bubbles a few voxels away ([`Wide`]).
pub(crate) fn sort_scale(radii: &[f32], radius_max: f32, mapping: &CellMapping) -> Scale {
    let largest = radii.iter().fold(0.0f32, |m, &r| if r > m { r } else { m });
    let cell = mapping.cell_size();
    let across = 2.0 * f64::from(largest) / cell;
    if across > 1.0 {
        // `across` is finite (radii are) and above 1.
        return Scale::Coarse(libm::ceil(across).min(f64::from(SCALE_MAX)) as u32);
    }
    // The births' largest radius sets the regime, not the store's: a merge
    // that rounds a hair past radius_max must not send a spectrum of
    // sub-millimetre bubbles back to voxels of centimetres.
    let widest = 2.0 * f64::from(radius_max) / cell;
    if widest > 0.5 || widest.is_nan() || largest <= 0.0 {
        return Scale::Water;
    }
    let largest = f64::from(largest);
    let typical = f64::from(radius_quantile(radii)).min(largest);
    let edge = (2.0 * typical)
        .max(2.0 * largest / WIDE_MAX)
        .max(cell / f64::from(REFINE_MAX));
    // A large bubble and a bubble it touches, each no further out of its
    // voxel than the rounds allow (the large one half a voxel, a small one
    // half a voxel less its radius), are this many voxels apart at most on
    // an axis: the voxels between them, `k - 1`, span less than their
    // radii and excursions, at most `2 largest + edge`.
    let reach = if largest > 0.5 * edge {
        1 + libm::ceil(2.0 * largest / edge) as i32
    } else {
        0
    };
    Scale::Fine(edge, reach)
}
