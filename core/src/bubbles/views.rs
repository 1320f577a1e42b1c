//! Named views of the store's columns: what each stage reads and writes,
//! cut into chunks for a step in parts.

use crate::math::Vec3;

/// The columns the advance moves: positions, velocities and ages, with the
/// radii read (the same index in each).
#[derive(Debug)]
pub(crate) struct MotionView<'a> {
    pub position: &'a mut [Vec3],
    pub velocity: &'a mut [Vec3],
    pub age: &'a mut [f32],
    pub radius: &'a [f32],
}

/// The columns the velocities stage reads and writes: velocities written;
/// positions, radii and foam flags read.
#[derive(Debug)]
pub(crate) struct VelocityView<'a> {
    pub position: &'a [Vec3],
    pub velocity: &'a mut [Vec3],
    pub radius: &'a [f32],
    pub foam: &'a [bool],
}

/// The columns pushing apart reads and writes: velocities written;
/// positions, radii and ids read.
#[derive(Debug)]
pub(crate) struct SeparationView<'a> {
    pub position: &'a [Vec3],
    pub velocity: &'a mut [Vec3],
    pub radius: &'a [f32],
    pub id: &'a [u64],
}

/// The columns the cull's fates read.
#[derive(Clone, Copy, Debug)]
pub(crate) struct FateView<'a> {
    pub position: &'a [Vec3],
    pub radius: &'a [f32],
    pub id: &'a [u64],
    pub foam: &'a [bool],
    pub age: &'a [f32],
}

impl<'a> MotionView<'a> {
    /// The view cut into chunks of `size` bubbles (the last shorter).
    pub(crate) fn chunks(self, size: usize) -> impl Iterator<Item = MotionView<'a>> {
        self.position
            .chunks_mut(size)
            .zip(self.velocity.chunks_mut(size))
            .zip(self.age.chunks_mut(size))
            .zip(self.radius.chunks(size))
            .map(|(((position, velocity), age), radius)| MotionView {
                position,
                velocity,
                age,
                radius,
            })
    }
}

impl<'a> VelocityView<'a> {
    /// The view cut into chunks of `size` bubbles (the last shorter).
    pub(crate) fn chunks(self, size: usize) -> impl Iterator<Item = VelocityView<'a>> {
        self.position
            .chunks(size)
            .zip(self.velocity.chunks_mut(size))
            .zip(self.radius.chunks(size))
            .zip(self.foam.chunks(size))
            .map(|(((position, velocity), radius), foam)| VelocityView {
                position,
                velocity,
                radius,
                foam,
            })
    }
}

impl<'a> FateView<'a> {
    /// The view cut into chunks of `size` bubbles (the last shorter).
    pub(crate) fn chunks(self, size: usize) -> impl Iterator<Item = FateView<'a>> {
        self.position
            .chunks(size)
            .zip(self.radius.chunks(size))
            .zip(self.id.chunks(size))
            .zip(self.foam.chunks(size))
            .zip(self.age.chunks(size))
            .map(|((((position, radius), id), foam), age)| FateView {
                position,
                radius,
                id,
                foam,
                age,
            })
    }
}
