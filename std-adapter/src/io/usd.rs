//! OpenUSD text (`.usda`): a cloud as one `Points` prim, the file's stage
//! metadata saying its up axis, its metres a unit and its frame rate.
//!
//! The prim is `/bubbles` (the stage's default prim), holding the schema's
//! own attributes where the cloud has them: `points`, `velocities` (from a
//! 3-float `velocity` or `v`), `widths` (twice a `radius` or `pscale`) and
//! `ids` (`int64[]`, from `id`), plus `extent` (the spheres' box, which
//! renderers cull by). Every other attribute is a vertex primvar of its
//! type: `float[]`, `float3[]` or `int[]`. Values are at the default time:
//! a frame's file holds its frame, and its stage's start and end time code
//! are that frame, so a stage that loads the files per frame (Houdini's
//! Sublayer or File node with `$F`, Omniverse) has every time code it
//! needs. The layout is the `UsdGeomPoints` schema's
//! (<https://openusd.org/release/api/class_usd_geom_points.html>).

use std::io::Write as _;
use std::path::{Path, PathBuf};

use super::{Attribute, EncodeError, IoError, PointCloud, Values};

/// What a stage says besides the points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stage {
    /// `Z` up (Blender) rather than `Y` (Houdini, Maya, USD's default).
    pub z_up: bool,
    /// Metres in one file unit (`--scale`).
    pub meters_per_unit: f64,
    /// Frames per second: the stage's `timeCodesPerSecond`.
    pub fps: f64,
    /// The frame this file holds: its start and end time code.
    pub frame: i64,
}

impl Default for Stage {
    /// Y up, metres, 24 frames per second, frame 1.
    fn default() -> Self {
        Self {
            z_up: false,
            meters_per_unit: 1.0,
            fps: 24.0,
            frame: 1,
        }
    }
}

/// The prim's name, the stage's default prim.
pub const PRIM: &str = "bubbles";

/// Where each cloud attribute goes in the prim.
enum Slot {
    Velocities,
    Widths,
    Ids,
    Primvar,
}

/// The slot of attribute `a`, once each: the first velocity, radius and id
/// take the schema's attributes, the rest are primvars.
fn slot(a: &Attribute, taken: &mut [bool; 3]) -> Slot {
    let float = matches!(a.values, Values::Float(_));
    let mut take = |k: usize, s: Slot| {
        if taken[k] {
            Slot::Primvar
        } else {
            taken[k] = true;
            s
        }
    };
    match (a.name.as_str(), a.components, float) {
        ("velocity" | "v" | "velocities", 3, true) => take(0, Slot::Velocities),
        ("radius" | "pscale", 1, true) => take(1, Slot::Widths),
        ("id" | "ids", 1, false) => take(2, Slot::Ids),
        _ => Slot::Primvar,
    }
}

/// The cloud's attributes with their slots ([`slot`]), in order; the same
/// every time, so each pass of the encoder asks again instead of keeping
/// them (no allocation a frame).
fn slotted(cloud: &PointCloud) -> impl Iterator<Item = (&Attribute, Slot)> {
    let mut taken = [false; 3];
    cloud
        .attributes
        .iter()
        .map(move |a| (a, slot(a, &mut taken)))
}

/// Whether `name` is a USD identifier (a primvar's name must be).
fn identifier(name: &str) -> bool {
    let mut c = name.chars();
    c.next()
        .is_some_and(|f| f.is_ascii_alphabetic() || f == '_')
        && c.all(|ch| ch.is_ascii_alphanumeric() || ch == '_')
}

/// Writes `x` as USD reads it back to the same f32: the shortest
/// round-trip digits, `inf`, `-inf` or `nan`.
fn float(out: &mut Vec<u8>, x: f32) {
    if x.is_finite() {
        let _ = write!(out, "{x:?}");
    } else if x.is_nan() {
        out.extend_from_slice(b"nan");
    } else if x > 0.0 {
        out.extend_from_slice(b"inf");
    } else {
        out.extend_from_slice(b"-inf");
    }
}

/// Writes `[a, b, ...]` of `n` items, each by `item(out, i)`.
fn array(out: &mut Vec<u8>, n: usize, mut item: impl FnMut(&mut Vec<u8>, usize)) {
    out.push(b'[');
    for i in 0..n {
        if i > 0 {
            out.extend_from_slice(b", ");
        }
        item(out, i);
    }
    out.push(b']');
}

/// Writes `(x, y, z)`.
fn tuple(out: &mut Vec<u8>, v: &[f32]) {
    out.push(b'(');
    for (k, &x) in v.iter().enumerate() {
        if k > 0 {
            out.extend_from_slice(b", ");
        }
        float(out, x);
    }
    out.push(b')');
}

