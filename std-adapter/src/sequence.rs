//! Frame sequences: file-name patterns, frame ranges, gaps.
//!
//! A pattern holds one frame placeholder:
//! - `####` (any number of `#`): the frame padded to that many digits;
//! - `%04d` / `%d`: printf style, padded or not;
//! - `$F4` / `$F`: Houdini style;
//! - `{}`: any run of digits, padded or not (SPlisHSPlasH writes
//!   `ParticleData_Fluid_1.bgeo` ... `ParticleData_Fluid_84.bgeo`).
//!
//! A path without a placeholder is a single file. Frames are sorted by
//! number (so `_9` comes before `_10`), and the frame number, not the
//! position in the list, gives the time.

use std::fmt;
use std::fs;
use std::path::{Path, PathBuf};

/// How the frame number is written in a pattern.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Padding {
    /// Exactly this many digits, zero-padded (more when the number needs them).
    Fixed(usize),
    /// Any number of digits (reading); no padding (writing).
    Any,
}

/// A parsed pattern: the text before and after the frame number.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Pattern {
    /// Everything before the placeholder (may include directories).
    pub prefix: String,
    /// Everything after it.
    pub suffix: String,
    /// How the number is written.
    pub padding: Padding,
}

impl Pattern {
    /// Parses a pattern; `None` when it has no placeholder.
    #[must_use]
    pub fn parse(s: &str) -> Option<Self> {
        let make = |start: usize, len: usize, padding: Padding| Pattern {
            prefix: s[..start].to_owned(),
            suffix: s[start + len..].to_owned(),
            padding,
        };
        if let Some(i) = s.find("{}") {
            return Some(make(i, 2, Padding::Any));
        }
        if let Some(i) = s.find('#') {
            let n = s[i..].chars().take_while(|&c| c == '#').count();
            return Some(make(i, n, Padding::Fixed(n)));
        }
        if let Some(i) = s.find('%') {
            let rest = &s[i + 1..];
            let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
            if rest[digits.len()..].starts_with('d') {
                let width = digits.trim_start_matches('0').parse::<usize>().unwrap_or(0);
                let padding = if width > 0 {
                    Padding::Fixed(width)
                } else {
                    Padding::Any
                };
                return Some(make(i, 1 + digits.len() + 1, padding));
            }
        }
        if let Some(i) = s.find("$F") {
            let rest = &s[i + 2..];
            let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
            let padding = match digits.parse::<usize>() {
                Ok(n) if n > 0 => Padding::Fixed(n),
                _ => Padding::Any,
            };
            return Some(make(i, 2 + digits.len(), padding));
        }
        None
    }

    /// The file name of `frame`.
    #[must_use]
    pub fn path(&self, frame: i64) -> PathBuf {
        let num = match self.padding {
            Padding::Fixed(n) if frame >= 0 => format!("{frame:0n$}"),
            Padding::Fixed(n) => format!("-{:0n$}", -frame),
            Padding::Any => frame.to_string(),
        };
        PathBuf::from(format!("{}{num}{}", self.prefix, self.suffix))
    }

    /// The frame number in a file name, if it matches the pattern.
    #[must_use]
    pub fn frame_of(&self, name: &str) -> Option<i64> {
        let file_prefix = Path::new(&self.prefix)
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let file_prefix = if self.prefix.ends_with('/') {
            String::new()
        } else {
            file_prefix
        };
        let mid = name
            .strip_prefix(file_prefix.as_str())?
            .strip_suffix(self.suffix.as_str())?;
        let digits = mid.strip_prefix('-').unwrap_or(mid);
        if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) || digits.len() > 18 {
            return None;
        }
        if let Padding::Fixed(n) = self.padding
            && (digits.len() < n || (digits.len() > n && digits.starts_with('0')))
        {
            return None;
        }
        let v: i64 = digits.parse().ok()?;
        Some(if mid.starts_with('-') { -v } else { v })
    }

    fn dir(&self) -> PathBuf {
        if self.prefix.ends_with('/') {
            return PathBuf::from(&self.prefix);
        }
        match Path::new(&self.prefix).parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
            _ => PathBuf::from("."),
        }
    }
}

