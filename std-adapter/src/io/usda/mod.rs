//! Reading OpenUSD text (`.usda`) water: the points of one `Points` prim, a
//! file a frame, as Houdini Solaris, Omniverse or Pixar's `pxr` write them.
//!
//! The layer is read as USD's text grammar has it: layer metadata, prims
//! (`def`, `over`, `class`, nested, with their metadata), properties
//! (`TYPE[] name = value`, `.timeSamples`, `.connect`, `rel`), variant
//! sets and `reorder` statements; what is not water is skipped by its
//! brackets. The water is the one `Points` prim's `points`, with its
//! `velocities` and `ids` where present (and `widths` as `radius`, and each
//! array primvar of numbers with a value a point, by its name): the default
//! value, or the one time
//! sample (or the sample at the layer's start time code, when start and end
//! agree). Composition (references, payloads, sublayers, variants) is not
//! followed, and a prim under a transform (`xformOp`) is refused: its points
//! are not where they are written.

mod lex;
#[cfg(test)]
mod tests;

use lex::{Lexer, Tok};

use super::{Attribute, ParseError, PointCloud, Values, number};

/// Deepest nesting of prims and brackets read: a layer deeper is refused,
/// not recursed into.
pub(super) const MAX_DEPTH: usize = 512;

/// Where a wanted property's value is: its offset, and whether it is a
/// dictionary of time samples.
#[derive(Clone, Copy, Debug)]
struct Value {
    at: usize,
    sampled: bool,
}

/// A `Points` prim found, and the offsets of its water's values.
#[derive(Debug, Default)]
struct Prim {
    path: String,
    points: Option<Value>,
    velocities: Option<Value>,
    ids: Option<Value>,
    /// `widths`: twice the radii.
    widths: Option<Value>,
    /// Array primvars of numbers: the name after `primvars:`, the value,
    /// the components and whether they are integers.
    primvars: Vec<(String, Value, usize, bool)>,
    /// A transform on it or above it.
    moved: bool,
}

/// The components and integer-ness of an array type's numbers, for the
/// types a primvar of numbers has; `None` for the rest (tokens, strings,
/// matrices), which are skipped.
fn number_type(ty: &[u8]) -> Option<(usize, bool)> {
    Some(match ty {
        b"float" | b"double" | b"half" => (1, false),
        b"int" | b"int64" | b"uint" | b"uint64" => (1, true),
        b"float2" | b"double2" | b"texCoord2f" | b"texCoord2d" => (2, false),
        b"float3" | b"double3" | b"vector3f" | b"vector3d" | b"normal3f" | b"point3f"
        | b"color3f" => (3, false),
        b"int3" => (3, true),
        b"float4" | b"double4" | b"color4f" => (4, false),
        _ => return None,
    })
}

/// What a read of the layer found.
#[derive(Debug, Default)]
struct Layer {
    prims: Vec<Prim>,
    /// The layer's start and end time codes, where given.
    start: Option<f64>,
    end: Option<f64>,
}

/// When a frame's values are read: the time code (else the default value,
/// or the one sample), and the samples of the layer's sampled values where
/// they were listed once ([`Index`]).
#[derive(Clone, Copy)]
struct At<'a> {
    time: Option<f64>,
    index: Option<&'a Index>,
}

/// A layer read once for all its frames: its prims and, for each sampled
/// value of theirs, each sample's time code and offset. A frame is then
/// read from its samples' offsets alone ([`parse_indexed`]), not by reading
/// the layer through again.
#[derive(Debug, Default)]
pub struct Index {
    layer: Layer,
    /// By the value's offset, in order.
    samples: Vec<(usize, Vec<(f64, usize)>)>,
}

/// The [`Index`] of a layer.
///
/// # Errors
/// As [`parse`].
pub fn index(raw: &[u8]) -> Result<Index, ParseError> {
    let layer = layer_of(raw)?;
    let mut samples = Vec::new();
    for prim in &layer.prims {
        let values = [prim.points, prim.velocities, prim.ids, prim.widths]
            .into_iter()
            .flatten()
            .chain(prim.primvars.iter().map(|p| p.1));
        for v in values.filter(|v| v.sampled) {
            samples.push((v.at, samples_of(raw, v)?));
        }
    }
    samples.sort_by_key(|s| s.0);
    Ok(Index { layer, samples })
}

/// [`parse_at`] through the layer's [`Index`] (of these same bytes).
///
/// # Errors
/// As [`parse_at`].
pub fn parse_indexed(
    raw: &[u8],
    index: &Index,
    want: Option<u64>,
    time: Option<f64>,
) -> Result<PointCloud, ParseError> {
    water(
        raw,
        &index.layer,
        want,
        At {
            time,
            index: Some(index),
        },
    )
}

