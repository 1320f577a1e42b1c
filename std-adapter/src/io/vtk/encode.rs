//! The VTK writer: a legacy UNSTRUCTURED_GRID, version 3.0, ASCII or
//! BINARY, one vertex cell a point.

use crate::io::{EncodeError, PointCloud, Values};

/// Encodes a cloud as a legacy VTK UNSTRUCTURED_GRID file with one vertex
/// cell per point (SPlisHSPlasH's layout), which VTK, ParaView and meshio
/// all read.
///
/// # Errors
/// Integers beyond 32 bits.
pub fn encode(cloud: &PointCloud, binary: bool) -> Result<Vec<u8>, EncodeError> {
    let mut out = Vec::new();
    encode_into(cloud, binary, &mut out)?;
    Ok(out)
}

/// [`encode`] into `out` (cleared first), a buffer kept from one frame to
/// the next.
///
/// # Errors
/// As [`encode`].
pub fn encode_into(cloud: &PointCloud, binary: bool, out: &mut Vec<u8>) -> Result<(), EncodeError> {
    use std::io::Write as _;
    let n = cloud.len();
    out.clear();
    out.reserve(256 + n * 32);
    let _ = write!(
        out,
        "# vtk DataFile Version 3.0\naerate particles\n{}\nDATASET UNSTRUCTURED_GRID\nPOINTS {n} float\n",
        if binary { "BINARY" } else { "ASCII" }
    );
    block(out, binary, cloud.positions.iter().flatten().copied(), 3);
    let n32 = i32::try_from(n).map_err(|_| EncodeError::TooMany {
        what: "points",
        count: n,
        format: "VTK legacy",
    })?;
    // One vertex cell per point (type 1, VTK_VERTEX). An empty frame still
    // has its (empty) CELLS and CELL_TYPES: meshio requires them.
    let _ = writeln!(out, "CELLS {n} {}", 2 * n);
    block(out, binary, (0..n32).flat_map(|i| [1, i]), 2);
    let _ = writeln!(out, "CELL_TYPES {n}");
    block(out, binary, std::iter::repeat_n(1i32, n), 1);
    if cloud.attributes.is_empty() {
        return Ok(());
    }
    let _ = writeln!(out, "POINT_DATA {n}");
    for a in &cloud.attributes {
        if a.name.chars().any(char::is_whitespace) || a.name.is_empty() {
            return Err(EncodeError::attribute(
                &a.name,
                "has a name VTK cannot hold",
            ));
        }
    }
    // The first 3-component float attribute (the velocity) is the VECTORS
    // set; every other array goes in one FIELD block, which VTK's reader
    // (and ParaView's) loads whole by default, while it keeps only the first
    // SCALARS set unless told otherwise.
    let vectors = cloud
        .attributes
        .iter()
        .position(|a| a.components == 3 && matches!(a.values, Values::Float(_)));
    if let Some(i) = vectors {
        let a = &cloud.attributes[i];
        if let Values::Float(v) = &a.values {
            let _ = writeln!(out, "VECTORS {} float", a.name);
            block(out, binary, v.iter().copied(), 3);
        }
    }
    let fields = cloud.attributes.len() - usize::from(vectors.is_some());
    if fields > 0 {
        let _ = writeln!(out, "FIELD FieldData {fields}");
    }
    for (i, a) in cloud.attributes.iter().enumerate() {
        if Some(i) == vectors {
            continue;
        }
        match &a.values {
            Values::Float(v) => {
                let _ = writeln!(out, "{} {} {n} float", a.name, a.components);
                block(out, binary, v.iter().copied(), a.components);
            }
            Values::Int(v) => {
                if let Some(&x) = v.iter().find(|&&x| i32::try_from(x).is_err()) {
                    return Err(EncodeError::int_too_wide(&a.name, x));
                }
                let _ = writeln!(out, "{} {} {n} int", a.name, a.components);
                block(out, binary, v.iter().map(|&x| x as i32), a.components);
            }
        }
    }
    Ok(())
}

/// A value of a VTK data block: `float` or `int`, 4 bytes big-endian in
/// binary; in ASCII, floats as Rust's shortest round-trip form (`{:?}`,
/// so `1.0`, not `1`) and ints as decimals.
trait Value: Copy {
    fn be_bytes(self) -> [u8; 4];
    fn text(self, out: &mut Vec<u8>);
}

impl Value for f32 {
    fn be_bytes(self) -> [u8; 4] {
        self.to_be_bytes()
    }
    fn text(self, out: &mut Vec<u8>) {
        use std::io::Write as _;
        let _ = write!(out, "{self:?}");
    }
}

impl Value for i32 {
    fn be_bytes(self) -> [u8; 4] {
        self.to_be_bytes()
    }
    fn text(self, out: &mut Vec<u8>) {
        use std::io::Write as _;
        let _ = write!(out, "{self}");
    }
}

/// One data block of `vals`, and its newline: big-endian in binary, or
/// `per_line` values to a line in ASCII. An empty array gets no line of its
/// own in ASCII (meshio's reader takes a blank line inside a FIELD block for
/// a missing array), and its newline in binary (meshio's binary reader
/// skips one after every data block).
fn block<T: Value>(
    out: &mut Vec<u8>,
    binary: bool,
    vals: impl Iterator<Item = T>,
    per_line: usize,
) {
    let mut vals = vals.peekable();
    if vals.peek().is_none() && !binary {
        return;
    }
    for (i, v) in vals.enumerate() {
        if binary {
            out.extend_from_slice(&v.be_bytes());
        } else {
            if i > 0 {
                out.push(if i % per_line == 0 { b'\n' } else { b' ' });
            }
            v.text(out);
        }
    }
    out.push(b'\n');
}
