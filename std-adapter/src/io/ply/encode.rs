//! The PLY writer: a `vertex` element of float and int properties, ASCII
//! or binary in either byte order.

use super::Encoding;
use crate::io::{EncodeError, PointCloud, Values};

/// Encodes a cloud as PLY.
///
/// # Errors
/// Integers beyond 32 bits.
pub fn encode(cloud: &PointCloud, encoding: Encoding) -> Result<Vec<u8>, EncodeError> {
    let mut out = Vec::new();
    encode_into(cloud, encoding, &mut out)?;
    Ok(out)
}

/// [`encode`] into `out` (cleared first), a buffer kept from one frame to
/// the next.
///
/// # Errors
/// As [`encode`].
pub fn encode_into(
    cloud: &PointCloud,
    encoding: Encoding,
    out: &mut Vec<u8>,
) -> Result<(), EncodeError> {
    use std::fmt::Write as _;
    use std::io::Write as _;
    out.clear();
    let _ = write!(
        out,
        "ply\nformat {} 1.0\ncomment written by aerate\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\n",
        encoding.keyword(),
        cloud.len()
    );
    for a in &cloud.attributes {
        let ty = match a.values {
            Values::Float(_) => "float",
            Values::Int(_) => "int",
        };
        for n in crate::io::component_names(a) {
            let _ = writeln!(out, "property {ty} {n}");
        }
    }
    out.extend_from_slice(b"end_header\n");
    let words = 3 + cloud.attributes.iter().map(|a| a.components).sum::<usize>();
    if encoding != Encoding::Ascii {
        out.reserve(cloud.len() * 4 * words);
    }
    let big = encoding == Encoding::BinaryBigEndian;
    let mut line = String::new();
    for i in 0..cloud.len() {
        line.clear();
        let p = cloud.positions[i];
        let mut first = true;
        let mut put_f = |out: &mut Vec<u8>, line: &mut String, v: f32| {
            match encoding {
                Encoding::Ascii => {
                    if !first {
                        line.push(' ');
                    }
                    let _ = write!(line, "{v:?}");
                }
                _ => out.extend_from_slice(&if big {
                    v.to_be_bytes()
                } else {
                    v.to_le_bytes()
                }),
            }
            first = false;
        };
        for c in p {
            put_f(out, &mut line, c);
        }
        for a in &cloud.attributes {
            let k = a.components;
            match &a.values {
                Values::Float(v) => {
                    for &x in &v[i * k..(i + 1) * k] {
                        put_f(out, &mut line, x);
                    }
                }
                Values::Int(v) => {
                    for &x in &v[i * k..(i + 1) * k] {
                        let x =
                            i32::try_from(x).map_err(|_| EncodeError::int_too_wide(&a.name, x))?;
                        match encoding {
                            Encoding::Ascii => {
                                let _ = write!(line, " {x}");
                            }
                            _ => out.extend_from_slice(&if big {
                                x.to_be_bytes()
                            } else {
                                x.to_le_bytes()
                            }),
                        }
                    }
                }
            }
        }
        if encoding == Encoding::Ascii {
            line.push('\n');
            out.extend_from_slice(line.as_bytes());
        }
    }
    Ok(())
}
