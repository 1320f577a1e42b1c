//! PLY's vertex data: ASCII tokens or binary values read one by one
//! (`Body`), and the binary rows of scalar properties decoded a column at a
//! time into the cloud's vectors (`read_fixed_rows`).

use super::{Element, Encoding, Prop, Ty};
use crate::io::{Attribute, ParseError, PointCloud, Values};

pub(super) struct Body<'a> {
    pub(super) data: &'a [u8],
    pub(super) pos: usize,
    pub(super) encoding: Encoding,
    pub(super) line: usize,
}

impl Body<'_> {
    pub(super) fn err(&self, m: impl Into<String>) -> ParseError {
        match self.encoding {
            Encoding::Ascii => ParseError::at_line(self.line, m),
            _ => ParseError::at_byte(self.pos, m),
        }
    }

    /// Reads past a list property: its length (of type `ct`, refused
    /// beyond 1e9), then that many values of type `it`.
    pub(super) fn skip_list(&mut self, ct: Ty, it: Ty) -> Result<(), ParseError> {
        let len = self.value(ct)?;
        if !(0.0..=1e9).contains(&len) {
            return Err(self.err(format!("list length {len}")));
        }
        for _ in 0..len as usize {
            self.value(it)?;
        }
        Ok(())
    }

    pub(super) fn value(&mut self, t: Ty) -> Result<f64, ParseError> {
        match self.encoding {
            Encoding::Ascii => {
                while self.pos < self.data.len() && self.data[self.pos].is_ascii_whitespace() {
                    if self.data[self.pos] == b'\n' {
                        self.line += 1;
                    }
                    self.pos += 1;
                }
                let start = self.pos;
                while self.pos < self.data.len() && !self.data[self.pos].is_ascii_whitespace() {
                    self.pos += 1;
                }
                if start == self.pos {
                    return Err(self.err("file ends inside the vertex data"));
                }
                let tok = std::str::from_utf8(&self.data[start..self.pos]).unwrap_or("");
                let v = if t.is_float() {
                    crate::io::number::parse_float(tok)
                } else {
                    tok.parse::<i64>().ok().map(|v| v as f64)
                };
                v.ok_or_else(|| {
                    self.err(format!(
                        "`{}` is not a number",
                        crate::io::number::excerpt(tok)
                    ))
                })
            }
            enc => {
                let n = t.size();
                if self.pos + n > self.data.len() {
                    return Err(self.err("file ends inside the vertex data"));
                }
                let v = t.decode(
                    &self.data[self.pos..self.pos + n],
                    enc == Encoding::BinaryBigEndian,
                );
                self.pos += n;
                Ok(v)
            }
        }
    }
}

pub(super) fn read_vertices(
    r: &mut Body<'_>,
    el: &Element,
    spare: &mut crate::io::Spare,
) -> Result<PointCloud, ParseError> {
    let scalars: Vec<(&str, Ty)> = el
        .props
        .iter()
        .filter_map(|p| match p {
            Prop::Scalar(n, t) => Some((n.as_str(), *t)),
            Prop::List(..) => None,
        })
        .collect();
    let idx = |n: &str| scalars.iter().position(|(s, _)| *s == n);
    let (Some(ix), Some(iy), Some(iz)) = (idx("x"), idx("y"), idx("z")) else {
        return Err(ParseError::new(
            "PLY vertex element has no x, y and z properties",
        ));
    };
    // Each vertex takes at least one byte per property (binary) or two (ASCII).
    let min_bytes: usize = match r.encoding {
        Encoding::Ascii => 2 * el.props.len(),
        _ => el
            .props
            .iter()
            .map(|p| match p {
                Prop::Scalar(_, t) => t.size(),
                Prop::List(ct, _) => ct.size(),
            })
            .sum(),
    };
    let left = r.data.len() - r.pos;
    if (el.count as u128) * (min_bytes.max(1) as u128) > left as u128 + 1 {
        return Err(r.err(format!(
            "vertex count {} needs more than the {left} bytes left",
            el.count
        )));
    }
    let n = el.count;
    if let Some(cloud) = read_fixed_rows(r, el, &scalars, [ix, iy, iz], spare) {
        return Ok(cloud);
    }
    let mut cols: Vec<Vec<f64>> = scalars.iter().map(|_| spare.doubles(n)).collect();
    if let Err(e) = read_rows(r, el, &mut cols) {
        for c in cols {
            spare.give_doubles(c);
        }
        return Err(e);
    }
    let columns: Vec<(String, bool)> = scalars
        .iter()
        .map(|(name, t)| ((*name).to_owned(), t.is_float()))
        .collect();
    let cloud = crate::io::cloud_from_columns(cols, &columns, [ix, iy, iz], spare);
    Ok(cloud)
}