/// Writes the stage's metadata for frames `first` to `last`, and opens the
/// prim.
fn header(out: &mut Vec<u8>, stage: &Stage, (first, last): (i64, i64)) {
    let _ = write!(
        out,
        "#usda 1.0\n(\n    defaultPrim = \"{PRIM}\"\n    doc = \"aerate bubbles, "
    );
    let _ = if first == last {
        write!(out, "frame {first}")
    } else {
        write!(out, "frames {first} to {last}")
    };
    let _ = write!(
        out,
        "\"\n    endTimeCode = {last}\n    metersPerUnit = {mpu:?}\n    startTimeCode = {first}\n    timeCodesPerSecond = {fps:?}\n    upAxis = \"{up}\"\n)\n\ndef Points \"{PRIM}\"\n{{\n",
        mpu = stage.meters_per_unit,
        fps = stage.fps,
        up = if stage.z_up { "Z" } else { "Y" },
    );
}

/// Encodes `cloud` as a `.usda` stage into `out` (cleared first).
///
/// # Errors
/// A primvar whose name is not a USD identifier, or an integer primvar
/// beyond 32 bits (ids are 64-bit).
pub fn encode_into(
    cloud: &PointCloud,
    stage: &Stage,
    out: &mut Vec<u8>,
) -> Result<(), EncodeError> {
    out.clear();
    let n = cloud.len();
    for (a, s) in slotted(cloud) {
        if !matches!(s, Slot::Primvar) {
            continue;
        }
        if !identifier(&a.name) {
            return Err(EncodeError::attribute(
                &a.name,
                "is not a USD identifier (letters, digits and _)",
            ));
        }
        if let Values::Int(v) = &a.values
            && let Some(&big) = v.iter().find(|&&x| i32::try_from(x).is_err())
        {
            return Err(EncodeError::IntTooWide {
                attribute: a.name.clone(),
                value: big,
            });
        }
    }
    out.reserve(n * 96 + 512);
    header(out, stage, (stage.frame, stage.frame));
    // The spheres' box: the points grown by their radii (0 without any).
    let radius = slotted(cloud)
        .find(|(_, s)| matches!(s, Slot::Widths))
        .and_then(|(a, _)| match &a.values {
            Values::Float(r) => Some(r.as_slice()),
            Values::Int(_) => None,
        });
    if n > 0 {
        let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
        for (i, p) in cloud.positions.iter().enumerate() {
            let r = radius.map_or(0.0, |r| r[i].abs());
            for k in 0..3 {
                lo[k] = lo[k].min(p[k] - r);
                hi[k] = hi[k].max(p[k] + r);
            }
        }
        out.extend_from_slice(b"    float3[] extent = [");
        tuple(out, &lo);
        out.extend_from_slice(b", ");
        tuple(out, &hi);
        out.extend_from_slice(b"]\n");
    }
    out.extend_from_slice(b"    point3f[] points = ");
    array(out, n, |out, i| tuple(out, &cloud.positions[i]));
    out.push(b'\n');
    for (a, s) in slotted(cloud) {
        let k = a.components;
        match (s, &a.values) {
            (Slot::Velocities, Values::Float(v)) => {
                out.extend_from_slice(b"    vector3f[] velocities = ");
                array(out, n, |out, i| tuple(out, &v[3 * i..3 * i + 3]));
                out.push(b'\n');
            }
            (Slot::Widths, Values::Float(r)) => {
                out.extend_from_slice(b"    float[] widths = ");
                array(out, n, |out, i| float(out, 2.0 * r[i]));
                out.extend_from_slice(b" (\n        interpolation = \"vertex\"\n    )\n");
            }
            (Slot::Ids, Values::Int(v)) => {
                out.extend_from_slice(b"    int64[] ids = ");
                array(out, n, |out, i| {
                    let _ = write!(out, "{}", v[i]);
                });
                out.push(b'\n');
            }
            (_, values) => primvar(out, a, k, values, n),
        }
    }
    out.extend_from_slice(b"}\n");
    Ok(())
}

