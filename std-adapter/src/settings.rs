//! Settings of `aerate run`: one list of every option, used for the command
//! line flags, the `--config` TOML file and `aerate config`.
//!
//! A value comes from the flag if given, else from the file, else from the
//! default (many defaults are derived from the water: cell size and radii
//! from the measured particle spacing, the container from its bounds).

use std::path::PathBuf;

use clap::Args;

/// Every option of `aerate run`. All are optional here: unset ones fall
/// back to the config file, then to the defaults.
#[derive(Clone, Debug, Default, Args)]
pub struct Settings {
    /// Input water: a file or a pattern (`fluid_####.bgeo`, `f_%04d.vtk`,
    /// `f.$F4.ply`, `ParticleData_Fluid_{}.bgeo`).
    #[arg(short, long)]
    pub input: Option<String>,
    /// Output bubbles: a pattern with a frame placeholder; the extension
    /// picks the format.
    #[arg(short, long)]
    pub output: Option<String>,
    /// Frames to process: `A-B`, `A-`, `-B` or `A` (default: all).
    #[arg(long)]
    pub frames: Option<String>,
    /// Frames per second of the input; frame number / fps gives the time (default 24).
    #[arg(long)]
    pub fps: Option<f32>,
    /// Seed of every random decision (default 0).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Threads for binning the water (default: one per core). Results do not
    /// depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Up axis: y (Maya, Houdini) or z (Blender) (default y).
    #[arg(long)]
    pub up: Option<String>,
    /// Container: `auto` (the water's bounds, sampled over 16 frames of the
    /// sequence and padded by half a particle spacing), `none` (unbounded), or `x0,y0,z0,x1,y1,z1` in
    /// file units (default auto).
    #[arg(long)]
    pub bounds: Option<String>,
    /// Container shape within the bounds: `box`, or `cylinder` (the
    /// cylinder about the up axis inscribed in the bounds: a glass or a
    /// jar) (default box).
    #[arg(long)]
    pub shape: Option<String>,
    /// Bubble motion: `physical` (rise speed from the radius by published
    /// correlations for air in water, relaxed toward at a rate; positions
    /// must be in metres, see --scale) or `paper` (water velocity plus
    /// buoyancy times radius) (default physical).
    #[arg(long)]
    pub motion: Option<String>,
    /// Water purity for `physical` motion: `contaminated` (tap, sea) or
    /// `clean` (small bubbles rise up to 3x faster) (default contaminated).
    #[arg(long)]
    pub purity: Option<String>,
    /// Run the 2D variant of the method (3x3 neighbourhoods) in the plane of
    /// the first horizontal axis and up.
    #[arg(long = "2d")]
    pub two_d: bool,
    /// File units per metre are 1/scale: positions and velocities are
    /// multiplied by this on reading (0.01 for centimetres) and divided on
    /// writing (default 1).
    #[arg(long)]
    pub scale: Option<f32>,
    /// Voxel edge in file units (default: twice the measured particle spacing).
    #[arg(long)]
    pub cell_size: Option<f32>,
    /// A voxel corner, `x,y,z` in file units (default 0,0,0).
    #[arg(long)]
    pub grid_origin: Option<String>,
    /// Smallest radius of a new bubble, file units (default: spacing / 4).
    #[arg(long)]
    pub radius_min: Option<f32>,
    /// Largest radius of a new bubble, file units (default: the spacing).
    #[arg(long)]
    pub radius_max: Option<f32>,
    /// How new radii are drawn: `uniform` (the paper's) or `lognormal` (many
    /// small bubbles, few large) (default uniform).
    #[arg(long)]
    pub radius_distribution: Option<String>,
    /// Median radius of `lognormal`, file units (default: the geometric mean
    /// of radius-min and radius-max).
    #[arg(long)]
    pub radius_median: Option<f32>,
    /// Standard deviation of ln(radius) for `lognormal` (default: a quarter
    /// of ln(radius-max / radius-min)).
    #[arg(long)]
    pub radius_sigma: Option<f32>,
    /// Merge overlapping bubbles (summed volume, momentum kept) (default false).
    #[arg(long)]
    pub merge: Option<bool>,
    /// Interpolate the water velocity trilinearly between voxel centres
    /// (default false).
    #[arg(long)]
    pub interpolate_velocity: Option<bool>,
    /// Bubbles that burst at the surface become foam points that ride the
    /// water and age out (`type` = 1 in the output) (default false).
    #[arg(long)]
    pub foam: Option<bool>,
    /// Life of a foam point, seconds (default 2).
    #[arg(long)]
    pub foam_lifetime: Option<f32>,
    /// Water voxels of the layer above an empty voxel that trap air (default 6 of 9; 2D: 2 of 3).
    #[arg(long)]
    pub emit_water_above_min: Option<u32>,
    /// Dry voxels of the block around a bubble that make it isolated (default 20 of 27; 2D: 7 of 9).
    #[arg(long)]
    pub isolated_dry_min: Option<u32>,
    /// Dry voxels above a bubble for it to be at the surface (default 6 of 9; 2D: 2 of 3).
    #[arg(long)]
    pub surface_dry_above_min: Option<u32>,
    /// Water voxels below a bubble for it to be at the surface (default 6 of 9; 2D: 2 of 3).
    #[arg(long)]
    pub surface_water_below_min: Option<u32>,
    /// Burst rate at the surface of a radius_max bubble, 1/s, proportional to radius (default 10).
    #[arg(long)]
    pub burst_rate: Option<f32>,
    /// Rise speed per unit of radius, 1/s (default 10).
    #[arg(long)]
    pub buoyancy: Option<f32>,
    /// Water voxels around a bubble for buoyancy to act (default 20 of 27; 2D: 7 of 9).
    #[arg(long)]
    pub buoyancy_water_min: Option<u32>,
    /// Count the voxels beyond the container as water in the isolation and
    /// buoyancy tests, so bubbles on the floor rise (default true; false is
    /// the paper's rule).
    #[arg(long)]
    pub walls_are_water: Option<bool>,
    /// Let bubbles in the top layer of water voxels burst too (default true;
    /// false is the paper's rule).
    #[arg(long)]
    pub burst_in_surface_water: Option<bool>,
    /// Largest number of live bubbles (default unlimited).
    #[arg(long)]
    pub max_bubbles: Option<usize>,
    /// Compute water velocity by finite differences between neighbouring
    /// frames, for caches without velocity (needs ids or a stable order).
    #[arg(long)]
    pub derive_velocity: bool,
    /// Write VTK and PLY outputs as text.
    #[arg(long)]
    pub ascii: bool,
    /// Write binary PLY big-endian.
    #[arg(long)]
    pub big_endian: bool,
    /// Write per-frame statistics (emitted, culled, burst, alive, ms) to this CSV.
    #[arg(long)]
    pub stats: Option<PathBuf>,
}

