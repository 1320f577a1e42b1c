//! Text tables: CSV with a header line, and XYZ (whitespace-separated, no
//! header, or a `#` comment line naming the columns).
//!
//! Columns `x y z` (or `px py pz`, `P.x P.y P.z`) are the positions; every
//! other column is a scalar attribute, integer when all its values are
//! integers. Lines starting with `#` (after the XYZ header) are comments.

use super::number::parse_float;
use super::{ParseError, PointCloud, Spare, Values};

/// Which text dialect.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dialect {
    /// Comma-separated, first line is the header.
    Csv,
    /// Whitespace-separated, no header: `x y z [vx vy vz] [more]`.
    Xyz,
}

/// The fields of a line: comma-separated and trimmed (CSV), or separated
/// by whitespace or commas (XYZ).
fn fields(line: &str, d: Dialect) -> impl Iterator<Item = &str> {
    let (csv, xyz) = match d {
        Dialect::Csv => (Some(line.split(',').map(str::trim)), None),
        Dialect::Xyz => (
            None,
            Some(
                line.split(|c: char| c.is_ascii_whitespace() || c == ',')
                    .filter(|s| !s.is_empty()),
            ),
        ),
    };
    csv.into_iter().flatten().chain(xyz.into_iter().flatten())
}

fn split(line: &str, d: Dialect) -> Vec<&str> {
    fields(line, d).collect()
}

/// Parses a CSV or XYZ file.
///
/// # Errors
/// Missing position columns, a row with the wrong number of fields, a
/// field that is not a number; each names its line.
pub fn parse(data: &[u8], d: Dialect) -> Result<PointCloud, ParseError> {
    parse_with(data, d, &mut Spare::default())
}

/// [`parse`], the columns parsed into vectors from `spare` where it has
/// them (and given back), the cloud's too.
///
/// # Errors
/// As [`parse`].
pub fn parse_with(data: &[u8], d: Dialect, spare: &mut Spare) -> Result<PointCloud, ParseError> {
    let text = std::str::from_utf8(data).map_err(|e| {
        let line = data[..e.valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1;
        ParseError::at_line(line, "not UTF-8 text")
    })?;
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim()));
    let (header, first_row) = read_header(&mut lines, d);
    let rows = first_row
        .into_iter()
        .chain(lines.filter(|(_, l)| !l.is_empty() && !l.starts_with('#')));
    // Room for as many rows as the text has lines, so the columns do not
    // grow (a pass over the bytes: cheap next to parsing the numbers).
    let lines_in = text.bytes().filter(|&b| b == b'\n').count() + 1;
    let mut table = Table {
        width: header.as_ref().map(Vec::len),
        cols: Vec::new(),
        int_col: Vec::new(),
        rows: lines_in,
    };
    if let Some(w) = table.width {
        table.columns(w, spare);
    }
    for (n, l) in rows {
        if let Err(e) = table.push_row(n, l, d, spare) {
            for c in table.cols {
                spare.give_doubles(c);
            }
            return Err(e);
        }
    }
    let names = header.unwrap_or_else(|| default_names(table.width.unwrap_or(0)));
    let find = |cands: &[&str]| {
        names
            .iter()
            .position(|n| cands.iter().any(|c| n.eq_ignore_ascii_case(c)))
    };
    let (Some(ix), Some(iy), Some(iz)) = (
        find(&["x", "px", "P.x", "P[0]"]),
        find(&["y", "py", "P.y", "P[1]"]),
        find(&["z", "pz", "P.z", "P[2]"]),
    ) else {
        return Err(ParseError::at_line(
            1,
            format!("no x, y, z columns (found: {})", names.join(", ")),
        ));
    };
    // An empty column has no type to infer: call it float.
    let Table { cols, int_col, .. } = table;
    let columns: Vec<(String, bool)> = names
        .iter()
        .enumerate()
        .map(|(k, name)| (name.clone(), !int_col[k] || cols[k].is_empty()))
        .collect();
    let cloud = super::cloud_from_columns(cols, &columns, [ix, iy, iz], spare);
    Ok(cloud)
}

