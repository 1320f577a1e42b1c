//! Particle files: one module per format, a common in-memory point cloud,
//! and atomic writes.
//!
//! Every reader takes the whole file as bytes and checks each count against
//! the bytes that are left before it allocates; every error names the file,
//! and the byte offset or line where it went wrong.

use std::fs;
use std::path::Path;

pub mod bgeo;
mod bytes;
pub mod csv;
mod encode;
mod encode_error;
mod gunzip;
mod number;
pub mod pdc;
pub mod ply;
pub mod realflow;
mod spare;
pub mod uni;
pub mod usd;
pub mod usda;
pub mod vtk;

mod atomic;
mod cloud;
mod error;
mod format;

pub use atomic::{Pending, remove_stale_temporaries, write_atomic, write_pending};
pub(crate) use cloud::cloud_from_columns;
pub use cloud::{Attribute, PointCloud, Values, component_names};
pub use encode::{Encoder, encode};
pub use encode_error::EncodeError;
pub use error::{IoError, Location, ParseError};
pub use format::{EXTENSION_LIST, EXTENSIONS, Format};

pub use bytes::Reader;
pub use spare::Spare;

const GZIP_MAGIC: [u8; 2] = [0x1f, 0x8b];

/// Reads a particle file, choosing the parser by extension and checking the
/// magic bytes. A `.bgeo` that is really gzip is decompressed.
///
/// # Errors
/// An [`IoError`] naming the file and, where it applies, the byte or line.
pub fn read(path: &Path) -> Result<(Format, PointCloud), IoError> {
    read_with(path, &mut ReadBuffers::default())
}

/// [`read`] into `buffers` (whatever they held before), as a reader of a
/// sequence reads frame after frame.
///
/// # Errors
/// As [`read`].
pub fn read_with(path: &Path, buffers: &mut ReadBuffers) -> Result<(Format, PointCloud), IoError> {
    read_through(path, buffers, false).map(|(f, c, _)| (f, c))
}

/// [`read`], with [`content_hash`] of the file's bytes (as stored, before
/// any decompression).
///
/// # Errors
/// As [`read`].
pub fn read_hashed(path: &Path) -> Result<(Format, PointCloud, u64), IoError> {
    read_hashed_with(path, &mut ReadBuffers::default())
}

/// The buffers of [`read_hashed_with`]: a file's bytes and, for gzip, its
/// inflated bytes, kept from one frame to the next (a reader of a sequence
/// fills the same memory each frame, instead of mapping new pages in).
#[derive(Debug, Default)]
pub struct ReadBuffers {
    raw: Vec<u8>,
    /// A gzip BGEO's inflated bytes (a store whose length is its high-water
    /// mark: see [`gunzip::Stream::read`]), and the inflater.
    inflated: Vec<u8>,
    gunzip: gunzip::Gunzip,
    /// A Mantaflow cache's velocity file beside its particles
    /// (`pVel_####.uni`): its bytes and its inflated bytes.
    side: Vec<u8>,
    side_inflated: Vec<u8>,
    /// Vectors the next cloud may be decoded into.
    pub spare: Spare,
    /// The `Points` prim a `.usda` frame's water is read from, by the key
    /// of its path ([`usda::prim_key`], `--usd-prim`); `None`: the layer's
    /// one `Points` prim.
    pub usd_prim: Option<u64>,
    /// The time code a `.usda` frame's water is read at, for a layer that
    /// holds a whole sequence ([`usda::time_codes`]); `None`: its default
    /// values, or its one sample.
    pub usd_time: Option<f64>,
    /// The last time-sampled layer read, by its bytes' hash, and its
    /// samples' offsets ([`usda::Index`]): its next frame is read from them.
    usd_index: Option<(u64, usda::Index)>,
}

/// [`parse`] through `buffers`: a gzip BGEO inflated into their inflated
/// bytes, the cloud decoded into their spare vectors (which a caller that
/// reads frame after frame fills again with [`Spare::give_cloud`]).
///
/// # Errors
/// As [`parse`].
pub fn parse_kept(
    format: Format,
    raw: &[u8],
    buffers: &mut ReadBuffers,
) -> Result<(Format, PointCloud), ParseError> {
    parse_with(
        format,
        raw,
        (&mut buffers.inflated, &mut buffers.gunzip),
        (
            &mut buffers.spare,
            (
                buffers.usd_prim,
                buffers.usd_time,
                &mut buffers.usd_index,
                None,
            ),
        ),
    )
}

