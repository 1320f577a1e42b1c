//! The rise speed of an air bubble in still water, from its radius.
//!
//! Two regimes, in SI units:
//! - Small bubbles move like spheres under drag: buoyancy
//!   `(4/3) pi r^3 g (rho_w - rho_a)` balances `(1/2) rho_w u^2 C_D pi r^2`,
//!   so `u^2 C_D(Re) = (8/3) r g (1 - rho_a / rho_w)` with
//!   `Re = rho_w u 2r / mu`, solved for `u` by bisection. The drag law sets
//!   the purity: contaminated water (surfactants make the surface rigid)
//!   takes the Schiller-Naumann sphere, `C_D = 24/Re (1 + 0.15 Re^0.687)`;
//!   clean water takes Mei, Klausner and Lawrence (1994) for a mobile
//!   surface, `C_D = 16/Re (1 + (8/Re + 1/2 (1 + 3.315 Re^-1/2))^-1)`. At
//!   low `Re` they become Stokes (rigid) and Hadamard-Rybczynski (mobile).
//! - Larger bubbles deform, and their speed is capped by Mendelson's (1967)
//!   wave analogy, `u = sqrt(2 sigma / (rho_w d) + g d / 2)` with `d = 2r`.
//!
//! The speed is the smaller of the two. Check points (the tests hold them
//! to 15%): 0.05 mm about 0.55 (rigid) to 0.8 cm/s (mobile); 0.5 mm about 11
//! (contaminated) to 28 cm/s (clean); 1 to 5 mm 23 to 30 cm/s; 10 mm 31 cm/s;
//! 25 mm 50 cm/s.

/// Water density (kg/m^3), 20 C.
pub const WATER_DENSITY: f64 = 998.2;
/// Water dynamic viscosity (Pa s), 20 C.
pub const WATER_VISCOSITY: f64 = 1.002e-3;
/// Air-water surface tension (N/m), 20 C.
pub const SURFACE_TENSION: f64 = 0.0728;
/// Air density (kg/m^3), 20 C.
pub const AIR_DENSITY: f64 = 1.204;
/// Gravity (m/s^2).
pub const GRAVITY: f64 = 9.81;

/// How clean the water is: it decides whether a small bubble's surface is
/// rigid (surfactants) or mobile.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Purity {
    /// Tap, sea or pond water: small bubbles rise like rigid spheres.
    #[default]
    Contaminated,
    /// Pure water: small bubbles rise faster.
    Clean,
}

fn drag(re: f64, purity: Purity) -> f64 {
    match purity {
        Purity::Contaminated => 24.0 / re * (1.0 + 0.15 * libm::pow(re, 0.687)),
        Purity::Clean => {
            16.0 / re * (1.0 + 1.0 / (8.0 / re + 0.5 * (1.0 + 3.315 / libm::sqrt(re))))
        }
    }
}

/// Terminal rise speed (m/s) of a bubble of `radius` (m) in still water.
#[must_use]
pub fn terminal_speed(radius: f32, purity: Purity) -> f32 {
    let r = f64::from(radius);
    if !(r.is_finite() && r > 0.0) {
        return 0.0;
    }
    let d = 2.0 * r;
    let rhs = 8.0 / 3.0 * r * GRAVITY * (1.0 - AIR_DENSITY / WATER_DENSITY);
    // u^2 C_D(Re(u)) grows with u: bisect on [0, 10 m/s] in log space.
    let f = |u: f64| {
        let re = WATER_DENSITY * u * d / WATER_VISCOSITY;
        u * u * drag(re, purity) - rhs
    };
    let (mut lo, mut hi) = (1e-9f64, 10.0f64);
    for _ in 0..60 {
        let mid = libm::sqrt(lo * hi);
        if f(mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let sphere = libm::sqrt(lo * hi);
    let wave = libm::sqrt(2.0 * SURFACE_TENSION / (WATER_DENSITY * d) + GRAVITY * d / 2.0);
    sphere.min(wave) as f32
}

/// Terminal speeds tabulated over radii from 1 micrometre to 1 m, log
/// spaced, so a step looks a bubble's speed up instead of solving for it.
#[derive(Clone, Debug, PartialEq)]
pub struct RiseTable {
    purity: Purity,
    speeds: [f32; Self::N],
}

impl RiseTable {
    const N: usize = 241;
    const LOG_MIN: f32 = -6.0;
    const PER_DECADE: f32 = 40.0;

    /// The table for `purity`.
    #[must_use]
    pub fn new(purity: Purity) -> Self {
        let mut speeds = [0.0; Self::N];
        for (i, s) in speeds.iter_mut().enumerate() {
            let r = libm::powf(10.0, Self::LOG_MIN + i as f32 / Self::PER_DECADE);
            *s = terminal_speed(r, purity);
        }
        Self { purity, speeds }
    }

    /// The purity it was built for.
    #[must_use]
    pub fn purity(&self) -> Purity {
        self.purity
    }

    /// Rise speed (m/s) at `radius` (m), interpolated in log radius; radii
    /// beyond the table take its end values.
    #[inline]
    #[must_use]
    pub fn speed(&self, radius: f32) -> f32 {
        if radius.is_nan() || radius <= 0.0 {
            return 0.0;
        }
        let x = (libm::log10f(radius) - Self::LOG_MIN) * Self::PER_DECADE;
        if x.is_nan() || x <= 0.0 {
            return self.speeds[0];
        }
        let i = x as usize;
        if i + 1 >= Self::N {
            return self.speeds[Self::N - 1];
        }
        let t = x - i as f32;
        self.speeds[i] + (self.speeds[i + 1] - self.speeds[i]) * t
    }
}

/// The rate (1/s) at which a bubble's velocity relaxes toward the water's
/// plus its rise speed `u` (m/s): a bubble starting from rest accelerates at
/// about `2 g` (buoyancy against its added mass, half the displaced water),
/// so it reaches `u` in about `u / (2 g)` seconds.
#[inline]
#[must_use]
pub fn relaxation_rate(u: f32) -> f32 {
    (2.0 * GRAVITY as f32 / u.max(1e-6)).min(1e6)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_matches_the_solver() {
        let t = RiseTable::new(Purity::Clean);
        for r in [1e-5f32, 5e-4, 3e-3, 2e-2] {
            let (a, b) = (t.speed(r), terminal_speed(r, Purity::Clean));
            assert!((a / b - 1.0).abs() < 0.01, "{r}: {a} vs {b}");
        }
    }
}
