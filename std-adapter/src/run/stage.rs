//! The OpenUSD outputs' part of the plan: where the frames of a one-file
//! stage (`-o bubbles.usda`) go, what every `.usda` frame's stage says, and
//! the join at the end of the run.

use std::path::{Path, PathBuf};

use aerate_core::UpAxis;

use super::RunError;
use super::plan::Plan;
use crate::io::Format;
use crate::sequence::Pattern;

/// The pattern each frame is written to, and the one stage they are joined
/// into: `-o bubbles.usda` (no placeholder) writes its frames as
/// `.bubbles.usda.frames/bubbles_####.usda` beside it, each a stage of its
/// own, which `--resume` continues from and the end of the run joins.
pub(crate) fn output_patterns(output: &str) -> Result<(Pattern, Option<PathBuf>), RunError> {
    if let Some(p) = Pattern::parse(output) {
        return Ok((p, None));
    }
    let path = Path::new(output);
    let (Some(Format::Usda), Some(name), Some(stem)) = (
        Format::from_path(path),
        path.file_name().and_then(|n| n.to_str()),
        path.file_stem().and_then(|n| n.to_str()),
    ) else {
        return Err(RunError::NoPlaceholder {
            output: output.to_owned(),
        });
    };
    let frames = path.with_file_name(format!(".{name}.frames/{stem}_####.usda"));
    let pattern =
        frames
            .to_str()
            .and_then(Pattern::parse)
            .ok_or_else(|| RunError::NoPlaceholder {
                output: output.to_owned(),
            })?;
    Ok((pattern, Some(path.to_owned())))
}

impl Plan {
    /// With `-o bubbles.usda`, joins the run's frames into that one stage
    /// ([`crate::io::usd::assemble`]).
    pub(super) fn join_one_file(&self) -> Result<(), RunError> {
        let Some(to) = &self.one_file else {
            return Ok(());
        };
        let frames: Vec<(i64, PathBuf)> = self
            .frames
            .iter()
            .map(|f| (f.frame, self.out.path(f.frame)))
            .collect();
        crate::io::usd::assemble(&frames, &self.stage(), to)
            .map_err(|source| RunError::Assemble { source })
    }

    /// What a `.usda` output's stage says: the run's up axis, the metres a
    /// file unit (`--scale`) and the frame rate, each as its flag gave it
    /// (the f32's shortest digits, so 23.976 stays 23.976).
    pub(super) fn stage(&self) -> crate::io::usd::Stage {
        let exact = |x: f32| format!("{x}").parse::<f64>().unwrap_or(f64::from(x));
        crate::io::usd::Stage {
            z_up: self.params.up == UpAxis::Z,
            meters_per_unit: exact(self.scale),
            fps: exact(self.fps),
            frame: 1,
        }
    }
}
