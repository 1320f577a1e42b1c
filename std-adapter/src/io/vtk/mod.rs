//! VTK legacy files. Reads POLYDATA and UNSTRUCTURED_GRID (SPlisHSPlasH and
//! DualSPHysics write the latter), ASCII or BINARY (big-endian), versions
//! up to 5.1: the points, and the point data (SCALARS, VECTORS, NORMALS,
//! FIELD arrays). Writes UNSTRUCTURED_GRID version 3.0 with one vertex cell
//! per point (as SPlisHSPlasH does), which VTK, ParaView and meshio read.

mod encode;
pub use encode::{encode, encode_into};

use super::number::parse_float;
use super::{Attribute, ParseError, PointCloud, Spare, Values};

/// A cursor over a legacy VTK file: header lines are text, data is text
/// tokens (ASCII) or raw big-endian values (BINARY).
struct Cursor<'a> {
    data: &'a [u8],
    pos: usize,
    binary: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scalar {
    U8,
    I8,
    U16,
    I16,
    U32,
    I32,
    U64,
    I64,
    F32,
    F64,
}

impl Scalar {
    fn parse(s: &str) -> Option<Self> {
        Some(match s.to_ascii_lowercase().as_str() {
            // The classic names, and the fixed-width `vtktype*` ones that
            // VTK 9 and meshio write.
            "unsigned_char" | "vtktypeuint8" => Scalar::U8,
            "char" | "signed_char" | "vtktypeint8" => Scalar::I8,
            "unsigned_short" | "vtktypeuint16" => Scalar::U16,
            "short" | "vtktypeint16" => Scalar::I16,
            "unsigned_int" | "vtktypeuint32" => Scalar::U32,
            "int" | "vtkidtype" | "vtktypeint32" => Scalar::I32,
            "unsigned_long" | "vtktypeuint64" => Scalar::U64,
            "long" | "vtktypeint64" => Scalar::I64,
            "float" | "vtktypefloat32" => Scalar::F32,
            "double" | "vtktypefloat64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::U8 | Scalar::I8 => 1,
            Scalar::U16 | Scalar::I16 => 2,
            Scalar::U32 | Scalar::I32 | Scalar::F32 => 4,
            Scalar::U64 | Scalar::I64 | Scalar::F64 => 8,
        }
    }

    fn is_float(self) -> bool {
        matches!(self, Scalar::F32 | Scalar::F64)
    }
}

impl<'a> Cursor<'a> {
    fn err(&self, m: impl Into<String>) -> ParseError {
        ParseError::at_byte(self.pos, m)
    }

    fn at_end(&mut self) -> bool {
        while self.pos < self.data.len() && self.data[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        self.pos >= self.data.len()
    }

    /// The rest of the current line (without the newline).
    fn line(&mut self) -> Result<&'a str, ParseError> {
        if self.pos >= self.data.len() {
            return Err(self.err("file ends where a header line was expected"));
        }
        let start = self.pos;
        let end = self.data[start..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(self.data.len(), |i| start + i);
        self.pos = (end + 1).min(self.data.len());
        let s = std::str::from_utf8(&self.data[start..end])
            .map_err(|_| ParseError::at_byte(start, "header line is not text"))?;
        Ok(s.trim_end_matches('\r'))
    }

    /// The next non-empty header line, split into words.
    fn words(&mut self) -> Result<Vec<&'a str>, ParseError> {
        loop {
            let l = self.line()?;
            let w: Vec<&str> = l.split_ascii_whitespace().collect();
            if !w.is_empty() {
                return Ok(w);
            }
        }
    }

    fn token(&mut self) -> Result<&'a str, ParseError> {
        if self.at_end() {
            return Err(self.err("file ends inside an ASCII data block"));
        }
        let start = self.pos;
        while self.pos < self.data.len() && !self.data[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        std::str::from_utf8(&self.data[start..self.pos])
            .map_err(|_| ParseError::at_byte(start, "data is not text"))
    }

