//! Scalar math shim and glam re-exports.
//!
//! Every scalar function the engine uses goes through this module, so that the
//! `no_std` build and a `std` build compute the same bits: we always call `libm`,
//! never the platform's `f32::floor` and friends (which may differ between
//! targets and libc versions).

pub use glam::{IVec3, Vec3};

/// `floor` for `f64`: exact, by truncation (the baseline x86-64 target has
/// no rounding instruction, and libm's software floor was 6% of a step).
/// Values beyond 2^52 are integers already; NaN and infinities pass through.
#[inline]
#[must_use]
pub fn floor_f64(x: f64) -> f64 {
    if x.abs() < 4_503_599_627_370_496.0 {
        let t = x as i64 as f64;
        // Branch-free, as positions' fractions are random.
        t - f64::from(u8::from(t > x))
    } else {
        x
    }
}

/// `round` for `f64`, halves away from zero (as libm's `round`), exact, by
/// truncation; for `|x| < 2^52` (callers check the range).
#[inline]
#[must_use]
pub fn round_f64(x: f64) -> i64 {
    let t = x as i64;
    let frac = x - t as f64;
    // Branch-free: velocity fractions are random, so branches here would be
    // mispredicted about half the time.
    t + i64::from(frac >= 0.5) - i64::from(frac <= -0.5)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floor_and_round_match_libm() {
        let mut s = 0x1234_5678_9abc_def1u64;
        for _ in 0..200_000 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let x = (s >> 11) as f64 / (1u64 << 53) as f64 * 2e6 - 1e6;
            let y = x * 0.5f64.powi((s % 40) as i32);
            assert_eq!(floor_f64(y), libm::floor(y), "{y}");
            assert_eq!(round_f64(y), libm::round(y) as i64, "{y}");
        }
        for y in [
            -0.5,
            0.5,
            1.5,
            -1.5,
            2.5,
            0.49999999999999994,
            -0.49999999999999994,
            1e15 + 0.5,
        ] {
            assert_eq!(round_f64(y), libm::round(y) as i64, "{y}");
            assert_eq!(floor_f64(y), libm::floor(y), "{y}");
        }
        assert!(floor_f64(f64::NAN).is_nan());
        assert_eq!(floor_f64(f64::NEG_INFINITY), f64::NEG_INFINITY);
    }
}