/// The frame sequences in folder `dir`, as patterns with the folder, and
/// how many files each has: files named alike but for their last run of
/// digits, at least two; `####` (as many `#` as digits) when every number is
/// zero-padded to one width, else `{}`. The largest first.
#[must_use]
pub fn sequences_in(dir: &Path) -> Vec<(String, usize)> {
    let Ok(entries) = fs::read_dir(dir) else {
        return Vec::new();
    };
    // (prefix, suffix) -> the numbers' digit strings.
    let mut groups: std::collections::BTreeMap<(String, String), Vec<String>> =
        std::collections::BTreeMap::new();
    for entry in entries.flatten() {
        if !entry.path().is_file() {
            continue;
        }
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some(end) = name.rfind(|c: char| c.is_ascii_digit()) else {
            continue;
        };
        let start = name[..=end]
            .rfind(|c: char| !c.is_ascii_digit())
            .map_or(0, |i| i + 1);
        let key = (name[..start].to_owned(), name[end + 1..].to_owned());
        groups
            .entry(key)
            .or_default()
            .push(name[start..=end].to_owned());
    }
    let mut found: Vec<(String, usize)> = groups
        .into_iter()
        .filter(|(_, nums)| nums.len() >= 2)
        .map(|((prefix, suffix), nums)| {
            let width = nums[0].len();
            let padded =
                nums.iter().all(|n| n.len() == width) && nums.iter().any(|n| n.starts_with('0'));
            let holder = if padded {
                "#".repeat(width)
            } else {
                "{}".to_owned()
            };
            (
                dir.join(format!("{prefix}{holder}{suffix}"))
                    .display()
                    .to_string(),
                nums.len(),
            )
        })
        .collect();
    found.sort_by(|a, b| b.1.cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
    found
}

/// The sequence of folder `dir` named as `pattern` is but for its number's
/// width (`####` against unpadded names), else the largest one.
fn nearest_sequence(dir: &Path, pattern: &Pattern) -> Option<(String, usize)> {
    let file = |p: &str| {
        Path::new(p)
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
    };
    let mut all = sequences_in(dir);
    let same = all.iter().position(|(p, _)| {
        Pattern::parse(p)
            .is_some_and(|q| file(&q.prefix) == file(&pattern.prefix) && q.suffix == pattern.suffix)
    });
    match same {
        Some(i) => Some(all.swap_remove(i)),
        None => all.into_iter().next(),
    }
}

/// One frame of a sequence.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FrameFile {
    /// The frame number.
    pub frame: i64,
    /// The file.
    pub path: PathBuf,
    /// Whether the frame is the time code `frame` of a file that holds the
    /// whole sequence (a time-sampled `.usda` layer), not a file of its own.
    pub sampled: bool,
}

impl FrameFile {
    /// The time code a `.usda` reader takes the frame's values at: its
    /// frame, for a time-sampled layer ([`FrameFile::sampled`]).
    #[must_use]
    pub fn usd_time(&self) -> Option<f64> {
        self.sampled.then_some(self.frame as f64)
    }

    /// Reads the frame's file: for a time-sampled layer ([`FrameFile::sampled`]),
    /// its values at the frame's time code.
    ///
    /// # Errors
    /// As [`crate::io::read`].
    pub fn read(&self) -> Result<(crate::io::Format, crate::io::PointCloud), crate::io::IoError> {
        let mut buffers = crate::io::ReadBuffers::default();
        buffers.usd_time = self.usd_time();
        crate::io::read_with(&self.path, &mut buffers)
    }
}

/// The frames of a `.usda` file that holds a whole sequence: one a time code
/// of its points' samples (`io::usda::time_codes`), within `range`, when it
/// has more than one. `None` for any other file, and for a layer that does
/// not parse (reading its frame then names the fault).
///
/// # Errors
/// A time code that is not a whole frame number, or none in `range`.
fn time_sampled(
    path: &Path,
    input: &str,
    range: FrameRange,
) -> Result<Option<Vec<FrameFile>>, SequenceError> {
    let usda = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("usda"));
    if !usda {
        return Ok(None);
    }
    let raw = fs::read(path).map_err(|e| SequenceError::Unreadable {
        path: input.to_owned(),
        message: e.to_string(),
    })?;
    let Ok(codes) = crate::io::usda::time_codes(&raw) else {
        return Ok(None);
    };
    if codes.len() < 2 {
        return Ok(None);
    }
    if let Some(t) = codes.iter().find(|t| t.fract() != 0.0 || t.abs() > 1e15) {
        return Err(SequenceError::Unreadable {
            path: input.to_owned(),
            message: format!(
                "its points are sampled at time code {t}: aerate reads a time-sampled layer a frame a whole time code (write the frames at whole time codes, or a file a frame)"
            ),
        });
    }
    let frames: Vec<FrameFile> = codes
        .iter()
        .map(|&t| t as i64)
        .filter(|&f| range.contains(f))
        .map(|frame| FrameFile {
            frame,
            path: path.to_path_buf(),
            sampled: true,
        })
        .collect();
    if frames.is_empty() {
        return Err(SequenceError::NoMatch {
            input: input.to_owned(),
            range,
            found: None,
        });
    }
    Ok(Some(frames))
}