/// One line of `aerate config`: key, default shown, meaning and unit.
const DOC: [(&str, &str, &str); 37] = [
    (
        "input",
        "\"sim/fluid_####.bgeo\"",
        "input water: file or pattern (####, %04d, $F4, {})",
    ),
    (
        "output",
        "\"out/bubbles_####.bgeo\"",
        "output bubbles: pattern; the extension picks the format",
    ),
    (
        "frames",
        "\"1-100\"",
        "frames to process: A-B, A-, -B or A (default: all)",
    ),
    (
        "fps",
        "24",
        "frames per second of the input (frame / fps = time, s)",
    ),
    ("seed", "0", "seed of every random decision"),
    (
        "threads",
        "0",
        "threads for binning (0: one per core); results do not depend on it",
    ),
    (
        "up",
        "\"y\"",
        "up axis: \"y\" (Maya, Houdini) or \"z\" (Blender)",
    ),
    (
        "bounds",
        "\"auto\"",
        "container: \"auto\", \"none\" or \"x0,y0,z0,x1,y1,z1\" (file units)",
    ),
    (
        "motion",
        "\"physical\"",
        "bubble motion: \"physical\" (rise speed from radius, SI units) or \"paper\" (buoyancy * radius)",
    ),
    (
        "purity",
        "\"contaminated\"",
        "water purity for physical motion: \"contaminated\" or \"clean\"",
    ),
    (
        "shape",
        "\"box\"",
        "container shape: \"box\" or \"cylinder\" (about the up axis, inscribed in the bounds)",
    ),
    (
        "two_d",
        "false",
        "2D method: 3x3 neighbourhoods in the vertical plane",
    ),
    (
        "scale",
        "1.0",
        "metres per file unit (0.01 for centimetres)",
    ),
    (
        "cell_size",
        "0.08",
        "voxel edge, file units (default: 2 x measured particle spacing)",
    ),
    ("grid_origin", "\"0,0,0\"", "a voxel corner, file units"),
    (
        "radius_min",
        "0.01",
        "smallest new bubble radius, file units (default: spacing / 4)",
    ),
    (
        "radius_max",
        "0.04",
        "largest new bubble radius, file units (default: spacing)",
    ),
    (
        "radius_distribution",
        "\"uniform\"",
        "how new radii are drawn: \"uniform\" or \"lognormal\" (many small, few large)",
    ),
    (
        "radius_median",
        "0.02",
        "lognormal median radius, file units (default: sqrt(radius_min * radius_max))",
    ),
    (
        "radius_sigma",
        "0.35",
        "lognormal standard deviation of ln(radius) (default: ln(radius_max / radius_min) / 4)",
    ),
    (
        "merge",
        "false",
        "merge overlapping bubbles: summed volume, momentum kept",
    ),
    (
        "interpolate_velocity",
        "false",
        "trilinear water velocity between voxel centres",
    ),
    (
        "foam",
        "false",
        "bursting bubbles become foam points (type = 1) that ride the surface",
    ),
    ("foam_lifetime", "2.0", "life of a foam point, s"),
    (
        "emit_water_above_min",
        "6",
        "water voxels above an empty voxel that trap air (of 9; 2D: 2 of 3)",
    ),
    (
        "isolated_dry_min",
        "20",
        "dry voxels around a bubble that make it isolated (of 27; 2D: 7 of 9)",
    ),
    (
        "surface_dry_above_min",
        "6",
        "dry voxels above a bubble at the surface (of 9; 2D: 2 of 3)",
    ),
    (
        "surface_water_below_min",
        "6",
        "water voxels below a bubble at the surface (of 9; 2D: 2 of 3)",
    ),
    (
        "burst_rate",
        "10.0",
        "burst rate at the surface of a radius_max bubble, 1/s (proportional to radius)",
    ),
    ("buoyancy", "10.0", "rise speed per unit of radius, 1/s"),
    (
        "buoyancy_water_min",
        "20",
        "water voxels around a bubble for buoyancy (of 27; 2D: 7 of 9)",
    ),
    (
        "walls_are_water",
        "true",
        "voxels beyond the container count as water (false: the paper's rule)",
    ),
    (
        "burst_in_surface_water",
        "true",
        "bubbles in the top water layer may burst (false: the paper's rule)",
    ),
    (
        "max_bubbles",
        "1000000",
        "largest number of live bubbles (default unlimited)",
    ),
    (
        "derive_velocity",
        "false",
        "velocity by finite differences between frames (needs ids or stable order)",
    ),
    ("ascii", "false", "VTK and PLY outputs as text"),
    ("stats", "\"stats.csv\"", "per-frame statistics CSV"),
];