/// The general path: each vertex's scalar properties, one value at a time
/// (ASCII, lists, or a file cut short), into `cols`.
fn read_rows(r: &mut Body<'_>, el: &Element, cols: &mut [Vec<f64>]) -> Result<(), ParseError> {
    for _ in 0..el.count {
        let mut k = 0;
        for p in &el.props {
            match p {
                Prop::Scalar(_, t) => {
                    let v = r.value(*t)?;
                    cols[k].push(v);
                    k += 1;
                }
                Prop::List(ct, it) => r.skip_list(*ct, *it)?,
            }
        }
    }
    Ok(())
}

/// Binary vertices of scalar properties only (every row the same size),
/// all there: decoded a column at a time, each in its own tight loop per
/// type and byte order, straight into the cloud (no per-value type switch,
/// no f64 columns; a signalling NaN keeps its bits). `None` (nothing read)
/// for ASCII, lists or a file cut short, which the general path reads and
/// reports at the byte it fails.
fn read_fixed_rows(
    r: &mut Body<'_>,
    el: &Element,
    scalars: &[(&str, Ty)],
    xyz: [usize; 3],
    spare: &mut crate::io::Spare,
) -> Option<PointCloud> {
    let big = match r.encoding {
        Encoding::Ascii => return None,
        e => e == Encoding::BinaryBigEndian,
    };
    if scalars.len() != el.props.len() {
        return None;
    }
    let stride: usize = scalars.iter().map(|(_, t)| t.size()).sum();
    let len = el.count.checked_mul(stride)?;
    let rows = r.data.get(r.pos..)?.get(..len)?;
    let n = el.count;
    let mut positions = spare.points(n);
    positions.resize(n, [0.0; 3]);
    let mut attributes = Vec::with_capacity(scalars.len().saturating_sub(3));
    let mut offset = 0;
    for (k, &(name, t)) in scalars.iter().enumerate() {
        let col = Column {
            rows,
            stride,
            offset,
            big,
        };
        offset += t.size();
        if let Some(c) = xyz.iter().position(|&i| i == k) {
            col.decode(t, &mut positions, |p, v| p[c] = v as f32);
            continue;
        }
        let values = if t.is_float() {
            let mut out = spare.floats(n);
            out.resize(n, 0.0);
            col.decode(t, &mut out, |o, v| *o = v as f32);
            Values::Float(out)
        } else {
            let mut out = spare.ints(n);
            out.resize(n, 0);
            col.decode(t, &mut out, |o, v| *o = v as i64);
            Values::Int(out)
        };
        attributes.push(Attribute {
            name: name.to_owned(),
            components: 1,
            values,
        });
    }
    r.pos += len;
    Some(PointCloud {
        positions,
        attributes,
    })
}

/// One property of fixed-size binary rows.
struct Column<'a> {
    rows: &'a [u8],
    stride: usize,
    offset: usize,
    big: bool,
}

impl Column<'_> {
    /// Calls `put(&mut out[row], value)` for every row, the value widened
    /// to f64 (exactly: every PLY type fits), in a loop of its own for each
    /// type and byte order.
    #[inline(always)]
    fn decode<T>(&self, t: Ty, out: &mut [T], put: impl Fn(&mut T, f64)) {
        let Column {
            rows,
            stride,
            offset,
            big,
        } = *self;
        macro_rules! each {
            ($t:ty, $n:literal) => {{
                // The property's bytes at a fixed offset of each row (the
                // row's length is the loop's own, so the test is the same
                // each time).
                let rows = rows.chunks_exact(stride).map(|row| {
                    let at = row.split_at(offset).1;
                    *at.first_chunk::<$n>().expect("a row holds its properties")
                });
                if big {
                    for (o, a) in out.iter_mut().zip(rows) {
                        put(o, f64::from(<$t>::from_be_bytes(a)));
                    }
                } else {
                    for (o, a) in out.iter_mut().zip(rows) {
                        put(o, f64::from(<$t>::from_le_bytes(a)));
                    }
                }
            }};
        }
        match t {
            Ty::I8 => each!(i8, 1),
            Ty::U8 => each!(u8, 1),
            Ty::I16 => each!(i16, 2),
            Ty::U16 => each!(u16, 2),
            Ty::I32 => each!(i32, 4),
            Ty::U32 => each!(u32, 4),
            Ty::F32 => each!(f32, 4),
            Ty::F64 => each!(f64, 8),
        }
    }
}