/// Writes attribute `a` as a vertex primvar.
fn primvar(out: &mut Vec<u8>, a: &Attribute, k: usize, values: &Values, n: usize) {
    let scalar = k == 1;
    // More components than a USD tuple: a flat array of them all.
    let flat = !scalar && k > 4;
    let base = if matches!(values, Values::Float(_)) {
        "float"
    } else {
        "int"
    };
    let _ = if scalar || flat {
        write!(out, "    {base}[] primvars:{} = ", a.name)
    } else {
        write!(out, "    {base}{k}[] primvars:{} = ", a.name)
    };
    let count = if flat { n * k } else { n };
    array(out, count, |out, i| match values {
        Values::Float(v) if scalar || flat => float(out, v[i]),
        Values::Float(v) => tuple(out, &v[k * i..k * i + k]),
        Values::Int(v) if scalar || flat => {
            let _ = write!(out, "{}", v[i]);
        }
        Values::Int(v) => {
            out.push(b'(');
            for (j, x) in v[k * i..k * i + k].iter().enumerate() {
                if j > 0 {
                    out.extend_from_slice(b", ");
                }
                let _ = write!(out, "{x}");
            }
            out.push(b')');
        }
    });
    out.extend_from_slice(b" (\n        interpolation = \"vertex\"");
    if flat {
        let _ = write!(out, "\n        elementSize = {k}");
    }
    out.extend_from_slice(b"\n    )\n");
}

/// One attribute of the joined stage: its declaration (`float[] widths`),
/// its metadata lines (`interpolation = "vertex"`), and the column file its
/// time samples gather in.
struct Column {
    decl: String,
    meta: Vec<String>,
    path: PathBuf,
    file: std::io::BufWriter<std::fs::File>,
}

/// The attributes of one frame's stage ([`encode_into`]'s layout): each
/// declaration, value and metadata lines, in order.
fn attributes(text: &str) -> Option<Vec<(&str, &str, Vec<&str>)>> {
    let body = text.split_once(&format!("def Points \"{PRIM}\"\n{{\n"))?.1;
    let mut lines = body.lines();
    let mut found = Vec::new();
    while let Some(line) = lines.next() {
        if line == "}" {
            return Some(found);
        }
        let (decl, rest) = line.strip_prefix("    ")?.split_once(" = ")?;
        let mut meta = Vec::new();
        let value = match rest.strip_suffix(" (") {
            Some(value) => {
                loop {
                    let m = lines.next()?;
                    if m == "    )" {
                        break;
                    }
                    meta.push(m.strip_prefix("        ")?);
                }
                value
            }
            None => rest,
        };
        found.push((decl, value, meta));
    }
    None
}