/// [`read_hashed`] into `buffers` (whatever they held before).
///
/// # Errors
/// As [`read`].
pub fn read_hashed_with(
    path: &Path,
    buffers: &mut ReadBuffers,
) -> Result<(Format, PointCloud, u64), IoError> {
    read_through(path, buffers, true)
}

/// A file read and parsed through `buffers`, with [`content_hash`] of its
/// bytes when `hashed` (else 0).
fn read_through(
    path: &Path,
    buffers: &mut ReadBuffers,
    hashed: bool,
) -> Result<(Format, PointCloud, u64), IoError> {
    let format = load_into(path, &mut buffers.raw)?;
    let raw = &buffers.raw;
    let hash = if hashed { content_hash(raw) } else { 0 };
    let (format, cloud) = parse_with(
        format,
        raw,
        (&mut buffers.inflated, &mut buffers.gunzip),
        (
            &mut buffers.spare,
            (
                buffers.usd_prim,
                buffers.usd_time,
                &mut buffers.usd_index,
                hashed.then_some(hash),
            ),
        ),
    )
    .map_err(|e| e.in_file(path))?;
    if format == Format::Uni {
        return read_uni_velocity(path, cloud, hashed.then_some(hash), buffers);
    }
    Ok((format, cloud, hash))
}

/// A Mantaflow particle system with its velocities, when Blender's
/// `pVel_####.uni` lies beside its `pp_####.uni` (the hash, when there is
/// one, then covers both; without one the result's is 0), read through
/// `buffers` as the particles were.
fn read_uni_velocity(
    path: &Path,
    cloud: PointCloud,
    hash: Option<u64>,
    buffers: &mut ReadBuffers,
) -> Result<(Format, PointCloud, u64), IoError> {
    let Some(vpath) = uni::velocity_sibling(path).filter(|p| p.exists()) else {
        return Ok((Format::Uni, cloud, hash.unwrap_or(0)));
    };
    let ReadBuffers {
        side,
        side_inflated,
        gunzip,
        spare,
        ..
    } = buffers;
    load_into(&vpath, side)?;
    let data = uni_bytes(side, gunzip, side_inflated).map_err(|e| e.in_file(&vpath))?;
    let velocity = uni::parse_with(data, spare).map_err(|e| e.in_file(&vpath))?;
    let mut cloud = cloud;
    uni::attach_velocity(&mut cloud, velocity).map_err(|e| e.in_file(&vpath))?;
    let hash = hash.map_or(0, |h| h ^ content_hash(side).rotate_left(1));
    Ok((Format::Uni, cloud, hash))
}

/// [`content_hash`] of a file's bytes.
///
/// # Errors
/// An [`IoError`] when the file cannot be read.
pub fn file_hash(path: &Path) -> Result<u64, IoError> {
    let raw = fs::read(path).map_err(|e| IoError {
        path: path.to_owned(),
        at: None,
        message: format!("cannot read: {e}"),
    })?;
    Ok(content_hash(&raw))
}

/// A fast 64-bit hash of bytes, to tell whether a file changed: XXH3-64
/// (seed 0), a specified hash with a stable output across versions and
/// platforms. Not cryptographic.
#[must_use]
pub fn content_hash(bytes: &[u8]) -> u64 {
    xxhash_rust::xxh3::xxh3_64(bytes)
}

/// A particle file's format (by extension), its bytes into `raw`.
fn load_into(path: &Path, raw: &mut Vec<u8>) -> Result<Format, IoError> {
    use std::io::Read as _;
    let fail = |message: String| IoError {
        path: path.to_owned(),
        at: None,
        message,
    };
    let format = Format::from_path(path);
    let mut file = fs::File::open(path).map_err(|e| fail(format!("cannot read: {e}")))?;
    let meta = file
        .metadata()
        .map_err(|e| fail(format!("cannot read: {e}")))?;
    if meta.is_dir() {
        return Err(fail("is a directory, not a particle file".into()));
    }
    let format = format.ok_or_else(|| fail(UNKNOWN_EXTENSION.into()))?;
    raw.clear();
    // The size as the file says (a growing file reads on to its end
    // anyway); one that cannot be held is an error, not an abort.
    let len = usize::try_from(meta.len()).unwrap_or(usize::MAX);
    raw.try_reserve(len).map_err(|_| {
        fail(format!(
            "cannot read: its {} bytes do not fit in memory",
            meta.len()
        ))
    })?;
    file.read_to_end(raw)
        .map_err(|e| fail(format!("cannot read: {e}")))?;
    Ok(format)
}

