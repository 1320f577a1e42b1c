//! Stages 1 and 4: moving bubbles, and giving them the water's velocity.

use crate::bubbles::Bubbles;
use crate::grid::{Grid, Neighbourhood};
use crate::math::exp_f32;
use crate::params::{Container, Dimension, Motion, Params};
use crate::rise::{RiseTable, relaxation_rate};

/// The move a bubble at `x` with velocity `v` makes in `dt`, kept inside
/// `container`: returns the new position (clamped to the container) and the
/// velocity that reaches it. This is the method's one-step look-ahead.
#[inline]
#[must_use]
pub fn look_ahead(
    x: crate::math::Vec3,
    v: crate::math::Vec3,
    dt: f32,
    container: Option<&Container>,
) -> (crate::math::Vec3, crate::math::Vec3) {
    let next = x + v * dt;
    let Some(b) = container else {
        return (next, v);
    };
    let clamped = b.clamp(next);
    if clamped == next {
        return (next, v);
    }
    let mut v = v;
    for axis in 0..3 {
        if clamped[axis] != next[axis] && dt > 0.0 {
            v[axis] = (clamped[axis] - x[axis]) / dt;
        }
    }
    (clamped, v)
}

/// Moves every bubble by its velocity over `dt`, never out of the container,
/// and ages it by `dt`.
#[inline(never)]
pub(crate) fn advance(bubbles: &mut Bubbles, params: &Params, dt: f32) {
    let (pos, vel, age) = bubbles.motion_mut();
    let container = params.container();
    let bounds = container.as_ref();
    for ((x, v), a) in pos.iter_mut().zip(vel.iter_mut()).zip(age.iter_mut()) {
        let (nx, nv) = look_ahead(*x, *v, dt, bounds);
        *x = nx;
        *v = nv;
        *a += dt;
    }
}

/// Sets every bubble's velocity from this frame's water: the voxel's mean
/// velocity in a water voxel, else the mean over the water voxels of its
/// block; plus `buoyancy * radius` along up when enough of the block is
/// water (or wall); then shortened so the next step of `dt` stays in the container.
#[inline(never)]
pub(crate) fn set_velocities(
    bubbles: &mut Bubbles,
    grid: &Grid,
    nb: &Neighbourhood,
    params: &Params,
    rise: &RiseTable,
    dt: f32,
) {
    let up = params.up.index();
    let flat = match params.dimension {
        Dimension::Three => None,
        Dimension::Two => Some(params.up.horizontal().1),
    };
    let container = params.container();
    let bounds = container.as_ref();
    let (pos, vel, radius) = bubbles.velocities_mut();
    for ((&x, v), &r) in pos.iter().zip(vel.iter_mut()).zip(radius) {
        let Some(key) = grid.mapping().cell_of(x) else {
            continue;
        };
        let around = grid.surroundings(key, nb.block());
        let mut nv = match grid.get(key) {
            Some(c) if c.water > 0 => c.velocity,
            _ => around.mean_velocity,
        };
        let buoyant = around.water_cells + around.wall_cells >= params.buoyancy_water_min;
        match params.motion {
            Motion::Paper => {
                if buoyant {
                    nv[up] += params.buoyancy * r;
                }
            }
            Motion::Physical => {
                // Relax toward water + rise; exact for a constant target,
                // so the result does not depend on the step size.
                let u = rise.speed(r);
                if buoyant {
                    nv[up] += u;
                }
                let keep = exp_f32(-relaxation_rate(u) * dt);
                nv += (*v - nv) * keep;
            }
        }
        if let Some(a) = flat {
            nv[a] = 0.0;
        }
        *v = look_ahead(x, nv, dt, bounds).1;
    }
}