/// Parses a `.usda` file's water.
///
/// # Errors
/// A [`ParseError`] with the byte offset: not USD text, a grammar the reader
/// cannot follow, no `Points` prim (or several: they are named), or points
/// whose values do not read.
pub fn parse(raw: &[u8]) -> Result<PointCloud, ParseError> {
    parse_with(raw, None)
}

/// The key a prim's path is chosen by (`--usd-prim`): a hash of its text.
#[must_use]
pub fn prim_key(path: &str) -> u64 {
    xxhash_rust::xxh3::xxh3_64(path.as_bytes())
}

/// [`parse`], the water read from the `Points` prim whose path has the key
/// `prim` ([`prim_key`]), or from the layer's one `Points` prim.
///
/// # Errors
/// As [`parse`]; also when no `Points` prim has that path (the layer's are
/// named).
pub fn parse_with(raw: &[u8], want: Option<u64>) -> Result<PointCloud, ParseError> {
    parse_at(raw, want, None)
}

/// [`parse_with`], the time-sampled values taken at time code `time` (a
/// frame of a layer that holds a whole sequence, [`time_codes`]); a value
/// with one sample holds at every time, as in USD.
///
/// # Errors
/// As [`parse_with`]; also when a value with several samples has none at
/// `time`.
pub fn parse_at(
    raw: &[u8],
    want: Option<u64>,
    time: Option<f64>,
) -> Result<PointCloud, ParseError> {
    let layer = layer_of(raw)?;
    water(raw, &layer, want, At { time, index: None })
}

/// The time codes of the `points` samples of the layer's `Points` prims,
/// in order: a layer that holds a whole sequence has one a frame. Empty
/// when no prim's points are time-sampled, or hold one sample.
///
/// # Errors
/// As [`parse`].
pub fn time_codes(raw: &[u8]) -> Result<Vec<f64>, ParseError> {
    let layer = layer_of(raw)?;
    let mut codes = Vec::new();
    for prim in &layer.prims {
        if let Some(v) = prim.points.filter(|v| v.sampled) {
            let times = samples_of(raw, v)?;
            if times.len() > 1 {
                codes.extend(times.into_iter().map(|(t, _)| t));
            }
        }
    }
    codes.sort_by(f64::total_cmp);
    codes.dedup();
    Ok(codes)
}

/// The layer's prims and time codes, read through.
fn layer_of(raw: &[u8]) -> Result<Layer, ParseError> {
    if !raw.starts_with(b"#usda ") {
        return Err(ParseError::at_byte(
            0,
            if raw.starts_with(b"PXR-USDC") {
                "a binary USD (.usdc) file: aerate reads USD text; save the layer as .usda"
                    .to_owned()
            } else {
                format!(
                    "not a USD text file: it starts {}, not `#usda 1.0`",
                    number::show_bytes(&raw[..raw.len().min(8)])
                )
            },
        ));
    }
    let mut lx = Lexer { b: raw, i: 0 };
    let mut layer = Layer::default();
    if lx.peek()? == Tok::Punct(b'(') {
        let at = lx.next()?.1;
        layer_metadata(&mut lx, &mut layer, at)?;
    }
    loop {
        match lx.next()? {
            (Tok::End, _) => break,
            (Tok::Word(b"def" | b"over" | b"class"), _) => prim(&mut lx, &mut layer, "", false, 1)?,
            (_, at) => return Err(lx.err(at, "expected a prim (`def`, `over` or `class`)")),
        }
    }
    Ok(layer)
}

/// The layer's metadata, after its `(`: the start and end time codes kept.
fn layer_metadata(lx: &mut Lexer<'_>, layer: &mut Layer, open: usize) -> Result<(), ParseError> {
    loop {
        match lx.next()? {
            (Tok::Punct(b')'), _) => return Ok(()),
            (Tok::Word(key @ (b"startTimeCode" | b"endTimeCode")), at) => {
                lx.expect(b'=', "after a time code's name")?;
                let (Tok::Word(v), vat) = lx.next()? else {
                    return Err(lx.err(at, "a time code is not a number"));
                };
                let t = std::str::from_utf8(v)
                    .ok()
                    .and_then(number::parse_float)
                    .ok_or_else(|| lx.err(vat, "a time code is not a number"))?;
                if key == b"startTimeCode" {
                    layer.start = Some(t);
                } else {
                    layer.end = Some(t);
                }
            }
            (Tok::Word(_), _) => {
                if lx.peek()? == Tok::Punct(b'=') {
                    lx.next()?;
                    lx.skip_value()?;
                }
            }
            (Tok::Str(_) | Tok::Other | Tok::Punct(b',' | b';'), _) => {}
            (Tok::Punct(c @ (b'(' | b'[' | b'{')), at) => lx.skip_group(c, at)?,
            (Tok::End, _) => return Err(lx.err(open, "the layer's metadata is not closed")),
            (_, at) => return Err(lx.err(at, "unexpected in the layer's metadata")),
        }
    }
}