/// The text of `aerate config`: every key, commented out, with its meaning,
/// unit and default.
#[must_use]
pub fn default_config_text() -> String {
    let mut s = String::from(
        "# aerate run configuration. Every key is optional; command-line flags override\n\
         # this file. Uncomment what you want to set. Lengths are in file units (times\n\
         # `scale` gives metres), times in seconds.\n\n",
    );
    for (key, value, doc) in DOC {
        s.push_str(&format!("# {doc}\n# {key} = {value}\n\n"));
    }
    s.push_str("# big_endian = false   # binary PLY outputs big-endian\n");
    s
}

fn want<T>(key: &str, v: Option<T>, ty: &str) -> Result<T, String> {
    v.ok_or_else(|| format!("`{key}` must be {ty}"))
}

impl Settings {
    /// Reads a TOML config file.
    ///
    /// # Errors
    /// Unreadable file, TOML syntax (with the line), unknown keys, wrong types.
    pub fn from_toml_file(path: &std::path::Path) -> Result<Self, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        Self::from_toml(&text).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// Parses TOML text.
    ///
    /// # Errors
    /// TOML syntax (with the line), unknown keys, wrong types.
    pub fn from_toml(text: &str) -> Result<Self, String> {
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| e.to_string().trim().replace('\n', " "))?;
        let mut s = Settings::default();
        for (key, value) in &table {
            let str_ = || want(key, value.as_str().map(str::to_owned), "a string");
            let float = || {
                want(
                    key,
                    value
                        .as_float()
                        .or_else(|| value.as_integer().map(|i| i as f64)),
                    "a number",
                )
                .map(|f| f as f32)
            };
            let uint = || {
                want(
                    key,
                    value.as_integer().filter(|i| *i >= 0),
                    "a whole number >= 0",
                )
            };
            let boolean = || want(key, value.as_bool(), "true or false");
            match key.as_str() {
                "input" => s.input = Some(str_()?),
                "output" => s.output = Some(str_()?),
                "frames" => s.frames = Some(str_().or_else(|_| uint().map(|i| i.to_string()))?),
                "fps" => s.fps = Some(float()?),
                "seed" => s.seed = Some(uint()? as u64),
                "threads" => s.threads = Some(uint()? as usize),
                "up" => s.up = Some(str_()?),
                "bounds" => s.bounds = Some(str_()?),
                "shape" => s.shape = Some(str_()?),
                "motion" => s.motion = Some(str_()?),
                "purity" => s.purity = Some(str_()?),
                "two_d" => s.two_d = boolean()?,
                "scale" => s.scale = Some(float()?),
                "cell_size" => s.cell_size = Some(float()?),
                "grid_origin" => s.grid_origin = Some(str_()?),
                "radius_min" => s.radius_min = Some(float()?),
                "radius_max" => s.radius_max = Some(float()?),
                "radius_distribution" => s.radius_distribution = Some(str_()?),
                "radius_median" => s.radius_median = Some(float()?),
                "radius_sigma" => s.radius_sigma = Some(float()?),
                "merge" => s.merge = Some(boolean()?),
                "interpolate_velocity" => s.interpolate_velocity = Some(boolean()?),
                "foam" => s.foam = Some(boolean()?),
                "foam_lifetime" => s.foam_lifetime = Some(float()?),
                "emit_water_above_min" => s.emit_water_above_min = Some(uint()? as u32),
                "isolated_dry_min" => s.isolated_dry_min = Some(uint()? as u32),
                "surface_dry_above_min" => s.surface_dry_above_min = Some(uint()? as u32),
                "surface_water_below_min" => s.surface_water_below_min = Some(uint()? as u32),
                "burst_rate" => s.burst_rate = Some(float()?),
                "buoyancy" => s.buoyancy = Some(float()?),
                "buoyancy_water_min" => s.buoyancy_water_min = Some(uint()? as u32),
                "max_bubbles" => s.max_bubbles = Some(uint()? as usize),
                "walls_are_water" => s.walls_are_water = Some(boolean()?),
                "burst_in_surface_water" => s.burst_in_surface_water = Some(boolean()?),
                "derive_velocity" => s.derive_velocity = boolean()?,
                "ascii" => s.ascii = boolean()?,
                "big_endian" => s.big_endian = boolean()?,
                "stats" => s.stats = Some(PathBuf::from(str_()?)),
                other => {
                    let close = DOC.iter().map(|d| d.0).chain(["big_endian"]).find(|k| {
                        edit_distance(k, other) <= 2 || k.contains(other) || other.contains(k)
                    });
                    return Err(match close {
                        Some(k) => format!("unknown key `{other}` (did you mean `{k}`?)"),
                        None => format!("unknown key `{other}` (`aerate config` lists them all)"),
                    });
                }
            }
        }
        Ok(s)
    }

    /// These settings where set, else `base`'s (flags over the file).
    #[must_use]
    pub fn over(self, base: Settings) -> Settings {
        Settings {
            input: self.input.or(base.input),
            output: self.output.or(base.output),
            frames: self.frames.or(base.frames),
            fps: self.fps.or(base.fps),
            seed: self.seed.or(base.seed),
            threads: self.threads.or(base.threads),
            up: self.up.or(base.up),
            shape: self.shape.or(base.shape),
            motion: self.motion.or(base.motion),
            purity: self.purity.or(base.purity),
            bounds: self.bounds.or(base.bounds),
            two_d: self.two_d || base.two_d,
            scale: self.scale.or(base.scale),
            cell_size: self.cell_size.or(base.cell_size),
            grid_origin: self.grid_origin.or(base.grid_origin),
            radius_min: self.radius_min.or(base.radius_min),
            radius_max: self.radius_max.or(base.radius_max),
            radius_distribution: self.radius_distribution.or(base.radius_distribution),
            radius_median: self.radius_median.or(base.radius_median),
            radius_sigma: self.radius_sigma.or(base.radius_sigma),
            merge: self.merge.or(base.merge),
            interpolate_velocity: self.interpolate_velocity.or(base.interpolate_velocity),
            foam: self.foam.or(base.foam),
            foam_lifetime: self.foam_lifetime.or(base.foam_lifetime),
            emit_water_above_min: self.emit_water_above_min.or(base.emit_water_above_min),
            isolated_dry_min: self.isolated_dry_min.or(base.isolated_dry_min),
            surface_dry_above_min: self.surface_dry_above_min.or(base.surface_dry_above_min),
            surface_water_below_min: self
                .surface_water_below_min
                .or(base.surface_water_below_min),
            burst_rate: self.burst_rate.or(base.burst_rate),
            buoyancy: self.buoyancy.or(base.buoyancy),
            buoyancy_water_min: self.buoyancy_water_min.or(base.buoyancy_water_min),
            max_bubbles: self.max_bubbles.or(base.max_bubbles),
            walls_are_water: self.walls_are_water.or(base.walls_are_water),
            burst_in_surface_water: self.burst_in_surface_water.or(base.burst_in_surface_water),
            derive_velocity: self.derive_velocity || base.derive_velocity,
            ascii: self.ascii || base.ascii,
            big_endian: self.big_endian || base.big_endian,
            stats: self.stats.or(base.stats),
        }
    }
}

