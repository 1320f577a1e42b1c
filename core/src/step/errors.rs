//! Why a step or a restore was refused.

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