/// One prim, after its specifier: its type and name, metadata, and body
/// (nested prims and properties).
fn prim(
    lx: &mut Lexer<'_>,
    layer: &mut Layer,
    parent: &str,
    moved_above: bool,
    depth: usize,
) -> Result<(), ParseError> {
    let (mut tok, mut at) = lx.next()?;
    let mut type_name: &[u8] = b"";
    if let Tok::Word(t) = tok {
        type_name = t;
        (tok, at) = lx.next()?;
    }
    let Tok::Str(name) = tok else {
        return Err(lx.err(at, "expected the prim's name, in quotes"));
    };
    if depth > MAX_DEPTH {
        return Err(lx.err(at, "prims nested too deep"));
    }
    let path = format!("{parent}/{}", String::from_utf8_lossy(name));
    if lx.peek()? == Tok::Punct(b'(') {
        let open = lx.next()?.1;
        lx.skip_group(b'(', open)?;
    }
    lx.expect(b'{', "to open the prim's body")?;
    let mut me = Prim {
        path,
        moved: moved_above,
        ..Prim::default()
    };
    loop {
        let (tok, at) = lx.next()?;
        let Tok::Word(w) = tok else {
            if tok == Tok::Punct(b'}') {
                break;
            }
            if tok == Tok::Punct(b';') {
                continue;
            }
            return Err(lx.err(at, "expected a property, a prim or `}`"));
        };
        match w {
            b"def" | b"over" | b"class" => {
                // A nested prim: read now, with this prim's transform known
                // so far (USD writes properties before children).
                prim(lx, layer, &me.path.clone(), me.moved, depth + 1)?;
            }
            b"variantSet" => {
                lx.next()?;
                lx.expect(b'=', "after the variant set's name")?;
                let open = lx.expect(b'{', "to open the variant set")?;
                lx.skip_group(b'{', open)?;
            }
            b"reorder" => {
                lx.next()?;
                lx.expect(b'=', "after `reorder`")?;
                lx.skip_value()?;
            }
            _ => property(lx, w, &mut me)?,
        }
    }
    if type_name == b"Points" {
        layer.prims.push(me);
    }
    Ok(())
}

/// One property, from its first word: qualifiers, type, name, value,
/// metadata. The water's values are noted, not read.
fn property(lx: &mut Lexer<'_>, first: &[u8], me: &mut Prim) -> Result<(), ParseError> {
    let mut w = first;
    while matches!(
        w,
        b"custom"
            | b"uniform"
            | b"varying"
            | b"config"
            | b"prepend"
            | b"append"
            | b"delete"
            | b"add"
    ) {
        let (t, at) = lx.next()?;
        let Tok::Word(next) = t else {
            return Err(lx.err(at, "expected a property's type"));
        };
        w = next;
    }
    let rel = w == b"rel";
    let ty = w;
    let mut array = false;
    if !rel && lx.peek()? == Tok::Punct(b'[') {
        lx.next()?;
        lx.expect(b']', "after `[` in an array type")?;
        array = true;
    }
    let (t, at) = lx.next()?;
    let Tok::Word(name) = t else {
        return Err(lx.err(at, "expected a property's name"));
    };
    if name.starts_with(b"xformOp:") || name == b"xformOpOrder" {
        me.moved = true;
    }
    if lx.peek()? == Tok::Punct(b'=') {
        lx.next()?;
        let at = lx.i;
        let (base, sampled) = match name.strip_suffix(b".timeSamples") {
            Some(base) => (base, true),
            None => (name, false),
        };
        let v = Some(Value { at, sampled });
        match base {
            b"points" if !rel => me.points = v,
            b"velocities" if !rel => me.velocities = v,
            b"ids" if !rel => me.ids = v,
            b"widths" if array => me.widths = v,
            _ => {
                let primvar = base
                    .strip_prefix(b"primvars:")
                    .filter(|n| !n.contains(&b':') && array);
                if let (Some(n), Some((k, int)), Some(v)) = (primvar, number_type(ty), v) {
                    me.primvars
                        .push((String::from_utf8_lossy(n).into_owned(), v, k, int));
                }
            }
        }
        lx.skip_value()?;
    }
    if lx.peek()? == Tok::Punct(b'(') {
        let open = lx.next()?.1;
        lx.skip_group(b'(', open)?;
    }
    Ok(())
}