/// Joins frames' stages (files [`encode_into`] wrote, in frame order) into
/// one stage at `to`, each attribute time-sampled at the frames: its
/// start and end time codes are the first and last frame, the rest of its
/// metadata is `stage`'s. The samples gather in a column file an attribute
/// beside `to` (each frame read once), then go into `to` in turn, written
/// atomically; the columns are removed. Memory stays one frame's file.
///
/// # Errors
/// A frame that cannot be read or is not in [`encode_into`]'s layout, or
/// `to` or its columns cannot be written; `to` is left as it was.
pub fn assemble(frames: &[(i64, PathBuf)], stage: &Stage, to: &Path) -> Result<(), IoError> {
    let fail = |path: &Path, message: String| IoError {
        path: path.to_owned(),
        at: None,
        message,
    };
    let name = to
        .file_name()
        .ok_or_else(|| fail(to, "not a file name".into()))?
        .to_string_lossy()
        .into_owned();
    let mut columns: Vec<Column> = Vec::new();
    let result = (|| {
        for (frame, path) in frames {
            let text = std::fs::read_to_string(path)
                .map_err(|e| fail(path, format!("frame {frame}: cannot read: {e}")))?;
            let found = attributes(&text).ok_or_else(|| {
                fail(
                    path,
                    format!("frame {frame}: not a stage aerate wrote (no `def Points \"{PRIM}\"` prim of attributes)"),
                )
            })?;
            for (decl, value, meta) in found {
                let k = match columns.iter().position(|c| c.decl == decl) {
                    Some(k) => k,
                    None => {
                        let path = to.with_file_name(format!(
                            ".{name}.column-{}-{}",
                            std::process::id(),
                            columns.len()
                        ));
                        let file = std::fs::File::create(&path)
                            .map_err(|e| fail(&path, format!("cannot write: {e}")))?;
                        columns.push(Column {
                            decl: decl.to_owned(),
                            meta: meta.iter().map(|m| (*m).to_owned()).collect(),
                            path,
                            file: std::io::BufWriter::new(file),
                        });
                        columns.len() - 1
                    }
                };
                let c = &mut columns[k];
                writeln!(c.file, "        {frame}: {value},")
                    .map_err(|e| fail(&c.path, format!("cannot write: {e}")))?;
            }
        }
        let first = frames.first().map_or(stage.frame, |f| f.0);
        let last = frames.last().map_or(stage.frame, |f| f.0);
        let mut head = Vec::new();
        header(&mut head, stage, (first, last));
        let mut pending = super::write_pending(to, &head)?;
        for c in &mut columns {
            c.file
                .flush()
                .map_err(|e| fail(&c.path, format!("cannot write: {e}")))?;
            let mut text = String::new();
            if !c.meta.is_empty() {
                text.push_str(&format!("    {} (\n", c.decl));
                for m in &c.meta {
                    text.push_str(&format!("        {m}\n"));
                }
                text.push_str("    )\n");
            }
            text.push_str(&format!("    {}.timeSamples = {{\n", c.decl));
            pending.append(text.as_bytes())?;
            let mut column = std::fs::File::open(&c.path)
                .map_err(|e| fail(&c.path, format!("cannot read: {e}")))?;
            let mut buf = vec![0u8; 1 << 20];
            loop {
                let n = std::io::Read::read(&mut column, &mut buf)
                    .map_err(|e| fail(&c.path, format!("cannot read: {e}")))?;
                if n == 0 {
                    break;
                }
                pending.append(&buf[..n])?;
            }
            pending.append(b"    }\n")?;
        }
        pending.append(b"}\n")?;
        pending.commit()
    })();
    for c in columns {
        drop(c.file);
        let _ = std::fs::remove_file(&c.path);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cloud() -> PointCloud {
        PointCloud {
            positions: vec![[0.0, 1.0, 2.0], [0.5, -0.25, 1e-7]],
            attributes: vec![
                Attribute {
                    name: "v".into(),
                    components: 3,
                    values: Values::Float(vec![1.0, 2.0, 3.0, -1.0, 0.0, 0.1]),
                },
                Attribute {
                    name: "pscale".into(),
                    components: 1,
                    values: Values::Float(vec![0.25, 0.5]),
                },
                Attribute {
                    name: "id".into(),
                    components: 1,
                    values: Values::Int(vec![7, 1 << 40]),
                },
                Attribute {
                    name: "type".into(),
                    components: 1,
                    values: Values::Int(vec![0, 1]),
                },
                Attribute {
                    name: "tint".into(),
                    components: 3,
                    values: Values::Float(vec![1.0, 0.5, 0.0, 0.0, 0.25, 1.0]),
                },
                Attribute {
                    name: "w5".into(),
                    components: 5,
                    values: Values::Int((1..=10).collect()),
                },
            ],
        }
    }

    #[test]
    fn a_cloud_is_a_points_prim_with_the_stage_it_was_made_in() {
        let mut out = Vec::new();
        let stage = Stage {
            z_up: true,
            meters_per_unit: 0.01,
            fps: 25.0,
            frame: 12,
        };
        encode_into(&cloud(), &stage, &mut out).unwrap();
        let s = String::from_utf8(out).unwrap();
        for line in [
            "#usda 1.0",
            "    defaultPrim = \"bubbles\"",
            "    upAxis = \"Z\"",
            "    metersPerUnit = 0.01",
            "    timeCodesPerSecond = 25.0",
            "    startTimeCode = 12",
            "    endTimeCode = 12",
            "def Points \"bubbles\"",
            "    point3f[] points = [(0.0, 1.0, 2.0), (0.5, -0.25, 1e-7)]",
            "    vector3f[] velocities = [(1.0, 2.0, 3.0), (-1.0, 0.0, 0.1)]",
            "    float[] widths = [0.5, 1.0] (",
            "    int64[] ids = [7, 1099511627776]",
            "    int[] primvars:type = [0, 1] (",
            "    float3[] primvars:tint = [(1.0, 0.5, 0.0), (0.0, 0.25, 1.0)] (",
            "    int[] primvars:w5 = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10] (",
            "        elementSize = 5",
            "    float3[] extent = [(-0.25, -0.75, -0.4999999), (1.0, 1.25, 2.25)]",
        ] {
            assert!(s.lines().any(|l| l == line), "{line:?} not in\n{s}");
        }
    }

    #[test]
    fn names_and_integers_usd_cannot_hold_are_refused() {
        let mut c = cloud();
        c.attributes[3].values = Values::Int(vec![0, 1 << 33]);
        let mut out = Vec::new();
        let e = encode_into(&c, &Stage::default(), &mut out).unwrap_err();
        assert!(e.to_string().contains("type"), "{e}");
        c.attributes[3].name = "my type".into();
        let e = encode_into(&c, &Stage::default(), &mut out).unwrap_err();
        assert!(e.to_string().contains("USD identifier"), "{e}");
    }
}