/// An inclusive frame range, from `--frames A-B` (either end may be left out).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FrameRange {
    /// First frame kept.
    pub first: Option<i64>,
    /// Last frame kept.
    pub last: Option<i64>,
}

/// Up to `k` indices of `0..n`, evenly spaced, the first and the last
/// included (all of them when `n <= k`), in order.
pub fn evenly_spaced(n: usize, k: usize) -> impl Iterator<Item = usize> {
    let m = n.min(k);
    (0..m).map(move |i| i * (n - 1) / (m - 1).max(1))
}

impl FrameRange {
    /// Parses an optional `--frames`: every frame when absent.
    ///
    /// # Errors
    /// As [`FrameRange::parse`].
    pub fn parse_opt(s: Option<&str>) -> Result<Self, RangeError> {
        s.map_or(Ok(Self::default()), Self::parse)
    }

    /// Parses `A-B`, `A-`, `-B` or `A`.
    ///
    /// # Errors
    /// When the text is not of that form, or A > B.
    pub fn parse(s: &str) -> Result<Self, RangeError> {
        let bad = || RangeError::Form(s.to_owned());
        let num = |t: &str| -> Result<Option<i64>, RangeError> {
            if t.is_empty() {
                Ok(None)
            } else {
                t.trim().parse().map(Some).map_err(|_| bad())
            }
        };
        let (a, b) = match s.find('-').filter(|&i| i > 0) {
            Some(i) => (num(&s[..i])?, num(&s[i + 1..])?),
            None if s.starts_with('-') => (None, num(&s[1..])?),
            None => {
                let v = num(s)?;
                (v, v)
            }
        };
        if let (Some(a), Some(b)) = (a, b)
            && a > b
        {
            return Err(RangeError::Empty {
                text: s.to_owned(),
                first: a,
                last: b,
            });
        }
        Ok(Self { first: a, last: b })
    }

    /// True when `f` is in the range.
    #[must_use]
    pub fn contains(&self, f: i64) -> bool {
        self.first.is_none_or(|a| f >= a) && self.last.is_none_or(|b| f <= b)
    }
}

/// The frames of a sequence, sorted, with the gaps between them.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Sequence {
    /// The pattern, when the input had one.
    pub pattern: Option<Pattern>,
    /// The frames, sorted by number.
    pub frames: Vec<FrameFile>,
}

/// A sequence could not be found.
#[derive(Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum SequenceError {
    /// The file or the pattern's directory cannot be read.
    Unreadable {
        /// The path as given (the directory, for a pattern).
        path: String,
        /// The OS error's text.
        message: String,
    },
    /// A directory given where a file or a pattern belongs.
    Directory {
        /// The path as given.
        input: String,
        /// The largest sequence in it, as a pattern, and its frames.
        found: Option<(String, usize)>,
    },
    /// Two files with one frame number.
    Duplicate {
        /// The frame number.
        frame: i64,
        /// The two files.
        paths: [PathBuf; 2],
    },
    /// Nothing matches the pattern (in the range).
    NoMatch {
        /// The pattern.
        input: String,
        /// The range asked for.
        range: FrameRange,
        /// The largest sequence in the pattern's folder, as a pattern, and
        /// its frames.
        found: Option<(String, usize)>,
    },
}

impl fmt::Display for SequenceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SequenceError::Unreadable { path, message } => write!(f, "{path}: {message}"),
            SequenceError::Directory {
                input,
                found: Some((pattern, n)),
            } => write!(
                f,
                "{input}: is a directory; it holds the sequence {pattern} ({n} frames): give that"
            ),
            SequenceError::Directory { input, found: None } => write!(
                f,
                "{input}: is a directory; give a file or a pattern such as {}/frame_####.bgeo",
                input.trim_end_matches('/')
            ),
            SequenceError::Duplicate { frame, paths } => write!(
                f,
                "frame {frame} matches two files: {} and {}",
                paths[0].display(),
                paths[1].display()
            ),
            SequenceError::NoMatch {
                input,
                range,
                found,
            } => {
                write!(f, "no file matches {input}{}", describe(*range))?;
                match found {
                    Some((pattern, n)) if pattern.contains("{}") && input.contains('#') => write!(
                        f,
                        "; its folder holds {pattern} ({n} frames; {{}} takes numbers of any width, #### exactly four digits)"
                    ),
                    Some((pattern, n)) => write!(f, "; its folder holds {pattern} ({n} frames)"),
                    None => Ok(()),
                }
            }
        }
    }
}