/// The chosen prim's water as a cloud.
fn water(
    raw: &[u8],
    layer: &Layer,
    want: Option<u64>,
    at: At<'_>,
) -> Result<PointCloud, ParseError> {
    let names = || {
        let names: Vec<&str> = layer.prims.iter().map(|p| p.path.as_str()).collect();
        if names.is_empty() {
            "none".to_owned()
        } else {
            names.join(", ")
        }
    };
    if let Some(key) = want {
        let Some(prim) = layer.prims.iter().find(|p| prim_key(&p.path) == key) else {
            return Err(ParseError::new(format!(
                "no `Points` prim at the path --usd-prim gives; the layer's Points prims: {}",
                names()
            )));
        };
        return points_of(raw, layer, prim, at);
    }
    let prim = match layer.prims.as_slice() {
        [] => {
            return Err(ParseError::new(
                "no `Points` prim in the layer (aerate reads water from one UsdGeomPoints prim's points)",
            ));
        }
        [one] => one,
        many => {
            return Err(ParseError::new(format!(
                "{} `Points` prims ({}): aerate reads water from one; name it with --usd-prim",
                many.len(),
                names()
            )));
        }
    };
    points_of(raw, layer, prim, at)
}

/// The water of `prim`, at time code `time` if given, else at the layer's
/// start time code when its end is the same.
fn points_of(raw: &[u8], layer: &Layer, prim: &Prim, at: At<'_>) -> Result<PointCloud, ParseError> {
    if prim.moved {
        return Err(ParseError::new(format!(
            "the points of {} are under a transform (xformOp): aerate reads them as written; flatten the transforms when exporting",
            prim.path
        )));
    }
    let Some(points) = prim.points else {
        return Err(ParseError::new(format!(
            "{} has no `points` value",
            prim.path
        )));
    };
    let time = At {
        time: at.time.or(layer.start.filter(|s| Some(*s) == layer.end)),
        ..at
    };
    let positions = read_array(raw, points, time, (3, f32_of))?;
    let n = positions.len() / 3;
    let mut cloud = PointCloud {
        positions: positions
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect(),
        attributes: Vec::new(),
    };
    if let Some(v) = prim.velocities {
        let values = read_array(raw, v, time, (3, f32_of))?;
        if values.len() != 3 * n {
            return Err(ParseError::at_byte(
                v.at,
                format!("{} velocities for {n} points", values.len() / 3),
            ));
        }
        cloud.attributes.push(Attribute {
            name: "velocity".into(),
            components: 3,
            values: Values::Float(values),
        });
    }
    // Widths as radii, and the primvars with a value a point, under their
    // own names: what is not water is read where it can be, and left out
    // where it cannot (another size, a constant, values of another kind).
    if let Some(v) = prim.widths
        && let Ok(w) = read_array(raw, v, time, (1, f32_of))
        && w.len() == n
    {
        cloud.attributes.push(Attribute {
            name: "radius".into(),
            components: 1,
            values: Values::Float(w.iter().map(|x| 0.5 * x).collect()),
        });
    }
    for (name, v, k, int) in &prim.primvars {
        if cloud.attributes.iter().any(|a| &a.name == name)
            || ["velocity", "id"].contains(&name.as_str())
        {
            continue;
        }
        let values = if *int {
            read_array(raw, *v, time, (*k, i64_of)).map(Values::Int)
        } else {
            read_array(raw, *v, time, (*k, f32_of)).map(Values::Float)
        };
        let Ok(values) = values else {
            continue;
        };
        let len = match &values {
            Values::Float(x) => x.len(),
            Values::Int(x) => x.len(),
        };
        if len == n * k {
            cloud.attributes.push(Attribute {
                name: name.clone(),
                components: *k,
                values,
            });
        }
    }
    if let Some(v) = prim.ids {
        let ids = read_array(raw, v, time, (1, i64_of))?;
        if ids.len() != n {
            return Err(ParseError::at_byte(
                v.at,
                format!("{} ids for {n} points", ids.len()),
            ));
        }
        cloud.attributes.push(Attribute {
            name: "id".into(),
            components: 1,
            values: Values::Int(ids),
        });
    }
    Ok(cloud)
}

