//! RealFlow particle `.bin` (little-endian, magic 0xFABADA), the layout
//! partio reads and writes: a 356-byte header, then 110 bytes per particle.
//!
//! The format has fixed channels and no radius: when writing, `radius` (or
//! `pscale`) goes to the `uvw` channel's first component, as documented in
//! the README.

use super::EncodeError;
use super::bytes::Reader;
use super::{Attribute, ParseError, PointCloud, Spare, Values};

const MAGIC: i32 = 0x00FA_BADA;
const HEADER: usize = 356;
const RECORD: usize = 110;

/// Parses a RealFlow particle file.
///
/// # Errors
/// Wrong magic, truncation, counts the file cannot hold.
pub fn parse(data: &[u8]) -> Result<PointCloud, ParseError> {
    parse_with(data, &mut Spare::default())
}

/// [`parse`], decoding into vectors from `spare` where it has them.
///
/// # Errors
/// As [`parse`].
pub fn parse_with(data: &[u8], spare: &mut Spare) -> Result<PointCloud, ParseError> {
    let mut r = Reader::new(data);
    let magic = r.i32_le("the magic")?;
    if magic != MAGIC {
        return Err(ParseError::at_byte(
            0,
            format!("not a RealFlow particle file: magic {magic:#x}, expected 0xfabada"),
        ));
    }
    r.take(250, "the fluid name")?;
    let v_at = r.pos();
    let version = r.i16_le("the version")?;
    if version < 7 {
        return Err(ParseError::at_byte(
            v_at,
            format!("RealFlow BIN version {version} is too old (7 or newer is read)"),
        ));
    }
    r.take(4 * 5, "the header fields")?;
    let n_at = r.pos();
    let n = r.i32_le("the particle count")?;
    r.take(HEADER - r.pos(), "the header")?;
    let n = r.check_count(n_at, "particle count", i64::from(n), RECORD)?;
    let body = r.take(n * RECORD, "the particles")?;
    let f = |b: &[u8], o: usize| f32::from_le_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]);
    let i = |b: &[u8], o: usize| i32::from_le_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]);
    let mut positions = spare.points(n);
    // velocity force vorticity normal uvw
    let mut vec_cols: [Vec<f32>; 5] = core::array::from_fn(|_| spare.floats(3 * n));
    // age isolationTime viscosity density pressure mass temperature
    let mut scal: [Vec<f32>; 7] = core::array::from_fn(|_| spare.floats(n));
    let mut neighbors = spare.ints(n);
    let mut ids = spare.ints(n);
    for rec in body.chunks_exact(RECORD) {
        positions.push([f(rec, 0), f(rec, 4), f(rec, 8)]);
        for (k, base) in [12usize, 24, 36, 48].into_iter().enumerate() {
            vec_cols[k].extend([f(rec, base), f(rec, base + 4), f(rec, base + 8)]);
        }
        neighbors.push(i64::from(i(rec, 60)));
        vec_cols[4].extend([f(rec, 64), f(rec, 68), f(rec, 72)]);
        // 76..78: info bits.
        for (k, col) in scal.iter_mut().enumerate() {
            col.push(f(rec, 78 + 4 * k));
        }
        ids.push(i64::from(i(rec, 106)));
    }
    let mut cloud = PointCloud {
        positions,
        attributes: Vec::new(),
    };
    for (name, v) in ["velocity", "force", "vorticity", "normal", "uvw"]
        .into_iter()
        .zip(vec_cols)
    {
        cloud.attributes.push(Attribute {
            name: name.into(),
            components: 3,
            values: Values::Float(v),
        });
    }
    cloud.push_int("neighbors", 1, neighbors);
    for (name, v) in [
        "age",
        "isolationTime",
        "viscosity",
        "density",
        "pressure",
        "mass",
        "temperature",
    ]
    .into_iter()
    .zip(scal)
    {
        cloud.attributes.push(Attribute {
            name: name.into(),
            components: 1,
            values: Values::Float(v),
        });
    }
    cloud.push_int("id", 1, ids);
    Ok(cloud)
}

/// The channel an attribute name maps to: byte offset in the 110-byte
/// record, width in 4-byte values, and whether it is an integer.
/// `radius`/`pscale` share `uvw`'s first component (the format has no radius).
#[must_use]
pub fn channel(name: &str) -> Option<(usize, usize, bool)> {
    Some(match name {
        "velocity" | "v" => (12, 3, false),
        "force" => (24, 3, false),
        "vorticity" => (36, 3, false),
        "normal" | "N" => (48, 3, false),
        "neighbors" => (60, 1, true),
        "uvw" => (64, 3, false),
        "radius" | "pscale" => (64, 1, false),
        "type" => (68, 1, false),
        "age" => (78, 1, false),
        "isolationTime" => (82, 1, false),
        "viscosity" => (86, 1, false),
        "density" => (90, 1, false),
        "pressure" => (94, 1, false),
        "mass" => (98, 1, false),
        "temperature" => (102, 1, false),
        "id" => (106, 1, true),
        _ => return None,
    })
}