    /// Checks that `n` values of `t` can still be in the file, before
    /// anything is allocated for them.
    fn check_room(&self, n: usize, t: Scalar) -> Result<(), ParseError> {
        let left = self.data.len() - self.pos;
        // ASCII values take at least 2 bytes each (a digit and a separator,
        // which the last value may lack).
        let (each, slack) = if self.binary { (t.size(), 0) } else { (2, 1) };
        if (n as u128) * (each as u128) > left as u128 + slack {
            return Err(self.err(format!(
                "{n} values announced but only {left} bytes are left"
            )));
        }
        Ok(())
    }

    /// Reads `n` ASCII values of type `t`, each as f64 (exact for every
    /// integer type up to 2^53 and for both float types) into `push`, and
    /// moves to the start of the next line.
    fn ascii_values(
        &mut self,
        n: usize,
        t: Scalar,
        mut push: impl FnMut(f64),
    ) -> Result<(), ParseError> {
        for _ in 0..n {
            let at = self.pos;
            let tok = self.token()?;
            let v: f64 = if t.is_float() {
                parse_float(tok)
            } else {
                tok.parse::<i64>().ok().map(|v| v as f64)
            }
            .ok_or_else(|| {
                ParseError::at_byte(
                    at,
                    format!("`{}` is not a number", super::number::excerpt(tok)),
                )
            })?;
            push(v);
        }
        // Move to the start of the next line (an empty block may have no
        // line: the next header follows at once).
        if n > 0 {
            while self.pos < self.data.len() && self.data[self.pos] != b'\n' {
                self.pos += 1;
            }
            self.pos = (self.pos + 1).min(self.data.len());
        }
        Ok(())
    }

    /// The bytes of `n` binary values of `t` (room checked), and the cursor
    /// past them and the newline the writer ends a block with.
    fn binary_block(&mut self, n: usize, t: Scalar) -> &'a [u8] {
        let data: &'a [u8] = self.data;
        let end = (self.pos + n * t.size()).min(data.len());
        let bytes = &data[self.pos..end];
        self.pos = end;
        if data.get(self.pos) == Some(&b'\n') {
            self.pos += 1;
        }
        bytes
    }

    /// `n` values of `t` as f32, in a vector from `spare` (room checked
    /// first): binary floats straight from their bytes, everything else
    /// through f64 ([`binary_f64`], [`Cursor::ascii_values`]), then narrowed.
    fn floats(&mut self, n: usize, t: Scalar, spare: &mut Spare) -> Result<Vec<f32>, ParseError> {
        self.check_room(n, t)?;
        let mut out = spare.floats(n);
        self.floats_into(n, t, &mut out)?;
        Ok(out)
    }

    /// [`Cursor::floats`] into `out` (room checked by the caller), ASCII
    /// values parsed straight into it.
    fn floats_into(&mut self, n: usize, t: Scalar, out: &mut Vec<f32>) -> Result<(), ParseError> {
        if self.binary {
            let b = self.binary_block(n, t);
            match t {
                Scalar::F32 => out.extend(
                    b.chunks_exact(4)
                        .map(|b| f32::from_be_bytes([b[0], b[1], b[2], b[3]])),
                ),
                _ => out.extend(b.chunks_exact(t.size()).map(|b| binary_f64(b, t) as f32)),
            }
        } else {
            self.ascii_values(n, t, |x| out.push(x as f32))?;
        }
        Ok(())
    }

    /// `n` values of `t` as integers, in a vector from `spare` (room checked
    /// first): binary integers up to 32 bits straight from their bytes,
    /// everything else through f64 ([`binary_f64`], [`Cursor::ascii_values`]),
    /// so 64-bit ones round as before.
    fn ints(&mut self, n: usize, t: Scalar, spare: &mut Spare) -> Result<Vec<i64>, ParseError> {
        self.check_room(n, t)?;
        let mut out = spare.ints(n);
        if self.binary {
            let b = self.binary_block(n, t);
            match t {
                Scalar::I32 => out.extend(
                    b.chunks_exact(4)
                        .map(|b| i64::from(i32::from_be_bytes([b[0], b[1], b[2], b[3]]))),
                ),
                _ => out.extend(b.chunks_exact(t.size()).map(|b| binary_f64(b, t) as i64)),
            }
        } else {
            self.ascii_values(n, t, |x| out.push(x as i64))?;
        }
        Ok(out)
    }

