//! Settings of `aerate run`: one list of every option, used for the command
//! line flags, the `--config` TOML file and `aerate config`.
//!
//! A value comes from the flag if given, else from the file, else from the
//! default (many defaults are derived from the water: cell size and radii
//! from the measured particle spacing, the container from its bounds).

mod choices;

use std::path::{Path, PathBuf};

use choices::choice;
pub use choices::{
    EmissionChoice, EntrainmentChoice, MotionChoice, PurityChoice, RadiiChoice, ShapeChoice,
    SurfaceChoice, UpChoice, Word,
};

/// One row of `aerate config`: a key, an example value and its meaning.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Key {
    /// The TOML key (the flag is the same with `-` for `_`).
    pub name: &'static str,
    /// An example value, as TOML.
    pub example: &'static str,
    /// Whether the example is the default the code uses when the key is
    /// not set (`--help` appends it; [`default_of`] reads it). Otherwise the
    /// default follows from the water (the spacing, the bounds), or there
    /// is none.
    pub fixed: bool,
    /// What it sets, with its unit and default.
    pub summary: &'static str,
}

/// `fixed` in a row of `settings!`: its example is its default.
macro_rules! default_kind {
    (fixed) => {
        true
    };
    (derived) => {
        false
    };
}

/// The default the code uses for `key`, as the table writes it (TOML text;
/// a string without its quotes), for a key whose example is its default.
#[must_use]
pub fn default_of(key: &str) -> Option<&'static str> {
    KEYS.iter()
        .find(|k| k.fixed && k.name == key)
        .map(|k| k.example.trim_matches('"'))
}

/// [`default_of`] read as a number, for the run's own settings (the frame
/// rate, the scale). Every fixed default parses (a test holds it).
pub(crate) fn default_number(key: &str) -> f32 {
    default_of(key)
        .and_then(|v| v.parse().ok())
        .unwrap_or(f32::NAN)
}

