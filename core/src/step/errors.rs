//! What a step reports: its statistics, and why a step or a restore was
//! refused.

use core::fmt;

/// A step was refused; the simulation is unchanged.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum StepError {
    /// The time step is negative, NaN, or longer than 1e6 s.
    InvalidDt(f32),
}

impl fmt::Display for StepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StepError::InvalidDt(dt) => {
                write!(f, "invalid time step {dt} s: must be in [0, 1e6] s")
            }
        }
    }
}

impl core::error::Error for StepError {}

/// What one step did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StepStats {
    /// Frame number of the step (0 for the first).
    pub frame: u64,
    /// Bubbles created.
    pub emitted: u64,
    /// Emission sites skipped because `max_bubbles` was reached.
    pub emission_capped: u64,
    /// Bubbles removed for being outside the container.
    pub culled_out_of_bounds: u64,
    /// Bubbles removed for being isolated from the water.
    pub culled_isolated: u64,
    /// Bubbles that burst at the surface.
    pub burst: u64,
    /// Pairs merged into one (with `Params::merge`).
    pub merged: u64,
    /// Bubbles turned into foam at the surface (with `Params::foam`).
    pub foamed: u64,
    /// Foam points removed at the end of their life.
    pub foam_expired: u64,
    /// Bubbles alive after the step.
    pub alive: u64,
    /// Water particles in the frame.
    pub water_particles: u64,
    /// Voxels holding water.
    pub water_cells: u64,
    /// With [`Emission::Trapped`](crate::Emission::Trapped): voxels of air
    /// enclosed by water (and the container) at this frame.
    pub enclosed_cells: u64,
    /// With [`Emission::Trapped`](crate::Emission::Trapped): enclosed voxels
    /// that were open air at the previous frame, whose air became bubbles.
    pub trapped_cells: u64,
    /// With [`Emission::Trapped`](crate::Emission::Trapped): the water's
    /// voxel box was too sparse for the trapped-air test (over 64 voxels a
    /// water voxel and 4M), so nothing was trapped. Give the scene a
    /// container (`Params::bounds`) to bound the test.
    pub air_skipped: bool,
    /// Water particles skipped: NaN or infinite position or velocity.
    pub skipped_non_finite: u64,
    /// Water particles skipped: position outside the grid's key range, or a
    /// velocity beyond `2^20` voxels per second.
    pub skipped_out_of_range: u64,
}

/// A saved state was refused by [`BubbleSim::restore`](crate::BubbleSim::restore).
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum RestoreError {
    /// Bubble `index` has a NaN or infinite field.
    NonFinite {
        /// Position in the saved list.
        index: usize,
    },
    /// Bubble `index` has an id at or above the saved next id.
    IdNotBelowNext {
        /// Position in the saved list.
        index: usize,
        /// Its id.
        id: u64,
    },
}

impl fmt::Display for RestoreError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RestoreError::NonFinite { index } => {
                write!(f, "saved bubble {index} has a non-finite field")
            }
            RestoreError::IdNotBelowNext { index, id } => {
                write!(
                    f,
                    "saved bubble {index} has id {id}, not below the saved next id"
                )
            }
        }
    }
}

impl core::error::Error for RestoreError {}
