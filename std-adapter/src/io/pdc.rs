//! Maya particle disk cache (`.pdc`): big-endian, doubles. Per-particle
//! attributes (int, double and vector arrays) are read; per-object values are
//! skipped. Written as version 1 with `position` first.

use super::EncodeError;
use super::bytes::Reader;
use super::{Attribute, ParseError, PointCloud, Spare, Values};

const MAGIC: &[u8; 4] = b"PDC ";

/// Parses a PDC file.
///
/// # Errors
/// Wrong magic, unknown attribute types, truncation, counts the file cannot hold.
pub fn parse(data: &[u8]) -> Result<PointCloud, ParseError> {
    parse_with(data, &mut Spare::default())
}

/// [`parse`], decoding into vectors from `spare` where it has them.
///
/// # Errors
/// As [`parse`].
pub fn parse_with(data: &[u8], spare: &mut Spare) -> Result<PointCloud, ParseError> {
    let mut r = Reader::new(data);
    let magic = r.take(4, "the magic")?;
    if magic != MAGIC {
        return Err(ParseError::at_byte(
            0,
            format!(
                "not a PDC file: magic {}, expected \"PDC \"",
                super::number::show_bytes(magic)
            ),
        ));
    }
    let _version = r.i32_be("the version")?;
    let _bit_order = r.i32_be("the bit order")?;
    r.take(8, "the reserved header words")?;
    let n_at = r.pos();
    let n = r.i32_be("the particle count")?;
    let n = r.check_count(n_at, "particle count", i64::from(n), 0)?;
    let n_attrs = r.count_be("attribute count", 8)?;
    let mut cloud = PointCloud::default();
    let mut positions: Option<Vec<[f32; 3]>> = None;
    // Names seen, for the duplicate check (a file may hold 100k attributes).
    let mut names = std::collections::HashSet::new();
    for _ in 0..n_attrs {
        let at = r.pos();
        let len = r.count_be("attribute name length", 1)?;
        let name = String::from_utf8_lossy(r.take(len, "an attribute name")?).into_owned();
        let type_at = r.pos();
        let ty = r.i32_be("an attribute type")?;
        let (per_particle, comps, int) = match ty {
            0 => (false, 1, true),
            1 => (true, 1, true),
            2 => (false, 1, false),
            3 => (true, 1, false),
            4 => (false, 3, false),
            5 => (true, 3, false),
            t => {
                return Err(ParseError::at_byte(
                    type_at,
                    format!("attribute `{name}` has unknown type {t}"),
                ));
            }
        };
        let rows = if per_particle { n } else { 1 };
        let each = if int { 4 } else { 8 };
        r.check_count(
            at,
            &format!("attribute `{name}` size"),
            (rows * comps) as i64,
            each,
        )?;
        let bytes = r.take(rows * comps * each, "attribute data")?;
        if !per_particle {
            continue;
        }
        if !names.insert(name.clone()) {
            return Err(ParseError::at_byte(
                at,
                format!("attribute `{name}` appears twice"),
            ));
        }
        let double =
            |b: &[u8]| f64::from_be_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]) as f32;
        if !int && name == "position" && comps == 3 {
            // Whole rows of three doubles, so each is read at a fixed
            // offset (no bounds check a value).
            let (triples, _) = bytes.as_chunks::<24>();
            let mut p = spare.points(rows);
            p.extend(
                triples
                    .iter()
                    .map(|b| [be_f64(b, 0), be_f64(b, 8), be_f64(b, 16)]),
            );
            positions = Some(p);
            continue;
        }
        let values = if int {
            let mut v = spare.ints(rows);
            v.extend(
                bytes
                    .chunks_exact(4)
                    .map(|b| i64::from(i32::from_be_bytes([b[0], b[1], b[2], b[3]]))),
            );
            Values::Int(v)
        } else {
            let mut v = spare.floats(rows * comps);
            v.extend(bytes.chunks_exact(8).map(double));
            Values::Float(v)
        };
        cloud.attributes.push(Attribute {
            name,
            components: comps,
            values,
        });
    }
    cloud.positions =
        positions.ok_or_else(|| ParseError::new("PDC file has no `position` vector array"))?;
    Ok(cloud)
}

/// The big-endian double at `at` of a row of three, as f32.
#[inline]
fn be_f64(b: &[u8; 24], at: usize) -> f32 {
    let mut x = [0u8; 8];
    x.copy_from_slice(&b[at..at + 8]);
    f64::from_be_bytes(x) as f32
}

fn put_name(out: &mut Vec<u8>, name: &str, ty: i32) {
    out.extend_from_slice(&(name.len() as i32).to_be_bytes());
    out.extend_from_slice(name.as_bytes());
    out.extend_from_slice(&ty.to_be_bytes());
}

/// Encodes a cloud as PDC: floats as double arrays (vector arrays for 3
/// components), integers as int arrays.
///
/// # Errors
/// Attributes of 2 or more than 3 components, integers beyond 32 bits.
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
        format: "PDC",
    })?;
    out.clear();
    out.reserve(64 + cloud.len() * 24 * (1 + cloud.attributes.len()));
    out.extend_from_slice(MAGIC);
    for v in [1i32, 1, 0, 0, n, 1 + cloud.attributes.len() as i32] {
        out.extend_from_slice(&v.to_be_bytes());
    }
    put_name(out, "position", 5);
    for p in &cloud.positions {
        for c in p {
            out.extend_from_slice(&f64::from(*c).to_be_bytes());
        }
    }
    for a in &cloud.attributes {
        match (&a.values, a.components) {
            (Values::Float(v), 1 | 3) => {
                put_name(out, &a.name, if a.components == 3 { 5 } else { 3 });
                for x in v {
                    out.extend_from_slice(&f64::from(*x).to_be_bytes());
                }
            }
            (Values::Int(v), 1) => {
                put_name(out, &a.name, 1);
                for &x in v {
                    let x = i32::try_from(x).map_err(|_| EncodeError::int_too_wide(&a.name, x))?;
                    out.extend_from_slice(&x.to_be_bytes());
                }
            }
            _ => {
                return Err(EncodeError::attribute(
                    &a.name,
                    format!("with {} components cannot be written to PDC", a.components),
                ));
            }
        }
    }
    Ok(())
}
