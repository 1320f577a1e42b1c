//! The formats, and which file names imply which.

use std::path::Path;

use super::ply;

/// The file formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Houdini classic binary geometry; `gzip` for `.bgeo.gz` / `.bgeo.sc`-less gzip.
    Bgeo {
        /// Gzip-compressed.
        gzip: bool,
    },
    /// VTK legacy (UNSTRUCTURED_GRID with vertex cells written; POLYDATA and
    /// UNSTRUCTURED_GRID read).
    Vtk {
        /// BINARY (big-endian) rather than ASCII, when writing.
        binary: bool,
    },
    /// PLY.
    Ply {
        /// The encoding, when writing.
        encoding: ply::Encoding,
    },
    /// Maya particle disk cache.
    Pdc,
    /// RealFlow particle `.bin`.
    RealFlow,
    /// Comma-separated values with a header line.
    Csv,
    /// Whitespace-separated `x y z [vx vy vz]`, no header.
    Xyz,
    /// Mantaflow particles (`pp_####.uni`, with `pVel_####.uni` beside it),
    /// read only, in domain units (see [`super::uni`]).
    Uni,
    /// OpenUSD text, one `Points` prim (written by [`super::usd`], read by
    /// [`super::usda`]).
    Usda,
}

impl Format {
    /// The format a file name implies (the default encoding for writing),
    /// by [`EXTENSIONS`], case-insensitively.
    #[must_use]
    pub fn from_path(path: &Path) -> Option<Self> {
        let name = path.file_name()?.to_str()?.to_ascii_lowercase();
        EXTENSIONS
            .iter()
            .find(|(ext, _)| name.ends_with(ext))
            .map(|&(_, f)| f)
    }

    /// The format to write `path` in: its extension's, in text with `ascii`
    /// (VTK and PLY), big-endian with `big_endian` (binary PLY).
    #[must_use]
    pub fn for_output(path: &Path, ascii: bool, big_endian: bool) -> Option<Self> {
        Some(match Self::from_path(path)? {
            // Read only.
            Format::Uni => return None,
            Format::Vtk { .. } => Format::Vtk { binary: !ascii },
            Format::Ply { .. } => Format::Ply {
                encoding: if ascii {
                    ply::Encoding::Ascii
                } else if big_endian {
                    ply::Encoding::BinaryBigEndian
                } else {
                    ply::Encoding::BinaryLittleEndian
                },
            },
            f => f,
        })
    }

    /// A short name for messages and `inspect`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Format::Bgeo { gzip: true } => "Houdini classic BGEO (gzip)",
            Format::Bgeo { gzip: false } => "Houdini classic BGEO",
            Format::Vtk { binary: true } => "VTK legacy (binary)",
            Format::Vtk { binary: false } => "VTK legacy (ASCII)",
            Format::Ply { encoding } => encoding.name(),
            Format::Pdc => "Maya PDC",
            Format::RealFlow => "RealFlow particle BIN",
            Format::Csv => "CSV",
            Format::Xyz => "XYZ text",
            Format::Uni => "Mantaflow particles (.uni)",
            Format::Usda => "OpenUSD text (.usda)",
        }
    }
}

/// Every file name ending aerate knows, and the format it implies.
pub const EXTENSIONS: &[(&str, Format)] = &[
    (".bgeo.gz", Format::Bgeo { gzip: true }),
    (".bgeogz", Format::Bgeo { gzip: true }),
    (".bgeo", Format::Bgeo { gzip: false }),
    (".bhclassic", Format::Bgeo { gzip: false }),
    (".vtk", Format::Vtk { binary: true }),
    (
        ".ply",
        Format::Ply {
            encoding: ply::Encoding::BinaryLittleEndian,
        },
    ),
    (".pdc", Format::Pdc),
    (".bin", Format::RealFlow),
    (".csv", Format::Csv),
    (".xyz", Format::Xyz),
    (".txt", Format::Xyz),
    (".uni", Format::Uni),
    (".usda", Format::Usda),
];

/// [`EXTENSIONS`] for messages (a test holds the two together).
pub const EXTENSION_LIST: &str = ".bgeo, .bgeo.gz, .bgeogz, .bhclassic, .vtk, .ply, .pdc, .bin, .csv, .xyz, .txt or .uni (read only), .usda";
