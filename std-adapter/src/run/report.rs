//! What a run reports: its totals, the settings it chose, and the summary.

use aerate_core::{Dimension, StepStats};

use super::plan::Plan;

/// Totals of a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Totals {
    /// Frames written by this invocation.
    pub frames: u64,
    /// Bubbles emitted over the whole run (resumed runs included).
    pub emitted: u64,
    /// Bubbles culled outside the container.
    pub culled_out_of_bounds: u64,
    /// Bubbles culled as isolated.
    pub culled_isolated: u64,
    /// Bubbles burst at the surface.
    pub burst: u64,
    /// Pairs merged into one (`--merge`).
    pub merged: u64,
    /// Bubbles turned into foam at the surface (`--foam`).
    pub foamed: u64,
    /// Foam points removed at the end of their life.
    pub foam_expired: u64,
    /// Most bubbles alive at once.
    pub peak_alive: u64,
    /// Bubbles alive after the last frame.
    pub alive: u64,
    /// Water particles skipped (non-finite or out of range).
    pub skipped: u64,
    /// Frames of this invocation where trapped air was not looked for: the
    /// water too sparse in the test's box (`StepStats::air_skipped`).
    pub air_skipped: u64,
}

impl core::ops::AddAssign<&StepStats> for Totals {
    /// Adds one step: counts add up, `alive` is the step's, `peak_alive` the
    /// most so far, and `frames` counts the step.
    fn add_assign(&mut self, s: &StepStats) {
        self.frames += 1;
        self.emitted += s.emitted;
        self.culled_out_of_bounds += s.culled_out_of_bounds;
        self.culled_isolated += s.culled_isolated;
        self.burst += s.burst;
        self.merged += s.merged;
        self.foamed += s.foamed;
        self.foam_expired += s.foam_expired;
        self.peak_alive = self.peak_alive.max(s.alive);
        self.alive = s.alive;
        self.skipped += s.skipped_non_finite + s.skipped_out_of_range;
        self.air_skipped += u64::from(s.air_skipped);
    }
}

/// The opening lines: what the run chose (frames, spacing, cell, radii,
/// container, output), in file units. `start` is the index of the first
/// frame to step (after a resume, not 0).
pub(super) fn chosen(plan: &Plan, start: usize, threads: usize) {
    let (first, last) = (&plan.frames[0], &plan.frames[plan.frames.len() - 1]);
    let resuming = match start {
        0 => String::new(),
        s => format!(", resuming after frame {}", plan.frames[s - 1].frame),
    };
    eprintln!(
        "aerate run: {} frames ({}..{}), {} fps, {threads} thread(s){resuming}",
        plan.frames.len(),
        first.frame,
        last.frame,
        plan.fps,
    );
    let p = &plan.params;
    let u = 1.0 / plan.scale;
    if let Some(sp) = plan.spacing {
        eprintln!(
            "  particle spacing {} (measured on frame {}, the first of the sequence)",
            sp * u,
            plan.spacing_frame
        );
    }
    let dims = if p.dimension == Dimension::Two {
        "2D"
    } else {
        "3D"
    };
    eprintln!(
        "  cell size {}, radii {} to {}, up {:?}, {dims}",
        p.cell_size * u,
        p.radius_min * u,
        p.radius_max * u,
        p.up,
    );
    if let Some((g, a, b)) = &plan.gravity {
        let sign = if g.down_is_negative { "-" } else { "+" };
        eprintln!(
            "  gravity seen: water falls along {sign}{} at {:.1} m/s^2 (frames {a} and {b}; {:.0} fps would make it 9.81)",
            ["X", "Y", "Z"][g.axis],
            g.magnitude,
            g.plausible_fps(plan.fps)
        );
    }
    match p.emission {
        aerate_core::Emission::Trapped => eprintln!(
            "  emission: trapped air (particle radius {})",
            p.particle_radius.min(0.5 * p.cell_size) * u
        ),
        aerate_core::Emission::Paper => eprintln!("  emission: the paper's rule"),
    }
    match &p.bounds {
        Some(b) => eprintln!(
            "  container ({}, {}, {}) to ({}, {}, {})",
            b.min.x * u,
            b.min.y * u,
            b.min.z * u,
            b.max.x * u,
            b.max.y * u,
            b.max.z * u
        ),
        None => eprintln!("  no container (unbounded)"),
    }
    eprintln!(
        "  output {} ({})",
        plan.out.path(first.frame).display(),
        plan.format.name()
    );
}

/// The closing line: frames, time and what happened to the bubbles.
pub(super) fn summary(t: &Totals, secs: f64) {
    let merged = if t.merged > 0 {
        format!(", {} merged", t.merged)
    } else {
        String::new()
    };
    let foamed = if t.foamed > 0 {
        format!(
            ", {} turned to foam ({} foam expired)",
            t.foamed, t.foam_expired
        )
    } else {
        String::new()
    };
    eprintln!(
        "done: {} frames in {secs:.2} s ({:.1} frames/s); {} emitted, {} burst, {} isolated, {} out of bounds{merged}{foamed}; at most {} alive, {} at the end",
        t.frames,
        t.frames as f64 / secs.max(1e-9),
        t.emitted,
        t.burst,
        t.culled_isolated,
        t.culled_out_of_bounds,
        t.peak_alive,
        t.alive
    );
}

/// Settings that make no voxel, or a large share of the water's voxels,
/// trap air: said even with `--quiet`, since the output is not what the
/// user wants. `most_births` is the frame where bubbles were born in the
/// largest share of the water voxels, and that share.
pub(super) fn warnings(plan: &Plan, t: &Totals, most_births: Option<(i64, f64)>) {
    let u = 1.0 / plan.scale;
    let cell = plan.params.cell_size * u;
    if t.frames > 0 && t.emitted == 0 {
        if plan.params.emission == aerate_core::Emission::Trapped {
            eprintln!(
                "warning: no bubble was born in {} frames: no pocket of air closed under this water (voxels of {cell})",
                t.frames
            );
            eprintln!(
                "  hint: water that never folds over air traps none; a cell near twice the particle spacing (`aerate inspect` measures it) sees the pockets; `--emission paper` emits under any water"
            );
        } else {
            eprintln!(
                "warning: no bubble was born in {} frames: no voxel of {cell} traps air under this water",
                t.frames
            );
            eprintln!(
                "  hint: a cell size near twice the particle spacing (`aerate inspect` measures it) finds the air pockets; or lower --emit-water-above-min"
            );
        }
    }
    if t.air_skipped > 0 {
        eprintln!(
            "warning: trapped air was not looked for at {} of {} frames: the water is too sparse in its box (more than 64 voxels a water voxel, and 4M), so no bubble was born there",
            t.air_skipped, t.frames
        );
        eprintln!(
            "  hint: particles far from the rest of the water make its box sparse: give --bounds around the water (auto bounds include them), or use --emission paper"
        );
    }
    if let Some((frame, share)) = most_births
        && share > 0.25
    {
        eprintln!(
            "warning: at frame {frame}, bubbles were born in {:.0}% as many voxels as hold water: voxels of {cell} are too small for this water, whose gaps between particles count as air",
            100.0 * share
        );
        eprintln!("  hint: give a larger --cell-size, about twice the particle spacing");
    }
}