impl std::error::Error for SequenceError {}

/// A `--frames` range that does not parse.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum RangeError {
    /// Not of the form `A-B`, `A-`, `-B` or `A`.
    Form(String),
    /// `A > B`.
    Empty {
        /// The text.
        text: String,
        /// A.
        first: i64,
        /// B.
        last: i64,
    },
}

impl fmt::Display for RangeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RangeError::Form(s) => {
                write!(f, "frame range `{s}` must look like 10-50, 10-, -50 or 10")
            }
            RangeError::Empty { text, first, last } => {
                write!(f, "frame range `{text}` is empty: {first} > {last}")
            }
        }
    }
}

impl std::error::Error for RangeError {}

impl Sequence {
    /// Finds the files of `input` (a pattern or a single file) within `range`.
    ///
    /// # Errors
    /// A missing directory or file, a directory given as a file, a pattern
    /// that matches nothing, or two files with the same frame number.
    pub fn find(input: &str, range: FrameRange) -> Result<Self, SequenceError> {
        let Some(pattern) = Pattern::parse(input) else {
            let path = PathBuf::from(input);
            let meta = fs::metadata(&path).map_err(|e| SequenceError::Unreadable {
                path: input.to_owned(),
                message: e.to_string(),
            })?;
            if meta.is_dir() {
                return Err(SequenceError::Directory {
                    input: input.to_owned(),
                    found: sequences_in(&path).into_iter().next(),
                });
            }
            if let Some(frames) = time_sampled(&path, input, range)? {
                return Ok(Self {
                    pattern: None,
                    frames,
                });
            }
            let frame = trailing_number(&path).unwrap_or(0);
            return Ok(Self {
                pattern: None,
                frames: vec![FrameFile {
                    frame,
                    path,
                    sampled: false,
                }],
            });
        };
        let dir = pattern.dir();
        let entries = fs::read_dir(&dir).map_err(|e| SequenceError::Unreadable {
            path: dir.display().to_string(),
            message: e.to_string(),
        })?;
        let mut frames = Vec::new();
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            if let Some(frame) = pattern.frame_of(&name)
                && range.contains(frame)
            {
                let path = entry.path();
                if path.is_file() {
                    frames.push(FrameFile {
                        frame,
                        path,
                        sampled: false,
                    });
                }
            }
        }
        frames.sort_by_key(|f| f.frame);
        if let Some(w) = frames.windows(2).find(|w| w[0].frame == w[1].frame) {
            return Err(SequenceError::Duplicate {
                frame: w[0].frame,
                paths: [w[0].path.clone(), w[1].path.clone()],
            });
        }
        if frames.is_empty() {
            return Err(SequenceError::NoMatch {
                input: input.to_owned(),
                range,
                found: nearest_sequence(&dir, &pattern),
            });
        }
        Ok(Self {
            pattern: Some(pattern),
            frames,
        })
    }

    /// The step between frames when it is the same everywhere and more
    /// than 1 (a cache written every 4th frame: `Some(4)`).
    #[must_use]
    pub fn stride(&self) -> Option<i64> {
        let mut steps = self.frames.windows(2).map(|w| w[1].frame - w[0].frame);
        let first = steps.next()?;
        (first > 1 && steps.all(|s| s == first)).then_some(first)
    }

    /// Frame numbers missing between the first and the last frame.
    #[must_use]
    pub fn gaps(&self) -> Vec<i64> {
        let mut gaps = Vec::new();
        for w in self.frames.windows(2) {
            gaps.extend(w[0].frame + 1..w[1].frame);
        }
        gaps
    }
}

fn describe(range: FrameRange) -> String {
    match (range.first, range.last) {
        (None, None) => String::new(),
        (a, b) => format!(
            " in frames {}-{}",
            a.map_or(String::new(), |v| v.to_string()),
            b.map_or(String::new(), |v| v.to_string())
        ),
    }
}

/// The last run of digits in a file stem, as a frame number.
#[must_use]
pub fn trailing_number(path: &Path) -> Option<i64> {
    let name = path.file_name()?.to_string_lossy();
    let stem = name.split('.').next()?;
    let digits: String = stem
        .chars()
        .rev()
        .take_while(char::is_ascii_digit)
        .collect();
    digits.chars().rev().collect::<String>().parse().ok()
}

