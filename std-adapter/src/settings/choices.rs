//! The enumerated settings: CLI-side enums with their names, for the flags
//! (clap lists the choices) and the TOML reader alike.

use super::{Layer, SettingsError};

/// The values of an enumerated setting: its names (the first is the one
/// written back), parsed from flags and TOML alike.
pub trait Choice: Sized + Copy + 'static {
    /// Every value, in the order `--help` lists them.
    const ALL: &'static [Self];
    /// The name of a value.
    fn name(self) -> &'static str;
    /// The value of a name (or one of its aliases).
    fn parse(name: &str) -> Option<Self>;
}

/// Declares the enumerated settings: each a CLI-side enum with its names
/// and aliases, mapped to the engine's types in `run::params::to_params`.
macro_rules! choices {
    ($(
        $(#[doc = $doc:expr])*
        $ty:ident { $( $(#[doc = $vdoc:expr])* $var:ident = $name:literal $(| $alias:literal)* ),* $(,)? }
    )*) => {$(
        $(#[doc = $doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum $ty { $( $(#[doc = $vdoc])* $var, )* }

        impl Choice for $ty {
            const ALL: &'static [Self] = &[$($ty::$var),*];
            fn name(self) -> &'static str {
                match self { $($ty::$var => $name,)* }
            }
            fn parse(name: &str) -> Option<Self> {
                match name { $($name $(| $alias)* => Some($ty::$var),)* _ => None }
            }
        }

        #[cfg(feature = "cli")]
        impl clap::ValueEnum for $ty {
            fn value_variants<'a>() -> &'a [Self] {
                Self::ALL
            }
            fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
                let v = clap::builder::PossibleValue::new(self.name());
                $( let v = if *self == $ty::$var { v $(.alias($alias))* } else { v }; )*
                Some(v)
            }
        }

        impl Layer for Option<$ty> {
            fn over(self, base: Self) -> Self {
                self.or(base)
            }
            fn to_toml(&self) -> Option<String> {
                self.map(|c| format!("{:?}", c.name()))
            }
        }
    )*};
}

choices! {
    /// `--up`: the scene's up axis.
    UpChoice {
        /// +Y (Maya, Houdini).
        Y = "y" | "Y",
        /// +Z (Blender).
        Z = "z" | "Z",
    }
    /// `--shape`: the container's shape within the bounds.
    ShapeChoice {
        /// The box of the bounds.
        Box = "box",
        /// The cylinder about the up axis inscribed in the bounds.
        Cylinder = "cylinder",
    }
    /// `--motion`: how bubbles move.
    MotionChoice {
        /// Rise speed from the radius by published drag laws (SI units).
        Physical = "physical",
        /// The paper's: the water's velocity plus buoyancy times radius.
        Paper = "paper",
    }
    /// `--emission`: where bubbles are born.
    EmissionChoice {
        /// Air cut off from the open air by water, its volume kept.
        Trapped = "trapped",
        /// The paper's: empty voxels under enough water, every frame.
        Paper = "paper",
    }
    /// `--surface`: where the surface is and how long bubbles last there.
    SurfaceChoice {
        /// The particles' surface; lives by radius and purity (film drainage).
        Particles = "particles",
        /// The paper's: voxel layers, a rate scaled by radius-max.
        Paper = "paper",
    }
    /// `--purity`: the water's purity, for physical motion.
    PurityChoice {
        /// Tap or sea water.
        Contaminated = "contaminated",
        /// Clean water (small bubbles rise up to 3x faster).
        Clean = "clean",
    }
    /// `--radius-distribution`: how new radii are drawn.
    RadiiChoice {
        /// Uniform in `[radius-min, radius-max]` (the paper's).
        Uniform = "uniform",
        /// Log-normal: many small bubbles, few large.
        LogNormal = "lognormal" | "log-normal",
    }
}

/// An enumerated setting from TOML: one of its names.
pub(super) fn choice<T: Choice>(key: &str, v: &toml::Value) -> Result<Option<T>, SettingsError> {
    let names: Vec<&str> = T::ALL.iter().map(|c| c.name()).collect();
    let expected =
        || SettingsError::value(key, format!("`{key}` must be one of {}", names.join(", ")));
    let name = v.as_str().ok_or_else(expected)?;
    T::parse(name).map(Some).ok_or_else(|| {
        SettingsError::value(
            key,
            format!("`{key}` = \"{name}\" must be one of {}", names.join(", ")),
        )
    })
}