/// What an unknown extension is told.
const UNKNOWN_EXTENSION: &str =
    "unknown extension (known: .bgeo, .bgeo.gz, .vtk, .ply, .pdc, .bin, .csv, .xyz, .uni, .usda)";

/// Parses bytes as `format` (the format found may differ in its encoding).
///
/// # Errors
/// A [`ParseError`] with the byte offset or line.
pub fn parse(format: Format, raw: &[u8]) -> Result<(Format, PointCloud), ParseError> {
    let mut inflater = gunzip::Gunzip::default();
    parse_with(
        format,
        raw,
        (&mut Vec::new(), &mut inflater),
        (&mut Spare::default(), (None, None, &mut None, None)),
    )
}

/// What a `.usda` frame is read with: the prim (`usd_prim`), the time code
/// (`usd_time`), the last time-sampled layer's index, and the bytes'
/// [`content_hash`] where the caller has it already.
type UsdRead<'a> = (
    Option<u64>,
    Option<f64>,
    &'a mut Option<(u64, usda::Index)>,
    Option<u64>,
);

/// [`parse`], a gzip BGEO inflated into `inflated` by its inflater, and
/// every format but Mantaflow's decoded into vectors from `spare` where it
/// has them; a `.usda` frame's water from the prim `usd_prim` names, at
/// the time code `usd_time`.
fn parse_with(
    format: Format,
    raw: &[u8],
    (inflated, inflater): (&mut Vec<u8>, &mut gunzip::Gunzip),
    (spare, (usd_prim, usd_time, usd_index, hashed)): (&mut Spare, UsdRead<'_>),
) -> Result<(Format, PointCloud), ParseError> {
    let cloud = match format {
        Format::Bgeo { .. } => {
            if raw.starts_with(&GZIP_MAGIC) {
                let n = gunzip_bgeo_into(raw, inflater, inflated)?;
                let cloud = bgeo::parse_with(&inflated[..n], spare)?;
                return Ok((Format::Bgeo { gzip: true }, cloud));
            }
            return Ok((Format::Bgeo { gzip: false }, bgeo::parse_with(raw, spare)?));
        }
        Format::Vtk { .. } => {
            let (binary, c) = vtk::parse_with(raw, spare)?;
            return Ok((Format::Vtk { binary }, c));
        }
        Format::Ply { .. } => {
            let (encoding, c) = ply::parse_with(raw, spare)?;
            return Ok((Format::Ply { encoding }, c));
        }
        Format::Pdc => pdc::parse_with(raw, spare)?,
        Format::RealFlow => realflow::parse_with(raw, spare)?,
        Format::Csv => csv::parse_with(raw, csv::Dialect::Csv, spare)?,
        Format::Xyz => csv::parse_with(raw, csv::Dialect::Xyz, spare)?,
        Format::Uni => uni::cloud(uni::parse_with(uni_bytes(raw, inflater, inflated)?, spare)?)?,
        Format::Usda => match usd_time {
            // A frame of a layer that holds the sequence: the layer's
            // samples are listed once, and each frame read from its own.
            Some(t) => {
                let hash = hashed.unwrap_or_else(|| content_hash(raw));
                if usd_index.as_ref().is_none_or(|(h, _)| *h != hash) {
                    *usd_index = Some((hash, usda::index(raw)?));
                }
                match usd_index {
                    Some((_, index)) => usda::parse_indexed(raw, index, usd_prim, Some(t))?,
                    None => usda::parse_at(raw, usd_prim, Some(t))?,
                }
            }
            None => usda::parse_with(raw, usd_prim)?,
        },
    };
    Ok((format, cloud))
}

/// A Mantaflow `.uni` file's bytes: plain as they are, or gzip inflated
/// into `out` no further than its header says it holds: the header, then
/// the particle count times the bytes per element, so a count is matched by
/// the file itself.
///
/// # Errors
/// A damaged stream.
fn uni_bytes<'a>(
    raw: &'a [u8],
    inflater: &mut gunzip::Gunzip,
    out: &'a mut Vec<u8>,
) -> Result<&'a [u8], ParseError> {
    if !raw.starts_with(&GZIP_MAGIC) {
        return Ok(raw);
    }
    let mut stream = inflater.stream(raw);
    let mut len = 0;
    stream.read(out, &mut len, uni::HEADER as u64)?;
    let word = |k: usize| {
        out[..len]
            .get(4 + 4 * k..8 + 4 * k)
            .map_or(0, |b| i32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    };
    let count = u64::try_from(word(0)).unwrap_or(0);
    let body = count * u64::try_from(word(5)).unwrap_or(0);
    refuse_more_than_deflate_holds(raw.len(), count, uni::HEADER as u64 + body)?;
    stream.read(out, &mut len, body.min(GUNZIP_MAX))?;
    Ok(&out[..len])
}

