//! Houdini classic binary geometry (`Bgeo` version 5, big-endian), the
//! layout partio reads and writes, as written by SPlisHSPlasH, splashsurf
//! and Houdini's classic format. Points only: primitives and detail
//! attributes after the points are ignored.

use super::EncodeError;
use super::bytes::{Reader, f32_be, i32_be};
use super::{Attribute, ParseError, PointCloud, Values};

const MAGIC: &[u8; 4] = b"Bgeo";
const NEW_MAGIC: &[u8; 4] = &[0x7f, b'N', b'S', b'J'];

#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Float,
    Int,
    IndexedString,
}

/// What the header and the attribute table say: where the point count is
/// and its value, the attributes, and the bytes per point.
struct Header {
    points_at: usize,
    n_points: i32,
    table: Vec<(String, usize, Kind)>,
    stride: usize,
}

/// The particle count a classic BGEO claims and the bytes it needs up to
/// the end of its point block, from its header and attribute table (`None`
/// when `data` is too short to hold them, or they are not BGEO's): what a
/// gzip stream may inflate to before the rest is of no use to the reader.
pub(crate) fn needed_bytes(data: &[u8]) -> Option<(u64, u64)> {
    let mut r = Reader::new(data);
    let h = header(&mut r).ok()?;
    let points = u64::try_from(h.n_points).ok()?;
    Some((
        points,
        r.pos() as u64 + points.saturating_mul(h.stride as u64),
    ))
}

/// Reads the header and the attribute table.
fn header(r: &mut Reader<'_>) -> Result<Header, ParseError> {
    let magic = r.take(4, "the magic")?;
    if magic == NEW_MAGIC {
        return Err(ParseError::at_byte(
            0,
            "this is new-style (JSON) BGEO; save it from Houdini as classic geometry (.bhclassic) or use another format",
        ));
    }
    if magic != MAGIC {
        return Err(ParseError::at_byte(
            0,
            format!(
                "not a BGEO file: magic {}, expected \"Bgeo\"",
                super::number::show_bytes(magic)
            ),
        ));
    }
    let v = r.u8("the version tag")?;
    if v != b'V' {
        return Err(ParseError::at_byte(
            4,
            format!("expected 'V' after the magic, found {v:#04x}"),
        ));
    }
    let at = r.pos();
    let version = r.i32_be("the version")?;
    if version != 5 {
        return Err(ParseError::at_byte(
            at,
            format!("BGEO version {version}; only version 5 is supported"),
        ));
    }
    let points_at = r.pos();
    let n_points = r.i32_be("the point count")?;
    let mut counts = [0i32; 7];
    for (slot, what) in counts.iter_mut().zip([
        "the primitive count",
        "the point group count",
        "the primitive group count",
        "the point attribute count",
        "the vertex attribute count",
        "the primitive attribute count",
        "the detail attribute count",
    ]) {
        *slot = r.i32_be(what)?;
    }
    let n_attr_at = points_at + 16;
    let n_attrs = r.check_count(n_attr_at, "point attribute count", i64::from(counts[3]), 8)?;

    // The attribute table: name, size, type, defaults.
    let mut table: Vec<(String, usize, Kind)> = Vec::with_capacity(n_attrs);
    // Names seen, for the duplicate check (a file may hold 100k attributes).
    let mut names = std::collections::HashSet::with_capacity(n_attrs);
    let mut words = 4usize; // x y z w
    for _ in 0..n_attrs {
        let at = r.pos();
        let len = r.u16_be("an attribute name length")? as usize;
        let name = String::from_utf8_lossy(r.take(len, "an attribute name")?).into_owned();
        let size = r.u16_be("an attribute size")? as usize;
        let type_at = r.pos();
        let kind = match r.i32_be("an attribute type")? {
            0 | 5 => Kind::Float,
            1 => Kind::Int,
            4 => Kind::IndexedString,
            2 => {
                return Err(ParseError::at_byte(
                    type_at,
                    format!(
                        "attribute `{name}` is a string attribute, which classic BGEO points cannot hold"
                    ),
                ));
            }
            t => {
                return Err(ParseError::at_byte(
                    type_at,
                    format!("attribute `{name}` has unknown type {t}"),
                ));
            }
        };
        if size == 0 {
            return Err(ParseError::at_byte(
                at,
                format!("attribute `{name}` has size 0"),
            ));
        }
        if kind == Kind::IndexedString {
            let n = r.count_be("string table size", 2)?;
            for _ in 0..n {
                let l = r.u16_be("an indexed string length")? as usize;
                r.take(l, "an indexed string")?;
            }
        } else {
            r.take(4 * size, "attribute defaults")?;
        }
        if !names.insert(name.clone()) {
            return Err(ParseError::at_byte(
                at,
                format!("attribute `{name}` appears twice"),
            ));
        }
        table.push((name, size, kind));
        words += size;
    }
    Ok(Header {
        points_at,
        n_points,
        table,
        stride: 4 * words,
    })
}

/// Parses an uncompressed classic BGEO.
///
/// # Errors
/// Wrong magic or version, a truncated table or point block, unsupported
/// attribute types, counts the file cannot hold.
pub fn parse(data: &[u8]) -> Result<PointCloud, ParseError> {
    parse_with(data, &mut super::Spare::default())
}