    /// `n` values of `t` as the cloud keeps them (floats for the float
    /// types, integers for the others), in a vector from `spare`.
    fn kept_values(
        &mut self,
        n: usize,
        t: Scalar,
        spare: &mut Spare,
    ) -> Result<Values, ParseError> {
        Ok(if t.is_float() {
            Values::Float(self.floats(n, t, spare)?)
        } else {
            Values::Int(self.ints(n, t, spare)?)
        })
    }

    fn skip_values(&mut self, n: usize, t: Scalar) -> Result<(), ParseError> {
        if self.binary {
            self.check_room(n, t)?;
            self.pos += n * t.size();
            if self.data.get(self.pos) == Some(&b'\n') {
                self.pos += 1;
            }
            Ok(())
        } else {
            self.check_room(n, t)?;
            self.ascii_values(n, t, |_| {})
        }
    }
}

/// One binary (big-endian) value of `t` as f64: exact for every integer type
/// up to 2^53 and for both float types.
fn binary_f64(b: &[u8], t: Scalar) -> f64 {
    match t {
        Scalar::U8 => f64::from(b[0]),
        Scalar::I8 => f64::from(b[0] as i8),
        Scalar::U16 => f64::from(u16::from_be_bytes([b[0], b[1]])),
        Scalar::I16 => f64::from(i16::from_be_bytes([b[0], b[1]])),
        Scalar::U32 => f64::from(u32::from_be_bytes([b[0], b[1], b[2], b[3]])),
        Scalar::I32 => f64::from(i32::from_be_bytes([b[0], b[1], b[2], b[3]])),
        Scalar::F32 => f64::from(f32::from_be_bytes([b[0], b[1], b[2], b[3]])),
        Scalar::U64 => u64::from_be_bytes(b.try_into().unwrap_or_default()) as f64,
        Scalar::I64 => i64::from_be_bytes(b.try_into().unwrap_or_default()) as f64,
        Scalar::F64 => f64::from_be_bytes(b.try_into().unwrap_or_default()),
    }
}

fn count(words: &[&str], i: usize, at: usize, what: &str) -> Result<usize, ParseError> {
    words
        .get(i)
        .and_then(|w| w.parse::<usize>().ok())
        .ok_or_else(|| {
            ParseError::at_byte(
                at,
                format!("expected a count for {what}, found {:?}", words.get(i)),
            )
        })
}

fn scalar(words: &[&str], i: usize, at: usize) -> Result<Scalar, ParseError> {
    let w = words.get(i).copied().unwrap_or("");
    Scalar::parse(w).ok_or_else(|| ParseError::at_byte(at, format!("unknown data type `{w}`")))
}

/// Parses a legacy VTK file; returns whether it was binary.
///
/// # Errors
/// Bad header, unsupported dataset, truncated or inconsistent blocks.
pub fn parse(data: &[u8]) -> Result<(bool, PointCloud), ParseError> {
    parse_with(data, &mut Spare::default())
}