/// Largest decompressed size we accept (bytes): 16 GiB.
const GUNZIP_MAX: u64 = 16 << 30;

/// Most bytes deflate can expand one compressed byte into: a run of one
/// byte value coded as 258-byte matches of a one-bit code, about 1032 to 1
/// (RFC 1951's longest match over its shortest code). Particle data
/// compresses far less.
const DEFLATE_MAX_RATIO: u64 = 1032;

/// Refuses, before it is inflated, a compressed file whose header claims
/// `points` particles in `needed` bytes, more than its `compressed` bytes
/// can hold: memory then follows what the file holds, not what it claims.
///
/// # Errors
/// A count the compressed size cannot hold.
fn refuse_more_than_deflate_holds(
    compressed: usize,
    points: u64,
    needed: u64,
) -> Result<(), ParseError> {
    let most = (compressed as u64).saturating_mul(DEFLATE_MAX_RATIO);
    if needed <= most {
        return Ok(());
    }
    Err(ParseError::at_byte(
        0,
        format!(
            "the header claims {points} particles ({needed} bytes inflated), more than its {compressed} compressed bytes can hold (deflate expands at most {DEFLATE_MAX_RATIO} to 1): the file is cut or damaged"
        ),
    ))
}

/// Most of a gzip BGEO inflated before its header and attribute table must
/// have been read (names and defaults of many attributes fit well within).
const BGEO_TABLE_MAX: usize = 16 << 20;

/// Decompresses a gzip BGEO no further than its own header says it needs:
/// the header and table first, then the point block the point count asks
/// for, and not a byte more (Houdini's blocks after the points are not read).
/// So a stream that inflates to gigabytes of zeros stops at its first
/// megabytes, and a huge point count must be matched by the file itself.
/// The inflated bytes go to `out[..n]` (a store kept from frame to frame:
/// see [`gunzip::Stream::read`]), `n` returned.
///
/// # Errors
/// A damaged stream.
fn gunzip_bgeo_into(
    raw: &[u8],
    inflater: &mut gunzip::Gunzip,
    out: &mut Vec<u8>,
) -> Result<usize, ParseError> {
    let mut stream = inflater.stream(raw);
    let mut len = 0;
    // Until the header and the table are in, in doubling steps.
    let mut want = 1usize << 16;
    let needed = loop {
        let more = (want - len) as u64;
        stream.read(out, &mut len, more)?;
        if let Some((points, n)) = bgeo::needed_bytes(&out[..len]) {
            refuse_more_than_deflate_holds(raw.len(), points, n)?;
            break n;
        }
        if len < want || want >= BGEO_TABLE_MAX {
            // The stream ended, or no header came: the parser says what
            // is wrong with what there is.
            return Ok(len);
        }
        want *= 2;
    };
    let rest = needed.saturating_sub(len as u64).min(GUNZIP_MAX);
    stream.read(out, &mut len, rest)?;
    Ok(len)
}

/// Decompresses a (possibly multi-member) gzip stream, up to 16 GiB.
///
/// # Errors
/// A damaged stream.
pub fn gunzip(raw: &[u8]) -> Result<Vec<u8>, ParseError> {
    let mut out = Vec::new();
    let mut len = 0;
    gunzip::Gunzip::default()
        .stream(raw)
        .read(&mut out, &mut len, GUNZIP_MAX)?;
    out.truncate(len);
    Ok(out)
}

/// Writes a cloud: to a temporary file in the same directory, flushed, then
/// renamed into place, so a crash never leaves a half-written file.
///
/// # Errors
/// An [`IoError`] naming the file.
pub fn write(path: &Path, format: Format, cloud: &PointCloud) -> Result<(), IoError> {
    write_with(&mut Encoder::default(), path, format, cloud)
}

/// [`write()`] through `encoder` (its buffers and its USD stage,
/// [`Encoder::set_stage`]).
///
/// # Errors
/// As [`write()`].
pub fn write_with(
    encoder: &mut Encoder,
    path: &Path,
    format: Format,
    cloud: &PointCloud,
) -> Result<(), IoError> {
    let bytes = encoder.encode(format, cloud).map_err(|e| IoError {
        path: path.to_owned(),
        at: None,
        message: e.to_string(),
    })?;
    write_atomic(path, bytes)
}

#[cfg(test)]
mod tests;