/// Shortens a list of frame numbers to ranges: `3, 4, 5, 9` -> `3-5, 9`.
#[must_use]
pub fn ranges(frames: &[i64]) -> String {
    let mut out = Vec::new();
    let mut i = 0;
    while i < frames.len() {
        let mut j = i;
        while j + 1 < frames.len() && frames[j + 1] == frames[j] + 1 {
            j += 1;
        }
        out.push(if i == j {
            frames[i].to_string()
        } else {
            format!("{}-{}", frames[i], frames[j])
        });
        i = j + 1;
    }
    out.join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patterns() {
        let p = Pattern::parse("sim/fluid_####.bgeo").unwrap();
        assert_eq!(p.path(7), PathBuf::from("sim/fluid_0007.bgeo"));
        assert_eq!(p.frame_of("fluid_0007.bgeo"), Some(7));
        assert_eq!(p.frame_of("fluid_12345.bgeo"), Some(12345));
        assert_eq!(p.frame_of("fluid_7.bgeo"), None);
        assert_eq!(p.frame_of("fluid_0007.bgeo.gz"), None);
        let q = Pattern::parse("out/b_%04d.ply").unwrap();
        assert_eq!(q.path(12), PathBuf::from("out/b_0012.ply"));
        let h = Pattern::parse("f.$F4.bgeo").unwrap();
        assert_eq!(h.path(3), PathBuf::from("f.0003.bgeo"));
        let b = Pattern::parse("d/ParticleData_Fluid_{}.bgeo").unwrap();
        assert_eq!(b.frame_of("ParticleData_Fluid_84.bgeo"), Some(84));
        assert_eq!(b.frame_of("ParticleData_Fluid_084.bgeo"), Some(84));
        assert_eq!(b.frame_of("ParticleData_Fluid_.bgeo"), None);
        assert_eq!(b.path(9), PathBuf::from("d/ParticleData_Fluid_9.bgeo"));
        assert_eq!(Pattern::parse("plain.bgeo"), None);
    }

    #[test]
    fn frame_ranges() {
        assert_eq!(
            FrameRange::parse("10-50").unwrap(),
            FrameRange {
                first: Some(10),
                last: Some(50)
            }
        );
        assert_eq!(
            FrameRange::parse("10-").unwrap(),
            FrameRange {
                first: Some(10),
                last: None
            }
        );
        assert_eq!(
            FrameRange::parse("-5").unwrap(),
            FrameRange {
                first: None,
                last: Some(5)
            }
        );
        assert_eq!(
            FrameRange::parse("7").unwrap(),
            FrameRange {
                first: Some(7),
                last: Some(7)
            }
        );
        assert!(FrameRange::parse("9-3").is_err());
        assert!(FrameRange::parse("a-b").is_err());
        assert_eq!(ranges(&[3, 4, 5, 9]), "3-5, 9");
    }

    #[test]
    fn a_folder_names_its_sequences_and_a_gapped_one_its_stride() {
        let dir = std::env::temp_dir().join(format!("aerate-seq-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        for f in [1, 5, 9, 13] {
            fs::write(dir.join(format!("fluid_{f}.bgeo")), b"x").unwrap();
            fs::write(dir.join(format!("b_{f:04}.ply")), b"x").unwrap();
        }
        fs::write(dir.join("fluid_2.ply"), b"x").unwrap();
        fs::write(dir.join("README"), b"x").unwrap();
        let found = sequences_in(&dir);
        let names: Vec<String> = found
            .iter()
            .map(|(p, n)| {
                format!(
                    "{} {n}",
                    Path::new(p).file_name().unwrap().to_string_lossy()
                )
            })
            .collect();
        // Unpadded numbers take {}, zero-padded ones as many # as digits;
        // a lone file is no sequence.
        assert_eq!(names, ["b_####.ply 4", "fluid_{}.bgeo 4"]);
        let input = dir.join("fluid_####.bgeo").display().to_string();
        let e = Sequence::find(&input, FrameRange::default()).unwrap_err();
        assert!(
            e.to_string().contains("fluid_{}.bgeo (4 frames; {} takes"),
            "{e}"
        );
        let e = Sequence::find(&dir.display().to_string(), FrameRange::default()).unwrap_err();
        assert!(e.to_string().contains("it holds the sequence"), "{e}");
        let seq = Sequence::find(
            &dir.join("fluid_{}.bgeo").display().to_string(),
            FrameRange::default(),
        )
        .unwrap();
        assert_eq!(seq.stride(), Some(4));
        assert_eq!(seq.gaps().len(), 9);
        let _ = fs::remove_dir_all(&dir);
    }
}
