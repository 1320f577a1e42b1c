//! Scalar math shim and glam re-exports.
//!
//! Every scalar function the engine uses goes through this module, so that the
//! `no_std` build and a `std` build compute the same bits: we always call `libm`,
//! never the platform's `f32::floor` and friends (which may differ between
//! targets and libc versions).

pub use glam::{IVec3, Vec3};

/// `floor` for `f64`, from libm.
#[inline]
#[must_use]
pub fn floor_f64(x: f64) -> f64 {
    libm::floor(x)
}

/// `exp` for `f32`, from libm.
#[inline]
#[must_use]
pub fn exp_f32(x: f32) -> f32 {
    libm::expf(x)
}

/// `sqrt` for `f32`, from libm.
#[inline]
#[must_use]
pub fn sqrt_f32(x: f32) -> f32 {
    libm::sqrtf(x)
}

/// Component `axis` of an integer cell key.
#[inline]
#[must_use]
pub(crate) fn icomp(v: IVec3, axis: usize) -> i32 {
    match axis {
        0 => v.x,
        1 => v.y,
        _ => v.z,
    }
}

/// Sets component `axis` of an integer cell key.
#[inline]
pub(crate) fn set_icomp(v: &mut IVec3, axis: usize, value: i32) {
    match axis {
        0 => v.x = value,
        1 => v.y = value,
        _ => v.z = value,
    }
}