/// [`parse`], decoding into vectors from `spare` where it has them.
///
/// # Errors
/// As [`parse`].
pub fn parse_with(data: &[u8], spare: &mut super::Spare) -> Result<PointCloud, ParseError> {
    let mut r = Reader::new(data);
    let Header {
        points_at,
        n_points,
        table,
        stride,
    } = header(&mut r)?;
    let n = r.check_count(points_at, "point count", i64::from(n_points), stride)?;
    let body = r.take(n * stride, "the points")?;

    // A column at a time, each in a loop of its own over the points (the
    // position's three words, then each attribute's), straight into the
    // cloud's vectors.
    let points = body.chunks_exact(stride);
    let mut cloud = PointCloud {
        positions: spare.points(n),
        attributes: Vec::with_capacity(table.len()),
    };
    cloud.positions.extend(
        points
            .clone()
            .map(|p| [f32_be(&p[0..4]), f32_be(&p[4..8]), f32_be(&p[8..12])]),
    );
    let mut columns: Vec<Values> = Vec::with_capacity(table.len());
    let mut off = 16;
    for &(_, size, kind) in &table {
        let at = off;
        off += 4 * size;
        let values = if kind == Kind::Float {
            let mut v = spare.floats(n * size);
            v.resize(n * size, 0.0);
            decode_column(&mut v, points.clone(), at, size, f32_be);
            Values::Float(v)
        } else {
            let mut v = spare.ints(n * size);
            v.resize(n * size, 0);
            decode_column(&mut v, points.clone(), at, size, |w| i64::from(i32_be(w)));
            Values::Int(v)
        };
        columns.push(values);
    }
    for ((name, size, _), values) in table.into_iter().zip(columns) {
        cloud.attributes.push(Attribute {
            name,
            components: size,
            values,
        });
    }
    Ok(cloud)
}

/// Decodes an attribute of `size` words at byte `at` of each point into
/// `out` (`size` values a point, in point order), with `word`; the usual
/// sizes (1 to 4) each in a loop of its own, so that a point's words are
/// read with one bounds check.
fn decode_column<T>(
    out: &mut [T],
    points: core::slice::ChunksExact<'_, u8>,
    at: usize,
    size: usize,
    word: impl Fn(&[u8]) -> T,
) {
    fn fixed<const K: usize, T>(
        out: &mut [T],
        points: core::slice::ChunksExact<'_, u8>,
        at: usize,
        word: impl Fn(&[u8]) -> T,
    ) {
        for (o, p) in out.chunks_exact_mut(K).zip(points) {
            let w = &p[at..at + 4 * K];
            for k in 0..K {
                o[k] = word(&w[4 * k..4 * k + 4]);
            }
        }
    }
    match size {
        1 => fixed::<1, T>(out, points, at, word),
        2 => fixed::<2, T>(out, points, at, word),
        3 => fixed::<3, T>(out, points, at, word),
        4 => fixed::<4, T>(out, points, at, word),
        _ => {
            for (o, p) in out.chunks_exact_mut(size).zip(points) {
                for (v, w) in o.iter_mut().zip(p[at..at + 4 * size].chunks_exact(4)) {
                    *v = word(w);
                }
            }
        }
    }
}

fn put_str(out: &mut Vec<u8>, s: &str) -> Result<(), EncodeError> {
    let len =
        u16::try_from(s.len()).map_err(|_| EncodeError::attribute(s, "has too long a name"))?;
    out.extend_from_slice(&len.to_be_bytes());
    out.extend_from_slice(s.as_bytes());
    Ok(())
}

/// Encodes a cloud as uncompressed classic BGEO. Float attributes of 3
/// components are written as vectors (Houdini type 5), other floats as
/// floats, integers as 32-bit ints.
///
/// # Errors
/// Counts or integers beyond BGEO's 32-bit fields.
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
        format: "BGEO",
    })?;
    let n_attrs = i32::try_from(cloud.attributes.len()).map_err(|_| EncodeError::TooMany {
        what: "attributes",
        count: cloud.attributes.len(),
        format: "BGEO",
    })?;
    let words: usize = 4 + cloud.attributes.iter().map(|a| a.components).sum::<usize>();
    out.clear();
    out.reserve(64 + 32 * cloud.attributes.len() + cloud.len() * 4 * words);
    out.extend_from_slice(MAGIC);
    out.push(b'V');
    for v in [5, n, 0, 0, 0, n_attrs, 0, 0, 0] {
        out.extend_from_slice(&i32::to_be_bytes(v));
    }
    for a in &cloud.attributes {
        put_str(out, &a.name)?;
        let size = u16::try_from(a.components)
            .map_err(|_| EncodeError::attribute(&a.name, "has too many components"))?;
        out.extend_from_slice(&size.to_be_bytes());
        let kind: i32 = match (&a.values, a.components) {
            (Values::Float(_), 3) => 5,
            (Values::Float(_), _) => 0,
            (Values::Int(_), _) => 1,
        };
        out.extend_from_slice(&kind.to_be_bytes());
        out.extend(std::iter::repeat_n(0u8, 4 * a.components));
    }
    for i in 0..cloud.len() {
        let p = cloud.positions[i];
        for c in [p[0], p[1], p[2], 1.0] {
            out.extend_from_slice(&c.to_be_bytes());
        }
        for a in &cloud.attributes {
            let k = a.components;
            match &a.values {
                Values::Float(v) => {
                    for x in &v[i * k..(i + 1) * k] {
                        out.extend_from_slice(&x.to_be_bytes());
                    }
                }
                Values::Int(v) => {
                    for &x in &v[i * k..(i + 1) * k] {
                        let x =
                            i32::try_from(x).map_err(|_| EncodeError::int_too_wide(&a.name, x))?;
                        out.extend_from_slice(&x.to_be_bytes());
                    }
                }
            }
        }
    }
    out.extend_from_slice(&[0x00, 0xff]);
    Ok(())
}