/// The header's names, if the file has a header, and (XYZ) the first data
/// row, which the search for a header comment read; `lines` is left after
/// them.
fn read_header<'a>(
    lines: &mut impl Iterator<Item = (usize, &'a str)>,
    d: Dialect,
) -> (Option<Vec<String>>, Option<(usize, &'a str)>) {
    let mut header = None;
    match d {
        Dialect::Csv => {
            for (_, l) in lines.by_ref() {
                if l.is_empty() || l.starts_with('#') {
                    continue;
                }
                header = Some(
                    split(l, d)
                        .iter()
                        .map(|s| s.trim_matches('"').to_owned())
                        .collect(),
                );
                break;
            }
            (header, None)
        }
        Dialect::Xyz => {
            for (n, l) in lines.by_ref() {
                if l.is_empty() {
                    continue;
                }
                if let Some(rest) = l.strip_prefix('#') {
                    if header.is_none() && rest.split_ascii_whitespace().any(|w| w == "x") {
                        header = Some(split(rest, d).iter().map(|s| (*s).to_owned()).collect());
                    }
                    continue;
                }
                return (header, Some((n, l)));
            }
            (header, None)
        }
    }
}

/// The names of a file without a header: `x y z vx vy vz`, then `c6`, ...
fn default_names(width: usize) -> Vec<String> {
    (0..width)
        .map(|k| match k {
            0 => "x".into(),
            1 => "y".into(),
            2 => "z".into(),
            3 => "vx".into(),
            4 => "vy".into(),
            5 => "vz".into(),
            k => format!("c{k}"),
        })
        .collect()
}

/// The columns parsed so far: their width (the header's, else the first
/// row's), each column's numbers, and whether every field of it was a whole
/// number.
struct Table {
    width: Option<usize>,
    cols: Vec<Vec<f64>>,
    int_col: Vec<bool>,
    /// Rows to make room for (the text's lines).
    rows: usize,
}

impl Table {
    /// `w` empty columns, from `spare`.
    fn columns(&mut self, w: usize, spare: &mut Spare) {
        self.cols.extend((0..w).map(|_| spare.doubles(self.rows)));
        self.int_col = vec![true; w];
    }

    /// Parses row `l` (line `n`) into the columns, which come from `spare`
    /// at the first row. A row of the wrong width is told as such, before
    /// any field that is not a number.
    fn push_row(
        &mut self,
        n: usize,
        l: &str,
        d: Dialect,
        spare: &mut Spare,
    ) -> Result<(), ParseError> {
        let w = match self.width {
            Some(w) => w,
            None => *self.width.insert(fields(l, d).count()),
        };
        if self.cols.is_empty() {
            self.columns(w, spare);
        }
        // One pass over the fields.
        let mut k = 0;
        let mut bad = None;
        let mut more = false;
        for tok in fields(l, d) {
            if k == w {
                more = true;
                break;
            }
            let Some(v) = parse_float(tok) else {
                bad = Some((k, tok));
                break;
            };
            if self.int_col[k] && tok.parse::<i64>().is_err() {
                self.int_col[k] = false;
            }
            self.cols[k].push(v);
            k += 1;
        }
        if bad.is_none() && !more && k == w {
            return Ok(());
        }
        let found = fields(l, d).count();
        if found != w {
            return Err(ParseError::at_line(
                n,
                format!("{found} fields, expected {w}"),
            ));
        }
        let (k, tok) = bad.unwrap_or((0, ""));
        Err(ParseError::at_line(
            n,
            format!(
                "field {} `{}` is not a number",
                k + 1,
                super::number::excerpt(tok)
            ),
        ))
    }
}

/// Encodes a cloud as CSV (with a header) or XYZ (a `#` header comment).
#[must_use]
pub fn encode(cloud: &PointCloud, d: Dialect) -> String {
    let mut out = Vec::new();
    encode_into(cloud, d, &mut out);
    // Numbers and the attributes' names (strings): always UTF-8.
    String::from_utf8(out).unwrap_or_else(|e| String::from_utf8_lossy(e.as_bytes()).into_owned())
}

/// [`encode`] into `out` (cleared first), a buffer kept from one frame to
/// the next.
pub fn encode_into(cloud: &PointCloud, d: Dialect, out: &mut Vec<u8>) {
    use std::io::Write as _;
    let sep = if d == Dialect::Csv { "," } else { " " };
    let mut names = vec!["x".to_owned(), "y".to_owned(), "z".to_owned()];
    for a in &cloud.attributes {
        names.extend(super::component_names(a));
    }
    out.clear();
    out.reserve(cloud.len() * 16 * names.len());
    if d == Dialect::Xyz {
        out.extend_from_slice(b"# ");
    }
    out.extend_from_slice(names.join(sep).as_bytes());
    out.push(b'\n');
    for i in 0..cloud.len() {
        let p = cloud.positions[i];
        let _ = write!(out, "{:?}{sep}{:?}{sep}{:?}", p[0], p[1], p[2]);
        for a in &cloud.attributes {
            let k = a.components;
            match &a.values {
                Values::Float(v) => {
                    for x in &v[i * k..(i + 1) * k] {
                        let _ = write!(out, "{sep}{x:?}");
                    }
                }
                Values::Int(v) => {
                    for x in &v[i * k..(i + 1) * k] {
                        let _ = write!(out, "{sep}{x}");
                    }
                }
            }
        }
        out.push(b'\n');
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bad_row_is_told_by_its_width_first_then_by_its_field() {
        let err = |text: &str, d| parse(text.as_bytes(), d).unwrap_err().to_string();
        let csv = "x,y,z,id\n0,1,2,3\n";
        for (rows, want) in [
            ("0,1,2,3,4", "line 3: 5 fields, expected 4"),
            ("0,1,x,3,4", "line 3: 5 fields, expected 4"),
            ("0,1,2", "line 3: 3 fields, expected 4"),
            ("0,x,2", "line 3: 3 fields, expected 4"),
            ("0,1,2,x", "line 3: field 4 `x` is not a number"),
        ] {
            let e = err(&format!("{csv}{rows}\n"), Dialect::Csv);
            assert!(e.contains(want), "{rows}: {e}");
        }
        let e = err("0 1 2\n0 1\n", Dialect::Xyz);
        assert!(e.contains("line 2: 2 fields, expected 3"), "{e}");
        let c = parse(b"0 1 2 7\n3 4 5 8\n", Dialect::Xyz).unwrap();
        assert_eq!(c.positions, vec![[0.0, 1.0, 2.0], [3.0, 4.0, 5.0]]);
        assert_eq!(c.ints(&["vx"]).map(|(_, v)| v.to_vec()), Some(vec![7, 8]));
    }
}