/// The numbers of an array value at `v` (tuples of `k` flattened):
/// the default value, or the one time sample, or the sample at `time`.
fn read_array<T>(
    raw: &[u8],
    v: Value,
    at: At<'_>,
    (k, parse): (usize, fn(&str) -> Option<T>),
) -> Result<Vec<T>, ParseError> {
    let mut lx = Lexer { b: raw, i: v.at };
    if !v.sampled {
        return numbers(&mut lx, k, parse);
    }
    let listed = at.index.and_then(|ix| {
        ix.samples
            .binary_search_by_key(&v.at, |s| s.0)
            .ok()
            .map(|i| &ix.samples[i].1)
    });
    let read;
    let samples = match listed {
        Some(s) => s,
        None => {
            read = samples_of(raw, v)?;
            &read
        }
    };
    let time = at.time;
    let pick = match (samples.as_slice(), time) {
        ([one], _) => Some(one.1),
        (many, Some(t)) => many.iter().find(|s| s.0 == t).map(|s| s.1),
        _ => None,
    };
    let Some(at) = pick else {
        return Err(ParseError::at_byte(
            v.at,
            match time {
                Some(t) => format!("{} time samples, none at time code {t}", samples.len()),
                None => format!(
                    "{} time samples: give the file alone as the input (-i water.usda) to read one frame a time code, or write the water a file a frame",
                    samples.len()
                ),
            },
        ));
    };
    lx.i = at;
    numbers(&mut lx, k, parse)
}

/// The time samples of the sampled value at `v`: each one's time code and
/// the offset of its value.
fn samples_of(raw: &[u8], v: Value) -> Result<Vec<(f64, usize)>, ParseError> {
    let mut lx = Lexer { b: raw, i: v.at };
    let open = lx.expect(b'{', "to open the time samples")?;
    let mut samples: Vec<(f64, usize)> = Vec::new();
    loop {
        match lx.next()? {
            (Tok::Punct(b'}'), _) => break,
            (Tok::Punct(b','), _) => {}
            (Tok::Word(t), at) => {
                // `t:` comes as one word with its colon.
                let t = t
                    .strip_suffix(b":")
                    .ok_or_else(|| lx.err(at, "expected `time: value`"))?;
                let t = std::str::from_utf8(t)
                    .ok()
                    .and_then(number::parse_float)
                    .ok_or_else(|| lx.err(at, "a time sample's time is not a number"))?;
                samples.push((t, lx.i));
                lx.skip_value()?;
            }
            (Tok::End, _) => return Err(lx.err(open, "the time samples are not closed")),
            (_, at) => return Err(lx.err(at, "expected `time: value`")),
        }
    }
    Ok(samples)
}

/// An f32 as its text gives it, rounded once (as USD reads a `float`).
fn f32_of(s: &str) -> Option<f32> {
    s.parse::<f32>()
        .ok()
        .or_else(|| number::parse_float(s).map(|x| x as f32))
}

/// A whole number (`int`, `int64`).
fn i64_of(s: &str) -> Option<i64> {
    s.parse::<i64>().ok()
}

/// A `[...]` of numbers (`k` = 1) or of `k`-tuples, flattened, each read by
/// `parse`.
fn numbers<T>(
    lx: &mut Lexer<'_>,
    k: usize,
    parse: fn(&str) -> Option<T>,
) -> Result<Vec<T>, ParseError> {
    let open = lx.expect(b'[', "to open an array")?;
    let mut out = Vec::new();
    let read = |lx: &mut Lexer<'_>, out: &mut Vec<T>| -> Result<(), ParseError> {
        let (t, at) = lx.next()?;
        let Tok::Word(w) = t else {
            return Err(lx.err(at, "expected a number"));
        };
        let x = std::str::from_utf8(w).ok().and_then(parse).ok_or_else(|| {
            lx.err(
                at,
                format!("{} is not a number of its type", String::from_utf8_lossy(w)),
            )
        })?;
        out.push(x);
        Ok(())
    };
    loop {
        match lx.peek()? {
            Tok::Punct(b']') => {
                lx.next()?;
                return Ok(out);
            }
            Tok::Punct(b',') => {
                lx.next()?;
            }
            Tok::End => return Err(lx.err(open, "an array is not closed")),
            _ if k == 1 => read(lx, &mut out)?,
            _ => {
                lx.expect(b'(', "to open a tuple")?;
                for j in 0..k {
                    if j > 0 {
                        lx.expect(b',', "between a tuple's numbers")?;
                    }
                    read(lx, &mut out)?;
                }
                lx.expect(b')', &format!("after a tuple's {k} numbers"))?;
            }
        }
    }
}