/// [`parse`], decoding into vectors from `spare` (a reader's, kept from one
/// frame to the next).
///
/// # Errors
/// As [`parse`].
pub fn parse_with(data: &[u8], spare: &mut Spare) -> Result<(bool, PointCloud), ParseError> {
    let mut c = Cursor {
        data,
        pos: 0,
        binary: false,
    };
    let five = header(&mut c)?;
    let mut cloud = PointCloud::default();
    // Array names seen, for the duplicate check (a file may hold 100k).
    let mut names = std::collections::HashSet::new();
    let mut have_points = false;
    // The data section we are in: (is it POINT_DATA, rows per array).
    let mut section: Option<(bool, usize)> = None;
    while !c.at_end() {
        let at = c.pos;
        let w = c.words()?;
        let key = w[0].to_ascii_uppercase();
        match key.as_str() {
            "POINTS" => {
                let n = count(&w, 1, at, "POINTS")?;
                let t = scalar(&w, 2, at)?;
                // Into a spare positions vector (the water gives those
                // back), seen as its floats.
                let n3 = n.saturating_mul(3);
                c.check_room(n3, t)?;
                let mut v: Vec<f32> = bytemuck::allocation::cast_vec(spare.points(n));
                c.floats_into(n3, t, &mut v)?;
                cloud.positions = match bytemuck::allocation::try_cast_vec::<f32, [f32; 3]>(v) {
                    Ok(p) => p,
                    // Only if the vector grew to a capacity not a multiple of 3.
                    Err((_, v)) => v.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect(),
                };
                have_points = true;
            }
            "VERTICES" | "LINES" | "POLYGONS" | "TRIANGLE_STRIPS" | "CELLS" => {
                skip_cells(&mut c, &w, &key, at, five)?;
            }
            "CELL_TYPES" => {
                let n = count(&w, 1, at, "CELL_TYPES")?;
                c.skip_values(n, Scalar::I32)?;
            }
            "POINT_DATA" => {
                let n = count(&w, 1, at, "POINT_DATA")?;
                if n != cloud.len() {
                    return Err(ParseError::at_byte(
                        at,
                        format!("POINT_DATA {n} does not match POINTS {}", cloud.len()),
                    ));
                }
                section = Some((true, n));
            }
            "CELL_DATA" => {
                // Arrays that follow belong to cells: read past them.
                section = Some((false, count(&w, 1, at, "CELL_DATA")?));
            }
            "SCALARS"
            | "VECTORS"
            | "NORMALS"
            | "COLOR_SCALARS"
            | "TENSORS"
            | "TEXTURE_COORDINATES" => {
                let Some(section) = section else {
                    return Err(ParseError::at_byte(
                        at,
                        format!("{key} before POINT_DATA or CELL_DATA"),
                    ));
                };
                attribute(
                    &mut c,
                    &w,
                    &key,
                    at,
                    section,
                    (&mut cloud, &mut names),
                    spare,
                )?;
            }
            "FIELD" => field(&mut c, &w, at, section, (&mut cloud, &mut names), spare)?,
            "METADATA" => {
                // Skip to the blank line that ends the block.
                while c.pos < c.data.len() && !c.line()?.trim().is_empty() {}
            }
            other => {
                return Err(ParseError::at_byte(
                    at,
                    format!("unexpected keyword `{}`", super::number::excerpt(other)),
                ));
            }
        }
    }
    if !have_points {
        return Err(ParseError::at_byte(c.pos, "no POINTS block"));
    }
    Ok((c.binary, cloud))
}

/// The version line, the title, the encoding and the dataset; sets the
/// cursor's encoding and returns whether the file is version 5.
fn header(c: &mut Cursor<'_>) -> Result<bool, ParseError> {
    let first = c.line()?;
    if !first
        .to_ascii_lowercase()
        .starts_with("# vtk datafile version")
    {
        return Err(ParseError::at_byte(
            0,
            "not a legacy VTK file: the first line must be `# vtk DataFile Version ...`",
        ));
    }
    let five = first
        .split_ascii_whitespace()
        .nth(4)
        .is_some_and(|v| v.starts_with('5'));
    c.line()?; // title
    let at = c.pos;
    c.binary = match c.line()?.trim().to_ascii_uppercase().as_str() {
        "ASCII" => false,
        "BINARY" => true,
        other => {
            return Err(ParseError::at_byte(
                at,
                format!(
                    "expected ASCII or BINARY, found `{}`",
                    super::number::excerpt(other)
                ),
            ));
        }
    };
    let at = c.pos;
    let ds = c.words()?;
    let kind = ds
        .get(1)
        .map(|s| s.to_ascii_uppercase())
        .unwrap_or_default();
    if !ds[0].eq_ignore_ascii_case("DATASET")
        || !(kind == "POLYDATA" || kind == "UNSTRUCTURED_GRID")
    {
        return Err(ParseError::at_byte(
            at,
            format!(
                "dataset `{}` is not supported: expected POLYDATA or UNSTRUCTURED_GRID",
                ds.join(" ")
            ),
        ));
    }
    Ok(five)
}