/// Levenshtein distance, for "did you mean" hints.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// Parses `x,y,z` (three numbers).
///
/// # Errors
/// When it is not three finite numbers.
pub fn parse_vec3(what: &str, s: &str) -> Result<[f32; 3], String> {
    let v: Vec<f32> = s
        .split(',')
        .map(|t| t.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("{what} `{s}` must be three numbers x,y,z"))?;
    match v.as_slice() {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok([*x, *y, *z]),
        _ => Err(format!("{what} `{s}` must be three finite numbers x,y,z")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_printed_default_file_parses_once_uncommented() {
        let text: String = default_config_text()
            .lines()
            .filter_map(|l| l.strip_prefix("# "))
            .filter(|l| {
                l.split_once(" = ")
                    .is_some_and(|(k, _)| k.chars().all(|c| c.is_ascii_lowercase() || c == '_'))
            })
            .map(|l| format!("{}\n", l.split("   #").next().unwrap_or(l)))
            .collect();
        let s = Settings::from_toml(&text).unwrap();
        assert_eq!(s.cell_size, Some(0.08));
        assert_eq!(s.input.as_deref(), Some("sim/fluid_####.bgeo"));
        assert!(!s.two_d);
    }

    #[test]
    fn flags_override_the_file_and_bad_keys_are_named() {
        let file = Settings::from_toml("seed = 3\nfps = 25\ncell_size = 0.1").unwrap();
        let flags = Settings {
            seed: Some(9),
            ..Settings::default()
        };
        let s = flags.over(file);
        assert_eq!(
            (s.seed, s.fps, s.cell_size),
            (Some(9), Some(25.0), Some(0.1))
        );
        let e = Settings::from_toml("cell = 0.1").unwrap_err();
        assert!(e.contains("cell_size"), "{e}");
        let e = Settings::from_toml("seed = \"x\"").unwrap_err();
        assert!(e.contains("seed"), "{e}");
        let e = Settings::from_toml("seed = ").unwrap_err();
        assert!(e.contains("line 1"), "{e}");
    }
}
