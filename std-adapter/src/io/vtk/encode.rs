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
    // An empty array gets no line of its own in ASCII (meshio's reader takes
    // a blank line inside a FIELD block for a missing array), and its newline
    // in binary (meshio's binary reader skips one after every data block).
    let floats = |out: &mut Vec<u8>, vals: &mut dyn Iterator<Item = f32>, per_line: usize| {
        let mut vals = vals.peekable();
        if vals.peek().is_none() && !binary {
            return;
        }
        for (i, v) in vals.enumerate() {
            if binary {
                out.extend_from_slice(&v.to_be_bytes());
            } else {
                if i > 0 {
                    out.push(if i % per_line == 0 { b'\n' } else { b' ' });
                }
                let _ = write!(out, "{v:?}");
            }
        }
        out.push(b'\n');
    };
    let ints = |out: &mut Vec<u8>, vals: &mut dyn Iterator<Item = i32>, per_line: usize| {
        let mut vals = vals.peekable();
        if vals.peek().is_none() && !binary {
            return;
        }
        for (i, v) in vals.enumerate() {
            if binary {
                out.extend_from_slice(&v.to_be_bytes());
            } else {
                if i > 0 {
                    out.push(if i % per_line == 0 { b'\n' } else { b' ' });
                }
                let _ = write!(out, "{v}");
            }
        }
        out.push(b'\n');
    };
    floats(out, &mut cloud.positions.iter().flatten().copied(), 3);
    let n32 = i32::try_from(n).map_err(|_| EncodeError::TooMany {
        what: "points",
        count: n,
        format: "VTK legacy",
    })?;
    // One vertex cell per point (type 1, VTK_VERTEX). An empty frame still
    // has its (empty) CELLS and CELL_TYPES: meshio requires them.
    let _ = writeln!(out, "CELLS {n} {}", 2 * n);
    ints(out, &mut (0..n32).flat_map(|i| [1, i]), 2);
    let _ = writeln!(out, "CELL_TYPES {n}");
    ints(out, &mut std::iter::repeat_n(1, n), 1);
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
            floats(out, &mut v.iter().copied(), 3);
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
                floats(out, &mut v.iter().copied(), a.components);
            }
            Values::Int(v) => {
                if let Some(&x) = v.iter().find(|&&x| i32::try_from(x).is_err()) {
                    return Err(EncodeError::int_too_wide(&a.name, x));
                }
                let _ = writeln!(out, "{} {} {n} int", a.name, a.components);
                ints(out, &mut v.iter().map(|&x| x as i32), a.components);
            }
        }
    }
    Ok(())
}