/// Reads past a cell block (`w` is its header line, `key` its keyword).
fn skip_cells(
    c: &mut Cursor<'_>,
    w: &[&str],
    key: &str,
    at: usize,
    five: bool,
) -> Result<(), ParseError> {
    let n = count(w, 1, at, key)?;
    let size = count(w, 2, at, key)?;
    if five {
        // Version 5.1: `n` counts the offsets (cells + 1), then `size`
        // connectivity values, each block with its own type line.
        for (what, len) in [("OFFSETS", n), ("CONNECTIVITY", size)] {
            let at = c.pos;
            let h = c.words()?;
            if !h[0].eq_ignore_ascii_case(what) {
                return Err(ParseError::at_byte(
                    at,
                    format!("expected {what}, found `{}`", h[0]),
                ));
            }
            let t = scalar(&h, 1, at)?;
            c.skip_values(len, t)?;
        }
    } else {
        c.skip_values(size, Scalar::I32)?;
    }
    Ok(())
}

/// One array of a data section (`SCALARS`, `VECTORS`, ...): kept when the
/// section is the points', read past when it is the cells'.
fn attribute(
    c: &mut Cursor<'_>,
    w: &[&str],
    key: &str,
    at: usize,
    (is_points, rows): (bool, usize),
    (cloud, names): (&mut PointCloud, &mut std::collections::HashSet<String>),
    spare: &mut Spare,
) -> Result<(), ParseError> {
    let name = w.get(1).copied().unwrap_or("").to_owned();
    let (comps, t) = match key {
        "SCALARS" => (
            w.get(3).and_then(|s| s.parse().ok()).unwrap_or(1usize),
            scalar(w, 2, at)?,
        ),
        "VECTORS" | "NORMALS" => (3, scalar(w, 2, at)?),
        "TENSORS" => (9, scalar(w, 2, at)?),
        "TEXTURE_COORDINATES" => (count(w, 2, at, "TEXTURE_COORDINATES")?, scalar(w, 3, at)?),
        _ => (
            count(w, 2, at, "COLOR_SCALARS")?,
            if c.binary { Scalar::U8 } else { Scalar::F32 },
        ),
    };
    if key == "SCALARS" {
        // LOOKUP_TABLE line (optional in practice).
        let save = c.pos;
        let l = c.words()?;
        if !l[0].eq_ignore_ascii_case("LOOKUP_TABLE") {
            c.pos = save;
        }
    }
    let n = rows.saturating_mul(comps);
    if is_points {
        let v = c.kept_values(n, t, spare)?;
        push((cloud, names), name, comps, v, at)?;
    } else {
        c.skip_values(n, t)?;
    }
    Ok(())
}

/// A `FIELD` block: its arrays of one value per point are kept.
fn field(
    c: &mut Cursor<'_>,
    w: &[&str],
    at: usize,
    section: Option<(bool, usize)>,
    (cloud, names): (&mut PointCloud, &mut std::collections::HashSet<String>),
    spare: &mut Spare,
) -> Result<(), ParseError> {
    let arrays = count(w, 2, at, "FIELD")?;
    for _ in 0..arrays {
        let at = c.pos;
        let h = c.words()?;
        let name = h[0].to_owned();
        let comps = count(&h, 1, at, "a FIELD array's components")?;
        let tuples = count(&h, 2, at, "a FIELD array's tuples")?;
        let t = scalar(&h, 3, at)?;
        let n = comps.saturating_mul(tuples);
        if section.is_some_and(|(p, _)| p) && tuples == cloud.len() {
            let v = c.kept_values(n, t, spare)?;
            push((cloud, names), name, comps, v, at)?;
        } else {
            c.skip_values(n, t)?;
        }
    }
    Ok(())
}

fn push(
    (cloud, names): (&mut PointCloud, &mut std::collections::HashSet<String>),
    name: String,
    components: usize,
    values: Values,
    at: usize,
) -> Result<(), ParseError> {
    if !names.insert(name.clone()) {
        return Err(ParseError::at_byte(
            at,
            format!("array `{name}` appears twice"),
        ));
    }
    cloud.attributes.push(Attribute {
        name,
        components,
        values,
    });
    Ok(())
}
