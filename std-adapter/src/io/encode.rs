//! Encoding a cloud in a format: [`encode`], and the [`Encoder`] that
//! `aerate run`'s writer keeps from one frame to the next.

use super::{EncodeError, Format, PointCloud, bgeo, csv, pdc, ply, realflow, usd, vtk};

/// Encodes a cloud in `format`.
///
/// # Errors
/// When the cloud cannot be expressed in the format (for example an id out
/// of the format's integer range).
pub fn encode(format: Format, cloud: &PointCloud) -> Result<Vec<u8>, EncodeError> {
    let mut e = Encoder::default();
    e.encode_in_place(format, cloud)?;
    Ok(std::mem::take(&mut e.out))
}

/// An encoder that keeps its buffers from one frame to the next: the
/// encoded bytes, BGEO's bytes before gzip and the deflate state. Encodes
/// as [`encode`] does, byte for byte; after the first frames it allocates
/// only when a frame outgrows the ones before (the BGEO, PLY, VTK, PDC,
/// RealFlow and CSV bodies are written straight into its buffer).
#[derive(Default)]
pub struct Encoder {
    out: Vec<u8>,
    plain: Vec<u8>,
    deflate: Option<flate2::Compress>,
    /// What a USD stage says besides the points ([`Encoder::set_stage`]).
    stage: usd::Stage,
}

impl std::fmt::Debug for Encoder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Encoder")
            .field("out", &self.out.len())
            .field("plain", &self.plain.len())
            .finish_non_exhaustive()
    }
}

impl Encoder {
    /// The up axis, units, frame rate and frame a `.usda` output's stage
    /// says (the other formats have no place for them). Default: Y up,
    /// metres, 24 fps, frame 1.
    pub fn set_stage(&mut self, stage: usd::Stage) {
        self.stage = stage;
    }

    /// Encodes a cloud in `format`; the bytes live until the next call.
    ///
    /// # Errors
    /// As [`encode`].
    pub fn encode(&mut self, format: Format, cloud: &PointCloud) -> Result<&[u8], EncodeError> {
        self.encode_in_place(format, cloud)?;
        Ok(&self.out)
    }

    fn encode_in_place(&mut self, format: Format, cloud: &PointCloud) -> Result<(), EncodeError> {
        cloud.check()?;
        let out = &mut self.out;
        match format {
            Format::Bgeo { gzip: false } => bgeo::encode_into(cloud, out),
            Format::Bgeo { gzip: true } => {
                bgeo::encode_into(cloud, &mut self.plain)?;
                gzip_into(&self.plain, out, &mut self.deflate)
            }
            Format::Vtk { binary } => vtk::encode_into(cloud, binary, out),
            Format::Ply { encoding } => ply::encode_into(cloud, encoding, out),
            Format::Pdc => pdc::encode_into(cloud, out),
            Format::RealFlow => realflow::encode_into(cloud, out),
            Format::Csv => {
                csv::encode_into(cloud, csv::Dialect::Csv, out);
                Ok(())
            }
            Format::Xyz => {
                csv::encode_into(cloud, csv::Dialect::Xyz, out);
                Ok(())
            }
            Format::Usda => usd::encode_into(cloud, &self.stage, out),
            Format::Uni => Err(EncodeError::Unsupported(
                "aerate reads Mantaflow .uni particles but does not write them".into(),
            )),
        }
    }
}

/// Gzips `plain` into `out` (cleared first) with a deflate state kept
/// across calls: the bytes `flate2::write::GzEncoder` writes at
/// `Compression::fast()` (no name, no time, "unknown" system), without its
/// allocations.
pub(super) fn gzip_into(
    plain: &[u8],
    out: &mut Vec<u8>,
    deflate: &mut Option<flate2::Compress>,
) -> Result<(), EncodeError> {
    let z =
        deflate.get_or_insert_with(|| flate2::Compress::new(flate2::Compression::fast(), false));
    z.reset();
    out.clear();
    out.reserve(plain.len() / 2 + 64);
    // Magic, deflate, no flags, no time, "fastest" (as flate2 marks level 1),
    // unknown system.
    out.extend_from_slice(&[0x1f, 0x8b, 8, 0, 0, 0, 0, 0, 4, 255]);
    // As flate2's writer: the data without flushing, then the finish on no
    // more input (its own last, empty block), so the bytes are the same.
    loop {
        let read = usize::try_from(z.total_in()).unwrap_or(plain.len());
        let rest = plain.get(read..).unwrap_or_default();
        let flush = if rest.is_empty() {
            flate2::FlushCompress::Finish
        } else {
            flate2::FlushCompress::None
        };
        if out.len() == out.capacity() {
            out.reserve(out.capacity() / 2 + 4096);
        }
        let status = z
            .compress_vec(rest, out, flush)
            .map_err(|e| EncodeError::Compress(e.to_string()))?;
        if status == flate2::Status::StreamEnd {
            break;
        }
    }
    let mut crc = flate2::Crc::new();
    crc.update(plain);
    out.extend_from_slice(&crc.sum().to_le_bytes());
    // ISIZE: the length modulo 2^32.
    out.extend_from_slice(&(plain.len() as u32).to_le_bytes());
    Ok(())
}
