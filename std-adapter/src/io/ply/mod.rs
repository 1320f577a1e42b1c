//! PLY point clouds: ASCII, binary little-endian and binary big-endian.
//! Reads the `vertex` element (other elements are skipped, lists included);
//! each vertex property becomes a scalar attribute, except x, y, z.
//! Writes 3-component attributes as `<prefix>x <prefix>y <prefix>z`
//! (`velocity` as `vx vy vz`, as Blender and Mantaflow exports name it).

mod body;
mod encode;
use body::{Body, read_vertices};
pub use encode::{encode, encode_into};

use super::{ParseError, PointCloud};

/// The PLY encodings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Encoding {
    /// `format ascii 1.0`.
    Ascii,
    /// `format binary_little_endian 1.0`.
    BinaryLittleEndian,
    /// `format binary_big_endian 1.0`.
    BinaryBigEndian,
}

impl Encoding {
    /// A name for messages.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Encoding::Ascii => "PLY (ASCII)",
            Encoding::BinaryLittleEndian => "PLY (binary little-endian)",
            Encoding::BinaryBigEndian => "PLY (binary big-endian)",
        }
    }

    fn keyword(self) -> &'static str {
        match self {
            Encoding::Ascii => "ascii",
            Encoding::BinaryLittleEndian => "binary_little_endian",
            Encoding::BinaryBigEndian => "binary_big_endian",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Ty {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Ty {
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "char" | "int8" => Ty::I8,
            "uchar" | "uint8" => Ty::U8,
            "short" | "int16" => Ty::I16,
            "ushort" | "uint16" => Ty::U16,
            "int" | "int32" => Ty::I32,
            "uint" | "uint32" => Ty::U32,
            "float" | "float32" => Ty::F32,
            "double" | "float64" => Ty::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Ty::I8 | Ty::U8 => 1,
            Ty::I16 | Ty::U16 => 2,
            Ty::I32 | Ty::U32 | Ty::F32 => 4,
            Ty::F64 => 8,
        }
    }

    fn is_float(self) -> bool {
        matches!(self, Ty::F32 | Ty::F64)
    }

    fn decode(self, b: &[u8], big: bool) -> f64 {
        macro_rules! get {
            ($t:ty, $n:expr) => {{
                let mut a = [0u8; $n];
                a.copy_from_slice(&b[..$n]);
                if big {
                    <$t>::from_be_bytes(a)
                } else {
                    <$t>::from_le_bytes(a)
                }
            }};
        }
        match self {
            Ty::I8 => f64::from(b[0] as i8),
            Ty::U8 => f64::from(b[0]),
            Ty::I16 => f64::from(get!(i16, 2)),
            Ty::U16 => f64::from(get!(u16, 2)),
            Ty::I32 => f64::from(get!(i32, 4)),
            Ty::U32 => f64::from(get!(u32, 4)),
            Ty::F32 => f64::from(get!(f32, 4)),
            Ty::F64 => get!(f64, 8),
        }
    }
}

#[derive(Clone, Debug)]
enum Prop {
    Scalar(String, Ty),
    List(Ty, Ty),
}

#[derive(Clone, Debug)]
struct Element {
    name: String,
    count: usize,
    props: Vec<Prop>,
}

/// Parses a PLY file.
///
/// # Errors
/// Bad header, missing x/y/z, truncated data, counts the file cannot hold.
pub fn parse(data: &[u8]) -> Result<(Encoding, PointCloud), ParseError> {
    parse_with(data, &mut super::Spare::default())
}

/// [`parse`], decoding binary vertices of scalar properties into vectors
/// from `spare` where it has them.
///
/// # Errors
/// As [`parse`].
pub fn parse_with(
    data: &[u8],
    spare: &mut super::Spare,
) -> Result<(Encoding, PointCloud), ParseError> {
    if !data.starts_with(b"ply\n") && !data.starts_with(b"ply\r\n") {
        return Err(ParseError::at_line(
            1,
            "not a PLY file: it must start with `ply`",
        ));
    }
    let end = find(data, b"end_header")
        .ok_or_else(|| ParseError::new("PLY header has no `end_header` line"))?;
    let header =
        std::str::from_utf8(&data[..end]).map_err(|_| ParseError::new("PLY header is not text"))?;
    let mut body = end + b"end_header".len();
    if data.get(body) == Some(&b'\r') {
        body += 1;
    }
    if data.get(body) == Some(&b'\n') {
        body += 1;
    }
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    for (i, line) in header.lines().enumerate().skip(1) {
        let w: Vec<&str> = line.split_ascii_whitespace().collect();
        let bad = |m: String| ParseError::at_line(i + 1, m);
        match w.first().copied() {
            None | Some("comment" | "obj_info") => {}
            Some("format") => {
                encoding = Some(match w.get(1).copied() {
                    Some("ascii") => Encoding::Ascii,
                    Some("binary_little_endian") => Encoding::BinaryLittleEndian,
                    Some("binary_big_endian") => Encoding::BinaryBigEndian,
                    other => return Err(bad(format!("unknown PLY format {other:?}"))),
                });
            }
            Some("element") => {
                let name = w
                    .get(1)
                    .ok_or_else(|| bad("element without a name".into()))?
                    .to_string();
                let count = w
                    .get(2)
                    .and_then(|c| c.parse::<usize>().ok())
                    .ok_or_else(|| bad("element without a valid count".into()))?;
                elements.push(Element {
                    name,
                    count,
                    props: Vec::new(),
                });
            }
            Some("property") => {
                let el = elements
                    .last_mut()
                    .ok_or_else(|| bad("property before any element".into()))?;
                let prop = if w.get(1) == Some(&"list") {
                    let ct = w.get(2).and_then(|t| Ty::parse(t));
                    let it = w.get(3).and_then(|t| Ty::parse(t));
                    match (ct, it, w.get(4)) {
                        (Some(ct), Some(it), Some(_)) if !ct.is_float() => Prop::List(ct, it),
                        _ => {
                            return Err(bad(format!(
                                "bad list property `{}`",
                                super::number::excerpt(line)
                            )));
                        }
                    }
                } else {
                    match (w.get(1).and_then(|t| Ty::parse(t)), w.get(2)) {
                        (Some(t), Some(n)) => Prop::Scalar((*n).to_owned(), t),
                        _ => {
                            return Err(bad(format!(
                                "bad property `{}`",
                                super::number::excerpt(line)
                            )));
                        }
                    }
                };
                el.props.push(prop);
            }
            Some(other) => {
                return Err(bad(format!(
                    "unknown header keyword `{}`",
                    super::number::excerpt(other)
                )));
            }
        }
    }
    let encoding = encoding.ok_or_else(|| ParseError::new("PLY header has no `format` line"))?;
    let mut r = Body {
        data,
        pos: body,
        encoding,
        // The header text stops before `end_header`: data starts on the line after it.
        line: header.lines().count() + 2,
    };
    let mut cloud = None;
    for el in &elements {
        if el.name == "vertex" {
            cloud = Some(read_vertices(&mut r, el, spare)?);
            break;
        }
        for _ in 0..el.count {
            for p in &el.props {
                match p {
                    Prop::Scalar(_, t) => {
                        r.value(*t)?;
                    }
                    Prop::List(ct, it) => r.skip_list(*ct, *it)?,
                }
            }
        }
    }
    let cloud = cloud.ok_or_else(|| ParseError::new("PLY file has no `vertex` element"))?;
    Ok((encoding, cloud))
}

fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::Values;

    /// Every scalar type, in both byte orders, with values of every sign
    /// and size (NaN and infinities among the floats).
    const TYPES: [(&str, Ty); 8] = [
        ("char", Ty::I8),
        ("uchar", Ty::U8),
        ("short", Ty::I16),
        ("ushort", Ty::U16),
        ("int", Ty::I32),
        ("uint", Ty::U32),
        ("float", Ty::F32),
        ("double", Ty::F64),
    ];

    /// A binary PLY whose vertices hold x (double), y (float), z (int) and
    /// one property of each type, and, with `list`, a list property as
    /// well (every row one entry long), which the general path reads.
    fn file(big: bool, list: bool, n: usize) -> Vec<u8> {
        let order = if big { "big" } else { "little" };
        let mut h = format!(
            "ply\nformat binary_{order}_endian 1.0\nelement vertex {n}\nproperty double x\nproperty float y\nproperty int z\n"
        );
        for (name, _) in TYPES {
            h.push_str(&format!("property {name} p_{name}\n"));
        }
        if list {
            h.push_str("property list uchar int faces\n");
        }
        h.push_str("end_header\n");
        let mut out = h.into_bytes();
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        macro_rules! put {
            ($v:expr) => {
                out.extend_from_slice(&if big {
                    $v.to_be_bytes()
                } else {
                    $v.to_le_bytes()
                })
            };
        }
        for i in 0..n {
            let r = next();
            put!((r as f64 - 1e18) * 1e-9);
            put!(f32::from_bits(r as u32));
            put!(r as i32);
            put!(r as i8);
            put!(r as u8);
            put!((r >> 8) as i16);
            put!((r >> 8) as u16);
            put!((r >> 16) as i32);
            put!((r >> 16) as u32);
            put!(match i % 5 {
                0 => f32::NAN,
                1 => f32::NEG_INFINITY,
                _ => f32::from_bits((r >> 20) as u32),
            });
            put!(f64::from_bits(r.rotate_left(7)));
            if list {
                put!(1u8);
                put!(i as i32);
            }
        }
        out
    }

    /// An attribute's name and the bits of its values.
    type Named = (String, Vec<u64>);

    /// The bits of every value; NaNs as one (the general path widens each
    /// value to f64 and back, which sets the quiet bit of a signalling
    /// NaN, where the fixed rows keep the file's bits).
    fn bits(c: &PointCloud) -> (Vec<[u32; 3]>, Vec<Named>) {
        let f = |x: f32| if x.is_nan() { u32::MAX } else { x.to_bits() };
        let p = c.positions.iter().map(|p| p.map(f)).collect();
        let a = c
            .attributes
            .iter()
            .map(|a| {
                let v = match &a.values {
                    Values::Float(v) => v.iter().map(|&x| u64::from(f(x))).collect(),
                    Values::Int(v) => v.iter().map(|&x| x as u64).collect(),
                };
                (a.name.clone(), v)
            })
            .collect();
        (p, a)
    }

    #[test]
    fn fixed_rows_decode_as_the_general_path_does() {
        for big in [false, true] {
            let (_, fast) = parse(&file(big, false, 1000)).unwrap();
            let (_, general) = parse(&file(big, true, 1000)).unwrap();
            assert_eq!(fast.len(), 1000);
            assert_eq!(fast.attributes.len(), TYPES.len());
            assert!(
                fast.attributes
                    .iter()
                    .zip(TYPES)
                    .all(|(a, (_, t))| matches!(a.values, Values::Float(_)) == t.is_float())
            );
            let (f, g) = (bits(&fast), bits(&general));
            assert!(f == g, "big-endian: {big}: the two paths differ");
        }
    }
}