/// The one definition of every setting: each row gives the field (its doc
/// is the flag's `--help`, its `#[arg]` the flag), the TOML reader, the
/// example value (`fixed`: it is the default the code uses, which `--help`
/// shows; `derived`: the default follows from the water, or there is none)
/// and the line of `aerate config`. The struct, the TOML
/// reader, [`Settings::over`], [`Settings::to_toml`] and [`KEYS`] are all
/// generated from it, so a new setting is one row here (and its meaning in
/// `run::params::to_params`).
macro_rules! settings {
    ($(
        $(#[doc = $doc:expr])*
        #[arg($($arg:tt)*)]
        $name:ident: $ty:ty = $read:ident, $example:literal $default:ident, $summary:literal;
    )*) => {
        /// Every option of `aerate run`. All are optional here: unset ones
        /// fall back to the config file, then to the defaults.
        #[derive(Clone, Debug, Default)]
        #[cfg_attr(feature = "cli", derive(clap::Args))]
        pub struct Settings {
            $( $(#[doc = $doc])* #[cfg_attr(feature = "cli", arg($($arg)*))] pub $name: $ty, )*
        }

        /// Every key, in the order of `aerate config`.
        pub const KEYS: &[Key] = &[
            $( Key {
                name: stringify!($name),
                example: $example,
                fixed: default_kind!($default),
                summary: $summary,
            }, )*
        ];

        impl Settings {
            /// Sets `key` from a TOML value; `None` for an unknown key.
            fn set(&mut self, key: &str, value: &toml::Value) -> Option<Result<(), SettingsError>> {
                match key {
                    $( stringify!($name) => Some($read(key, value).map(|v| self.$name = v)), )*
                    _ => None,
                }
            }

            /// These settings where set, else `base`'s (flags over the file).
            #[must_use]
            pub fn over(self, base: Settings) -> Settings {
                Settings { $( $name: Layer::over(self.$name, base.$name), )* }
            }

            /// The settings that are set, as TOML lines in [`KEYS`] order
            /// (a config file that [`Settings::from_toml`] reads back).
            #[must_use]
            pub fn to_toml(&self) -> String {
                let mut t = String::new();
                $( if let Some(v) = Layer::to_toml(&self.$name) {
                    t.push_str(stringify!($name));
                    t.push_str(" = ");
                    t.push_str(&v);
                    t.push('\n');
                } )*
                t
            }
        }
    };
}

/// A TOML syntax error in one line: where (line and column), what, and the
/// line itself ("line 2, column 17: unclosed array, expected `]`, in
/// `radius_max = [1,`"), where the parser's own text spreads over several.
fn syntax_line(text: &str, e: &toml::de::Error) -> String {
    let what = e.message().trim().trim_end_matches('.');
    let Some(span) = e.span() else {
        return format!("TOML: {what}");
    };
    let at = span.start.min(text.len());
    let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    let line_end = text[at..].find('\n').map_or(text.len(), |i| at + i);
    let line = text[..at].matches('\n').count() + 1;
    let column = text[line_start..at].chars().count() + 1;
    format!(
        "TOML, line {line}, column {column}: {what}, in `{}`",
        text[line_start..line_end].trim_end()
    )
}

/// How a setting's value layers (flag over file) and prints as TOML.
trait Layer: Sized {
    fn over(self, base: Self) -> Self;
    fn to_toml(&self) -> Option<String>;
}

impl Layer for bool {
    fn over(self, base: Self) -> Self {
        self || base
    }
    fn to_toml(&self) -> Option<String> {
        self.then(|| "true".to_owned())
    }
}

macro_rules! layer_display {
    ($($t:ty => $f:expr),* $(,)?) => {$(
        impl Layer for Option<$t> {
            fn over(self, base: Self) -> Self {
                self.or(base)
            }
            fn to_toml(&self) -> Option<String> {
                self.as_ref().map($f)
            }
        }
    )*};
}

layer_display! {
    String => |s: &String| format!("{s:?}"),
    PathBuf => |p: &PathBuf| format!("{:?}", p.display().to_string()),
    f32 => |v: &f32| format!("{v:?}"),
    u64 => u64::to_string,
    u32 => u32::to_string,
    usize => usize::to_string,
    bool => bool::to_string,
}

fn want<T>(key: &str, v: Option<T>, ty: &str) -> Result<T, SettingsError> {
    v.ok_or_else(|| SettingsError::value(key, format!("`{key}` must be {ty}")))
}

fn string(key: &str, v: &toml::Value) -> Result<Option<String>, SettingsError> {
    want(key, v.as_str().map(str::to_owned), "a string").map(Some)
}

fn path(key: &str, v: &toml::Value) -> Result<Option<PathBuf>, SettingsError> {
    string(key, v).map(|s| s.map(PathBuf::from))
}

fn number(key: &str, v: &toml::Value) -> Result<Option<f32>, SettingsError> {
    let f = v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
    want(key, f, "a number").map(|f| Some(f as f32))
}

fn whole<T: TryFrom<i64>>(key: &str, v: &toml::Value) -> Result<Option<T>, SettingsError> {
    let i = v.as_integer().filter(|i| *i >= 0);
    let i = want(key, i, "a whole number >= 0")?;
    T::try_from(i)
        .map(Some)
        .map_err(|_| SettingsError::value(key, format!("`{key}` = {i} is too large")))
}

fn flag(key: &str, v: &toml::Value) -> Result<bool, SettingsError> {
    want(key, v.as_bool(), "true or false")
}

fn opt_flag(key: &str, v: &toml::Value) -> Result<Option<bool>, SettingsError> {
    flag(key, v).map(Some)
}

/// `frames` takes a range as a string, or one frame as a number.
fn frames(key: &str, v: &toml::Value) -> Result<Option<String>, SettingsError> {
    string(key, v).or_else(|_| whole::<u64>(key, v).map(|i| i.map(|i| i.to_string())))
}

settings! {
    /// Input water: a file or a pattern (`fluid_####.bgeo`, `f_%04d.vtk`,
    /// `f.$F4.ply`, `ParticleData_Fluid_{}.bgeo`).
    #[arg(short, long, help_heading = "Input")]
    input: Option<String> = string, "\"sim/fluid_####.bgeo\"" derived, "input water: file or pattern (####, %04d, $F4, {})";
    /// Output bubbles: a pattern with a frame placeholder; the extension
    /// picks the format.
    #[arg(short, long, help_heading = "Output")]
    output: Option<String> = string, "\"out/bubbles_####.bgeo\"" derived, "output bubbles: pattern; the extension picks the format";
    /// Frames to process: `A-B`, `A-`, `-B` or `A` (default: all).
    #[arg(long, allow_hyphen_values = true, help_heading = "Input")]
    frames: Option<String> = frames, "\"1-100\"" derived, "frames to process: A-B, A-, -B or A (default: all)";
    /// Frames per second of the input; frame number / fps gives the time.
    #[arg(long, allow_negative_numbers = true, help_heading = "Input")]
    fps: Option<f32> = number, "24" fixed, "frames per second of the input (frame / fps = time, s)";
    /// Seed of every random decision.
    #[arg(long, allow_negative_numbers = true, help_heading = "Run")]
    seed: Option<u64> = whole, "0" fixed, "seed of every random decision";
    /// Threads for binning the water (default: one per core). Results do not
    /// depend on it.
    #[arg(long, allow_negative_numbers = true, help_heading = "Run")]
    threads: Option<usize> = whole, "0" derived, "threads for binning (0: one per core); results do not depend on it";
    /// Up axis: y (Maya, Houdini) or z (Blender).
    #[arg(long, help_heading = "Input")]
    up: Option<UpChoice> = choice, "\"y\"" fixed, "up axis: \"y\" (Maya, Houdini) or \"z\" (Blender)";
    /// Container: `auto` (the water's bounds, sampled over 16 frames of the
    /// sequence and padded by half a particle spacing), `none` (unbounded), or
    /// `x0,y0,z0,x1,y1,z1` in file units.
    #[arg(long, allow_hyphen_values = true, help_heading = "Scene")]
    bounds: Option<String> = string, "\"auto\"" fixed, "container: \"auto\", \"none\" or \"x0,y0,z0,x1,y1,z1\" (file units)";
    /// Container shape within the bounds: `box`, or `cylinder` (the cylinder
    /// about the up axis inscribed in the bounds: a glass or a jar).
    #[arg(long, help_heading = "Scene")]
    shape: Option<ShapeChoice> = choice, "\"box\"" fixed, "container shape: \"box\" or \"cylinder\" (about the up axis, inscribed in the bounds)";
    /// Bubble motion: `physical` (rise speed from the radius by published
    /// correlations for air in water, relaxed toward at a rate; positions must
    /// be in metres, see --scale) or `paper` (water velocity plus buoyancy
    /// times radius).
    #[arg(long, help_heading = "Model", hide_short_help = true)]
    motion: Option<MotionChoice> = choice, "\"physical\"" fixed, "bubble motion: \"physical\" (rise speed from radius, SI units) or \"paper\" (buoyancy * radius)";
    /// Water purity for `physical` motion: `contaminated` (tap, sea) or `clean`
    /// (small bubbles rise up to 3x faster).
    #[arg(long, help_heading = "Model", hide_short_help = true)]
    purity: Option<PurityChoice> = choice, "\"contaminated\"" fixed, "water purity for physical motion: \"contaminated\" or \"clean\"";
    /// Run the 2D variant of the method (3x3 neighbourhoods) in the plane of
    /// the first horizontal axis and up.
    #[arg(long = "2d", help_heading = "Scene")]
    two_d: bool = flag, "false" derived, "2D method: 3x3 neighbourhoods in the vertical plane";
    /// File units per metre are 1/scale: positions and velocities are
    /// multiplied by this on reading (0.01 for centimetres) and divided on
    /// writing.
    #[arg(long, allow_negative_numbers = true, help_heading = "Input")]
    scale: Option<f32> = number, "1.0" fixed, "metres per file unit (0.01 for centimetres)";
    /// A Mantaflow cache (`pp_####.uni`): the domain's corners,
    /// `x0,y0,z0,x1,y1,z1` in file units; its grid's cells fill them
    /// (Blender: the domain object's bounding box in world space).
    #[arg(long, allow_hyphen_values = true, help_heading = "Input")]
    uni_domain: Option<String> = string, "\"-1,-1,0,1,1,2\"" derived, "Mantaflow .uni input: the domain's corners x0,y0,z0,x1,y1,z1 (file units)";
    /// An OpenUSD (`.usda`) cache: the path of the `Points` prim that holds
    /// the water, when its layer has several.
    #[arg(long, help_heading = "Input", hide_short_help = true)]
    usd_prim: Option<String> = string, "\"/sim/water\"" derived, "USD .usda input: the Points prim holding the water (default: the layer's one)";
    /// A Mantaflow cache: its time units a second, for the velocities
    /// (Blender's fluid domain advances `0.1 * 25 / fps * time_scale` units a
    /// frame, so give 2.5 times its Time Scale).
    #[arg(long, allow_negative_numbers = true, help_heading = "Input")]
    uni_time_scale: Option<f32> = number, "2.5" fixed, "Mantaflow .uni input: solver time units a second (velocities)";
    /// Voxel edge in file units (default: twice the measured particle spacing).
    #[arg(long, allow_negative_numbers = true, help_heading = "Scene")]
    cell_size: Option<f32> = number, "0.08" derived, "voxel edge, file units (default: 2 x measured particle spacing)";
    /// A voxel corner, `x,y,z` in file units.
    #[arg(long, allow_hyphen_values = true, help_heading = "Scene")]
    grid_origin: Option<String> = string, "\"0,0,0\"" fixed, "a voxel corner, file units";
    /// Smallest radius of a new bubble, file units (default: spacing / 4).
    #[arg(long, allow_negative_numbers = true, help_heading = "Bubbles")]
    radius_min: Option<f32> = number, "0.01" derived, "smallest new bubble radius, file units (default: spacing / 4)";
    /// Largest radius of a new bubble, file units (default: the spacing).
    #[arg(long, allow_negative_numbers = true, help_heading = "Bubbles")]
    radius_max: Option<f32> = number, "0.04" derived, "largest new bubble radius, file units (default: spacing)";
    /// How new radii are drawn: `uniform` (the paper's), `lognormal` (many
    /// small bubbles, few large) or `spectrum` (the measured spectrum of
    /// entrained bubbles, physical sizes: 0.1 to 5 mm unless radius-min or
    /// radius-max is given).
    #[arg(long, help_heading = "Bubbles")]
    radius_distribution: Option<RadiiChoice> = choice, "\"uniform\"" fixed, "how new radii are drawn: \"uniform\", \"lognormal\" (many small, few large) or \"spectrum\" (measured, 0.1 to 5 mm)";
    /// Hinze radius of `spectrum`, file units: where its `r^-3/2` and
    /// `r^-10/3` laws join (default: 1 mm).
    #[arg(long, allow_negative_numbers = true, help_heading = "Bubbles")]
    hinze_radius: Option<f32> = number, "0.001" derived, "spectrum: where its r^-3/2 and r^-10/3 laws join, file units (default: 1 mm)";
    /// Median radius of `lognormal`, file units (default: the geometric mean
    /// of radius-min and radius-max).
    #[arg(long, allow_negative_numbers = true, help_heading = "Bubbles")]
    radius_median: Option<f32> = number, "0.02" derived, "lognormal median radius, file units (default: sqrt(radius_min * radius_max))";
    /// Standard deviation of ln(radius) for `lognormal` (default: a quarter
    /// of ln(radius-max / radius-min)).
    #[arg(long, allow_negative_numbers = true, help_heading = "Bubbles")]
    radius_sigma: Option<f32> = number, "0.35" derived, "lognormal standard deviation of ln(radius) (default: ln(radius_max / radius_min) / 4)";
    /// Merge overlapping bubbles (summed volume, momentum kept).
    #[arg(long, num_args = 0..=1, default_missing_value = "true", help_heading = "Bubbles")]
    merge: Option<bool> = opt_flag, "false" fixed, "merge overlapping bubbles: summed volume, momentum kept";
    /// Push overlapping bubbles apart; with `--merge`, merge first, up to
    /// radius-max (false is the paper's rule: bubbles pass through each other,
    /// merges have no size limit).
    #[arg(long, num_args = 0..=1, default_missing_value = "true", help_heading = "Bubbles")]
    separate: Option<bool> = opt_flag, "true" fixed, "push overlapping bubbles apart; with merge, merges stop at radius_max (false: the paper's rule)";
    /// Interpolate the water velocity trilinearly between voxel centres.
    #[arg(long, num_args = 0..=1, default_missing_value = "true", help_heading = "Bubbles")]
    interpolate_velocity: Option<bool> = opt_flag, "false" fixed, "trilinear water velocity between voxel centres";
    /// Bubbles that burst at the surface become foam points that ride the water
    /// and age out (`type` = 1 in the output).
    #[arg(long, num_args = 0..=1, default_missing_value = "true", help_heading = "Bubbles")]
    foam: Option<bool> = opt_flag, "false" fixed, "bursting bubbles become foam points (type = 1) that ride the surface";
    /// Life of a foam point, seconds.
    #[arg(long, allow_negative_numbers = true, help_heading = "Bubbles")]
    foam_lifetime: Option<f32> = number, "2.0" fixed, "life of a foam point, s";
    /// Water voxels of the 9 in the layer above an empty voxel that trap air
    /// (in 2D, of 3: 2 by default).
    #[arg(long, allow_negative_numbers = true, help_heading = "Model", hide_short_help = true)]
    emit_water_above_min: Option<u32> = whole, "6" fixed, "water voxels above an empty voxel that trap air (of 9; 2D: 2 of 3)";
    /// Dry voxels of the 27 in the block around a bubble that make it
    /// isolated (in 2D, of 9: 7 by default).
    #[arg(long, allow_negative_numbers = true, help_heading = "Model", hide_short_help = true)]
    isolated_dry_min: Option<u32> = whole, "20" fixed, "dry voxels around a bubble that make it isolated (of 27; 2D: 7 of 9)";
    /// Dry voxels of the 9 above a bubble for it to be at the surface (in 2D,
    /// of 3: 2 by default).
    #[arg(long, allow_negative_numbers = true, help_heading = "Model", hide_short_help = true)]
    surface_dry_above_min: Option<u32> = whole, "6" fixed, "dry voxels above a bubble at the surface (of 9; 2D: 2 of 3)";
    /// Water voxels of the 9 below a bubble for it to be at the surface (in
    /// 2D, of 3: 2 by default).
    #[arg(long, allow_negative_numbers = true, help_heading = "Model", hide_short_help = true)]
    surface_water_below_min: Option<u32> = whole, "6" fixed, "water voxels below a bubble at the surface (of 9; 2D: 2 of 3)";
    /// Where the surface is and how long bubbles last there: `particles`
    /// (bubbles rise to the particles' surface and last there a time set by
    /// their radius and the water's purity, from measured lives) or `paper`
    /// (voxel layers, `burst-rate`).
    #[arg(long, help_heading = "Model", hide_short_help = true)]
    surface: Option<SurfaceChoice> = choice, "\"particles\"" fixed, "the surface: \"particles\" (rise to the particles' surface, lives by radius and purity) or \"paper\" (voxel layers, burst_rate)";
    /// Mean life at the surface of a 1 mm bubble in contaminated water,
    /// seconds (physical, not scaled), for `--surface particles`; lives grow
    /// with the radius (1 cm: ten times as long) and are half as long in
    /// clean water.
    #[arg(long, allow_negative_numbers = true, help_heading = "Model", hide_short_help = true)]
    surface_life: Option<f32> = number, "5.0" fixed, "mean life at the surface of a 1 mm bubble, s (not scaled; in proportion to the radius, half in clean water)";
    /// Burst rate at the surface of a radius_max bubble, 1/s, proportional to
    /// radius, for `--surface paper`.
    #[arg(long, allow_negative_numbers = true, help_heading = "Model", hide_short_help = true)]
    burst_rate: Option<f32> = number, "10.0" fixed, "burst rate at the surface of a radius_max bubble, 1/s (proportional to radius; --surface paper)";
    /// Rise speed per unit of radius, 1/s.
    #[arg(long, allow_negative_numbers = true, help_heading = "Model", hide_short_help = true)]
    buoyancy: Option<f32> = number, "10.0" fixed, "rise speed per unit of radius, 1/s";
    /// Water voxels of the 27 around a bubble for buoyancy to act (in 2D, of
    /// 9: 7 by default).
    #[arg(long, allow_negative_numbers = true, help_heading = "Model", hide_short_help = true)]
    buoyancy_water_min: Option<u32> = whole, "20" fixed, "water voxels around a bubble for buoyancy (of 27; 2D: 7 of 9)";
    /// Count the voxels beyond the container as water in the isolation and
    /// buoyancy tests, so bubbles on the floor rise (false is the paper's
    /// rule).
    #[arg(long, num_args = 0..=1, default_missing_value = "true", help_heading = "Model", hide_short_help = true)]
    walls_are_water: Option<bool> = opt_flag, "true" fixed, "voxels beyond the container count as water (false: the paper's rule)";
    /// Let bubbles in the top layer of water voxels burst too (false is the
    /// paper's rule).
    #[arg(long, num_args = 0..=1, default_missing_value = "true", help_heading = "Model", hide_short_help = true)]
    burst_in_surface_water: Option<bool> = opt_flag, "true" fixed, "bubbles in the top water layer may burst (false: the paper's rule)";
    /// Keep each bubble's sphere clear of the container's floor and walls
    /// (false is the paper's rule: only the centre stays in).
    #[arg(long, num_args = 0..=1, default_missing_value = "true", help_heading = "Model", hide_short_help = true)]
    contact: Option<bool> = opt_flag, "true" fixed, "bubble spheres stay clear of the floor and walls (false: the paper's rule, centres only)";
    /// Bubbles and foam with no water within their radius plus half a voxel
    /// have escaped to the air and leave (false is the paper's rule, under
    /// which they hover by walls and overhangs).
    #[arg(long, num_args = 0..=1, default_missing_value = "true", help_heading = "Model", hide_short_help = true)]
    escape: Option<bool> = opt_flag, "true" fixed, "bubbles with no water within radius + half a voxel leave (false: the paper's rule)";
    /// Where bubbles are born: `trapped` (air that water cuts off from the open
    /// air, once, as bubbles holding its volume) or `paper` (every empty voxel
    /// under enough water, every frame: the paper's rule).
    #[arg(long, help_heading = "Model", hide_short_help = true)]
    emission: Option<EmissionChoice> = choice, "\"trapped\"" fixed, "where bubbles are born: \"trapped\" (air cut off by water, its volume kept) or \"paper\" (empty voxels under water, every frame)";
    /// Sub-grid entrainment: `off`, or `plunging` (falling water that
    /// plunges into the pool faster than the onset entrains air at the rate
    /// of a plunging-jet correlation, spread over the plume's depth; needs
    /// the cache's velocities).
    #[arg(long, help_heading = "Model", hide_short_help = true)]
    entrainment: Option<EntrainmentChoice> = choice, "\"off\"" fixed, "sub-grid entrainment: \"off\" or \"plunging\" (jets and crests entrain air by a correlation; needs velocities)";
    /// Onset velocity of entrainment, m/s (physical): water plunging slower
    /// than this, relative to the pool, entrains nothing.
    #[arg(long, allow_negative_numbers = true, help_heading = "Model", hide_short_help = true)]
    entrain_onset: Option<f32> = number, "1.0" fixed, "plunging: onset velocity, m/s (slower jets entrain nothing)";
    /// Radius of the sphere each water particle covers, file units: voxels
    /// it overlaps are water, for `--emission trapped` (default: half the
    /// particle spacing; 0 counts particle centres only).
    #[arg(long, allow_negative_numbers = true, help_heading = "Scene")]
    particle_radius: Option<f32> = number, "0.02" derived, "sphere each water particle covers, file units (default: spacing / 2)";
    /// Largest number of live bubbles (about 64 B each); births past it are
    /// not made, and their air is counted.
    #[arg(long, allow_negative_numbers = true, help_heading = "Bubbles")]
    max_bubbles: Option<usize> = whole, "1000000" fixed, "largest number of live bubbles (about 64 B each); the air of births past it is counted";
    /// Compute water velocity by finite differences between neighbouring
    /// frames, for caches without velocity (needs ids or a stable order).
    #[arg(long, help_heading = "Input")]
    derive_velocity: bool = flag, "false" derived, "velocity by finite differences between frames (needs ids or stable order)";
    /// Write VTK and PLY outputs as text.
    #[arg(long, help_heading = "Output")]
    ascii: bool = flag, "false" derived, "VTK and PLY outputs as text";
    /// Write binary PLY big-endian.
    #[arg(long, help_heading = "Output")]
    big_endian: bool = flag, "false" derived, "binary PLY outputs big-endian";
    /// Write per-frame statistics (emitted, culled, burst, alive, ms) to this CSV.
    #[arg(long, help_heading = "Output")]
    stats: Option<PathBuf> = path, "\"stats.csv\"" derived, "per-frame statistics CSV";
}

/// The text of `aerate config`: every key, commented out, with its meaning,
/// unit and default.
#[must_use]
pub fn default_config_text() -> String {
    let mut s = String::from(
        "# aerate run configuration. Every key is optional; command-line flags override\n\
         # this file. Uncomment what you want to set. Lengths are in file units (times\n\
         # `scale` gives metres), times in seconds.\n\n",
    );
    for k in KEYS {
        s.push_str(&format!(
            "# {}\n# {} = {}\n\n",
            k.summary, k.name, k.example
        ));
    }
    s
}

impl Settings {
    /// Reads a TOML config file. Relative paths in it (`input`, `output`,
    /// `stats`) are relative to the file's folder, so the file works from
    /// anywhere.
    ///
    /// # Errors
    /// Unreadable file, TOML syntax (with the line), unknown keys, wrong types.
    pub fn from_toml_file(path: &Path) -> Result<Self, SettingsError> {
        let in_file = |error| SettingsError::InFile {
            path: path.to_owned(),
            error: Box::new(error),
        };
        let text = std::fs::read_to_string(path)
            .map_err(|e| in_file(SettingsError::Read(e.to_string())))?;
        let mut s = Self::from_toml(&text).map_err(in_file)?;
        if let Some(base) = path.parent().filter(|b| !b.as_os_str().is_empty()) {
            let under = |p: &str| {
                if Path::new(p).is_relative() {
                    base.join(p).to_string_lossy().into_owned()
                } else {
                    p.to_owned()
                }
            };
            s.input = s.input.as_deref().map(under);
            s.output = s.output.as_deref().map(under);
            s.stats = s
                .stats
                .map(|p| if p.is_relative() { base.join(p) } else { p });
        }
        Ok(s)
    }

    /// Parses TOML text.
    ///
    /// # Errors
    /// TOML syntax (with the line), unknown keys, wrong types.
    pub fn from_toml(text: &str) -> Result<Self, SettingsError> {
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| SettingsError::Syntax(syntax_line(text, &e)))?;
        Self::from_table(&table)
    }

    /// The settings of a parsed TOML table (keys and values as in a config
    /// file; the Python module's keyword arguments come this way).
    ///
    /// # Errors
    /// Unknown keys (with the closest known one), wrong types.
    pub fn from_table(table: &toml::Table) -> Result<Self, SettingsError> {
        let mut s = Settings::default();
        for (key, value) in table {
            match s.set(key, value) {
                Some(result) => result?,
                None => {
                    let suggestion =
                        aerate_core::named::closest_of(key, KEYS.iter().map(|k| k.name));
                    return Err(SettingsError::UnknownKey {
                        key: key.clone(),
                        suggestion,
                    });
                }
            }
        }
        Ok(s)
    }
}

/// Parses `x,y,z` (three numbers).
///
/// # Errors
/// When it is not three finite numbers.
pub fn parse_vec3(what: &str, s: &str) -> Result<[f32; 3], SettingsError> {
    let v: Vec<f32> = s
        .split(',')
        .map(|t| t.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|_| {
            SettingsError::value(what, format!("{what} `{s}` must be three numbers x,y,z"))
        })?;
    match v.as_slice() {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok([*x, *y, *z]),
        _ => Err(SettingsError::value(
            what,
            format!("{what} `{s}` must be three finite numbers x,y,z"),
        )),
    }
}

/// A config file or a setting's value that cannot be used.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum SettingsError {
    /// The file cannot be read (the OS error's text).
    Read(String),
    /// Not TOML: the parser's message, with the line.
    Syntax(String),
    /// A key no setting has.
    UnknownKey {
        /// The key.
        key: String,
        /// The closest known key, if one is close.
        suggestion: Option<&'static str>,
    },
    /// A value of the wrong type or form.
    Value {
        /// The key or flag.
        key: String,
        /// What is wrong, naming the key.
        message: String,
    },
    /// One of the others, in a config file.
    InFile {
        /// The file.
        path: PathBuf,
        /// What is wrong in it.
        error: Box<SettingsError>,
    },
}

impl SettingsError {
    fn value(key: &str, message: String) -> Self {
        SettingsError::Value {
            key: key.to_owned(),
            message,
        }
    }
}

impl std::fmt::Display for SettingsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SettingsError::Read(e) | SettingsError::Syntax(e) => write!(f, "{e}"),
            SettingsError::UnknownKey {
                key,
                suggestion: Some(k),
            } => write!(f, "unknown key `{key}` (did you mean `{k}`?)"),
            SettingsError::UnknownKey {
                key,
                suggestion: None,
            } => write!(f, "unknown key `{key}` (`aerate config` lists them all)"),
            SettingsError::Value { message, .. } => write!(f, "{message}"),
            SettingsError::InFile { path, error } => write!(f, "{}: {error}", path.display()),
        }
    }
}

impl std::error::Error for SettingsError {}

#[cfg(test)]
mod tests;
