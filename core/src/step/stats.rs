//! [`StepStats`]: what one step did, declared from one field list.

/// One field of [`StepStats`], by kind.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StatValue {
    /// A count.
    Count(u64),
    /// A yes or no.
    Flag(bool),
    /// A volume of air (m^3).
    Volume(f64),
}

impl StatValue {
    /// The value as a whole number (a flag as 0 or 1, a volume rounded
    /// down to whole cubic metres).
    #[must_use]
    pub fn as_u64(self) -> u64 {
        match self {
            StatValue::Count(n) => n,
            StatValue::Flag(b) => u64::from(b),
            StatValue::Volume(v) => v as u64,
        }
    }

    /// The value as a float (a count or a flag as a number).
    #[must_use]
    pub fn as_f64(self) -> f64 {
        match self {
            StatValue::Count(n) => n as f64,
            StatValue::Flag(b) => f64::from(u8::from(b)),
            StatValue::Volume(v) => v,
        }
    }
}

impl From<f64> for StatValue {
    fn from(v: f64) -> Self {
        StatValue::Volume(v)
    }
}

impl From<u64> for StatValue {
    fn from(n: u64) -> Self {
        StatValue::Count(n)
    }
}

impl From<bool> for StatValue {
    fn from(b: bool) -> Self {
        StatValue::Flag(b)
    }
}

/// Declares [`StepStats`] and its field list ([`StepStats::NAMES`],
/// [`StepStats::fields`]) from one list, so the bindings, the stats CSV and
/// the run's totals read the fields by name instead of writing them out.
macro_rules! step_stats {
    ($( $(#[$doc:meta])* $field:ident : $ty:ty ),+ $(,)?) => {
        /// What one step did.
        #[derive(Clone, Copy, Debug, Default, PartialEq)]
        pub struct StepStats {
            $( $(#[$doc])* pub $field: $ty, )+
        }

        impl StepStats {
            /// Every field's name, in declaration order.
            pub const NAMES: &'static [&'static str] = &[$( stringify!($field), )+];

            /// Every field with its name, in declaration order.
            #[must_use]
            pub fn fields(&self) -> [(&'static str, StatValue); StepStats::NAMES.len()] {
                [$( (stringify!($field), StatValue::from(self.$field)), )+]
            }
        }
    };
}

step_stats! {
    /// Frame number of the step (0 for the first).
    frame: u64,
    /// Bubbles created.
    emitted: u64,
    /// Emission sites skipped because `max_bubbles` was reached (with
    /// sub-grid entrainment, also the jets whose air was cut short).
    emission_capped: u64,
    /// With [`Entrainment::Plunging`](crate::Entrainment::Plunging): jets
    /// found plunging into the pool.
    jets: u64,
    /// With [`Entrainment::Plunging`](crate::Entrainment::Plunging):
    /// bubbles born of sub-grid entrainment (counted in `emitted` too).
    entrained: u64,
    /// Bubbles removed for being outside the container.
    culled_out_of_bounds: u64,
    /// Bubbles removed for being isolated from the water.
    culled_isolated: u64,
    /// Bubbles that burst at the surface.
    burst: u64,
    /// Pairs merged into one (with `Params::merge`), and bubbles joined into
    /// the bubble they lay wholly inside (with `Params::separate`).
    merged: u64,
    /// Bubbles turned into foam at the surface (with `Params::foam`).
    foamed: u64,
    /// Foam points removed at the end of their life.
    foam_expired: u64,
    /// Bubbles alive after the step.
    alive: u64,
    /// Water particles in the frame.
    water_particles: u64,
    /// Voxels holding water.
    water_cells: u64,
    /// With [`Emission::Trapped`](crate::Emission::Trapped): voxels of air
    /// enclosed by water (and the container) at this frame.
    enclosed_cells: u64,
    /// With [`Emission::Trapped`](crate::Emission::Trapped): enclosed voxels
    /// that were open air at the previous frame, whose air became bubbles.
    trapped_cells: u64,
    /// With [`Emission::Trapped`](crate::Emission::Trapped): the water's
    /// voxel box was too sparse for the trapped-air test (over 64 voxels a
    /// water voxel and 4M), so nothing was trapped. Give the scene a
    /// container (`Params::bounds`) to bound the test.
    air_skipped: bool,
    /// Air entrained below the grid, in the bubbles born this step (m^3;
    /// with [`Entrainment::Plunging`](crate::Entrainment::Plunging)).
    air_subgrid: f64,
    /// Air in the bubbles born of resolved pockets (or, with the paper's
    /// emission, at its sites) this step (m^3).
    air_pockets: f64,
    /// Air in the live bubbles and foam points after the step (m^3).
    air_alive: f64,
    /// Air released at the surface this step: bubbles burst and foam
    /// points expired (m^3).
    air_released: f64,
    /// Air that left this step by escape: bubbles out of bounds, isolated
    /// or escaped to the air (m^3).
    air_escaped: f64,
    /// Air not born this step (m^3): the bubbles a source would have made
    /// once `max_bubbles` was reached, and a pocket's air that no bubble
    /// took (its voxels' most bubbles, `MAX_BUBBLES_PER_VOXEL` each, made
    /// with radii far under a voxel, or a last remnant under `radius_min`),
    /// dropped and counted. Not part of the balance
    /// `alive = born - released - escaped`.
    air_capped: f64,
    /// Water particles skipped: NaN or infinite position or velocity.
    skipped_non_finite: u64,
    /// Water particles skipped: position outside the grid's key range, or a
    /// velocity beyond `2^20` voxels per second.
    skipped_out_of_range: u64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_field_list_names_every_field_once_in_order() {
        let s = StepStats {
            emitted: 7,
            air_skipped: true,
            skipped_out_of_range: 9,
            ..StepStats::default()
        };
        let f = s.fields();
        assert_eq!(f.len(), StepStats::NAMES.len());
        for (k, (name, _)) in f.iter().enumerate() {
            assert_eq!(*name, StepStats::NAMES[k]);
            assert!(!StepStats::NAMES[..k].contains(name), "{name} twice");
        }
        let get = |n: &str| f.iter().find(|(m, _)| *m == n).map(|(_, v)| *v);
        assert_eq!(get("emitted"), Some(StatValue::Count(7)));
        assert_eq!(get("air_skipped"), Some(StatValue::Flag(true)));
        assert_eq!(get("skipped_out_of_range").map(StatValue::as_u64), Some(9));
    }
}