/// Encodes a cloud as RealFlow BIN (version 11). Attributes are matched to
/// channels by name; `radius`/`pscale` go to `uvw`'s first component and
/// `type` (a float) to its second.
///
/// # Errors
/// An attribute with no matching channel, ids beyond 32 bits.
pub fn encode(cloud: &PointCloud) -> Result<Vec<u8>, EncodeError> {
    let mut out = Vec::new();
    encode_into(cloud, &mut out)?;
    Ok(out)
}

/// [`encode`] into `out` (cleared first), a buffer kept from one frame to
/// the next.
///
/// # Errors
/// As [`encode`].
pub fn encode_into(cloud: &PointCloud, out: &mut Vec<u8>) -> Result<(), EncodeError> {
    let n = i32::try_from(cloud.len()).map_err(|_| EncodeError::TooMany {
        what: "points",
        count: cloud.len(),
        format: "RealFlow BIN",
    })?;
    out.clear();
    out.reserve(HEADER + cloud.len() * RECORD + 6);
    out.extend_from_slice(&MAGIC.to_le_bytes());
    let mut name = [0u8; 250];
    name[..6].copy_from_slice(b"aerate");
    out.extend_from_slice(&name);
    out.extend_from_slice(&11i16.to_le_bytes());
    out.extend_from_slice(&1.0f32.to_le_bytes()); // scene scale
    out.extend_from_slice(&9i32.to_le_bytes()); // fluid type
    out.extend_from_slice(&0.0f32.to_le_bytes()); // elapsed time
    out.extend_from_slice(&0i32.to_le_bytes()); // frame
    out.extend_from_slice(&24i32.to_le_bytes()); // fps
    out.extend_from_slice(&n.to_le_bytes());
    out.extend_from_slice(&0.1f32.to_le_bytes()); // emitter radius
    for v in [1.0f32; 9].into_iter().chain([0.0; 6]).chain([1.0; 3]) {
        out.extend_from_slice(&v.to_le_bytes());
    }
    debug_assert_eq!(out.len(), HEADER);
    // Channel offsets within a record, and their widths in floats.
    let mut plan = Vec::new();
    for a in &cloud.attributes {
        let (off, width, int) = channel(&a.name)
            .ok_or_else(|| EncodeError::attribute(&a.name, "has no RealFlow BIN channel"))?;
        if width != a.components || int != matches!(a.values, Values::Int(_)) {
            return Err(EncodeError::attribute(
                &a.name,
                "does not match its RealFlow channel's type",
            ));
        }
        plan.push((a, off));
    }
    let mut rec = [0u8; RECORD];
    for i in 0..cloud.len() {
        rec.fill(0);
        let put =
            |rec: &mut [u8; RECORD], off: usize, b: [u8; 4]| rec[off..off + 4].copy_from_slice(&b);
        for (k, c) in cloud.positions[i].iter().enumerate() {
            put(&mut rec, 4 * k, c.to_le_bytes());
        }
        rec[76..78].copy_from_slice(&7i16.to_le_bytes());
        for (off, v) in [
            (82, 1.0f32),
            (86, 1.0),
            (90, 1.0),
            (94, 1.0),
            (98, 1.0),
            (102, 1.0),
        ] {
            put(&mut rec, off, v.to_le_bytes());
        }
        put(&mut rec, 106, (i as i32).to_le_bytes());
        for (a, off) in &plan {
            let k = a.components;
            match &a.values {
                Values::Float(v) => {
                    for (j, x) in v[i * k..(i + 1) * k].iter().enumerate() {
                        put(&mut rec, off + 4 * j, x.to_le_bytes());
                    }
                }
                Values::Int(v) => {
                    let x = i32::try_from(v[i])
                        .map_err(|_| EncodeError::int_too_wide(&a.name, v[i]))?;
                    put(&mut rec, *off, x.to_le_bytes());
                }
            }
        }
        out.extend_from_slice(&rec);
    }
    // No per-particle extra data, no RealFlow 4 and 5 extra blocks.
    out.extend_from_slice(&[0, 0, 0, 0, 0, 0]);
    Ok(())
}
