//! What a run reports: its totals, the settings it chose, and the summary.

use super::notes::say;
use aerate_core::{Dimension, StepStats};

use super::plan::Plan;

/// Declares [`Totals`] from one list: each field, and how a step adds to
/// it (`frames`: one a step; `sum(a b)`: the step's `a + b`; `peak(a)`: the
/// most `a` so far; `last(a)`: the step's `a`; `count(a)`: the steps whose
/// flag `a` is set). The `kept` fields cover the whole run, resumed runs
/// included, and are the checkpoint's block ([`Totals::KEPT`]); the
/// `this_run` fields are this invocation's.
macro_rules! totals {
    (
        kept { $( $(#[$kdoc:meta])* $kept:ident : $kkind:ident ($($ksrc:ident)*) ),+ $(,)? }
        this_run { $( $(#[$rdoc:meta])* $run:ident : $rkind:ident ($($rsrc:ident)*) ),+ $(,)? }
    ) => {
        /// Totals of a run.
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
        pub struct Totals {
            $( $(#[$kdoc])* pub $kept: u64, )+
            $( $(#[$rdoc])* pub $run: u64, )+
        }

        impl Totals {
            /// The fields a checkpoint keeps (the whole run's), in order.
            pub const KEPT: &'static [&'static str] = &[$( stringify!($kept), )+];

            /// Every field with its name, in declaration order.
            #[must_use]
            pub fn fields(&self) -> Vec<(&'static str, u64)> {
                vec![
                    $( (stringify!($kept), self.$kept), )+
                    $( (stringify!($run), self.$run), )+
                ]
            }

            /// The values of [`Totals::KEPT`], in order.
            #[must_use]
            pub fn kept(&self) -> [u64; Totals::KEPT.len()] {
                [$( self.$kept, )+]
            }

            /// Totals with the kept fields from `words` (in the order of
            /// [`Totals::KEPT`]) and the others 0.
            #[must_use]
            pub fn from_kept(words: [u64; Totals::KEPT.len()]) -> Self {
                let [$( $kept, )+] = words;
                Self {
                    $( $kept, )+
                    ..Self::default()
                }
            }
        }

        impl core::ops::AddAssign<&StepStats> for Totals {
            /// Adds one step, each field as the list says.
            fn add_assign(&mut self, s: &StepStats) {
                $( totals!(@add $kkind self s $kept ($($ksrc)*)); )+
                $( totals!(@add $rkind self s $run ($($rsrc)*)); )+
            }
        }
    };
    (@add frames $t:ident $s:ident $f:ident ()) => { $t.$f += 1 };
    (@add sum $t:ident $s:ident $f:ident ($($src:ident)+)) => { $t.$f += 0 $(+ $s.$src)+ };
    (@add peak $t:ident $s:ident $f:ident ($src:ident)) => { $t.$f = $t.$f.max($s.$src) };
    (@add last $t:ident $s:ident $f:ident ($src:ident)) => { $t.$f = $s.$src };
    (@add count $t:ident $s:ident $f:ident ($src:ident)) => { $t.$f += u64::from($s.$src) };
}

totals! {
    kept {
        /// Bubbles emitted over the whole run (resumed runs included).
        emitted: sum(emitted),
        /// Bubbles culled outside the container.
        culled_out_of_bounds: sum(culled_out_of_bounds),
        /// Bubbles culled as isolated.
        culled_isolated: sum(culled_isolated),
        /// Bubbles burst at the surface.
        burst: sum(burst),
        /// Pairs merged into one (`--merge`).
        merged: sum(merged),
        /// Bubbles turned into foam at the surface (`--foam`).
        foamed: sum(foamed),
        /// Foam points removed at the end of their life.
        foam_expired: sum(foam_expired),
        /// Most bubbles alive at once.
        peak_alive: peak(alive),
        /// Water particles skipped (non-finite or out of range).
        skipped: sum(skipped_non_finite skipped_out_of_range),
    }
    this_run {
        /// Frames written by this invocation.
        frames: frames(),
        /// Bubbles alive after the last frame.
        alive: last(alive),
        /// Frames of this invocation where trapped air was not looked for:
        /// the water too sparse in the test's box (`StepStats::air_skipped`).
        air_skipped: count(air_skipped),
        /// Jets that sub-grid entrainment found, summed over this
        /// invocation's frames.
        jets: sum(jets),
        /// Bubbles this invocation's sub-grid entrainment made.
        entrained: sum(entrained),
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
    let default = if plan.fps_default { " (default)" } else { "" };
    eprintln!(
        "aerate run: {} frames ({}..{}), {} fps{default}, {threads} thread(s){resuming}",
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
    if let Some((why, given)) = plan.unchecked {
        let up = if given { "given" } else { "the default" };
        eprintln!(
            "  up axis and frame rate not checked: {why}; up {:?} ({up}), {} fps",
            p.up, plan.fps
        );
    }
    if let Some((g, a, b)) = &plan.gravity {
        let sign = if g.down_is_negative { "-" } else { "+" };
        let would = match g.scale_slip() {
            _ if !g.rate_checked => format!(
                "frame rate not checked: followed by their motion over {:.3} s, too long for a fall to stay free",
                (b - a) as f32 / plan.fps
            ),
            Some(k) => format!("--scale {} would make it 9.8", g.right_scale(plan.scale, k)),
            None => format!("{:.0} fps would make it 9.81", g.plausible_fps(plan.fps)),
        };
        eprintln!(
            "  gravity seen: water falls along {sign}{} at {:.*} m/s^2 (frames {a} and {b}; {would})",
            ["X", "Y", "Z"][g.axis],
            if g.magnitude < 1.0 { 3 } else { 1 },
            g.magnitude,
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
    match &plan.one_file {
        Some(stage) => eprintln!(
            "  output {} ({}, one stage time-sampled at every frame; each frame first as {})",
            stage.display(),
            plan.format.name(),
            plan.out.path(first.frame).display()
        ),
        None => eprintln!(
            "  output {} ({})",
            plan.out.path(first.frame).display(),
            plan.format.name()
        ),
    }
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
    let entrained = if t.jets > 0 {
        format!(
            " ({} entrained below the grid; {} jet(s) over the frames)",
            t.entrained, t.jets
        )
    } else {
        String::new()
    };
    eprintln!(
        "done: {} frames in {secs:.2} s ({:.1} frames/s); {} emitted{entrained}, {} burst, {} isolated, {} out of bounds{merged}{foamed}; at most {} alive, {} at the end",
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

/// When births were cut short (`--max-bubbles`) or a share of the air was
/// not born (pockets whose voxels' air needs more bubbles than a voxel
/// makes, [`aerate_core::spec::MAX_BUBBLES_PER_VOXEL`]): said even with
/// `--quiet`, since the output holds less air than the water took in.
pub(super) fn budget(plan: &Plan, b: &super::stepper::Budget) {
    let total = b.air_born + b.air_dropped;
    let share = if total > 0.0 {
        100.0 * b.air_dropped / total
    } else {
        0.0
    };
    if let Some(first) = b.first {
        say!(
            "warning: --max-bubbles {} was reached at {} frame(s) from frame {first}: births at {} site(s) (voxels of trapped air, jets) were dropped; {:.3e} m^3 of air was not born ({share:.1}% of the air the water trapped and entrained); the stats' air_capped column has it frame by frame",
            plan.params.max_bubbles,
            b.frames,
            b.cut,
            b.air_dropped,
        );
        say!(
            "  hint: raise --max-bubbles (about 64 B a bubble), or make fewer and larger bubbles with a larger --radius-min"
        );
    } else if share >= 1.0 {
        say!(
            "warning: {:.3e} m^3 of air was not born ({share:.1}% of the air the water trapped): a voxel of trapped air makes at most {} bubbles, and at radii {} to {} its air needs more; the stats' air_capped column has it frame by frame",
            b.air_dropped,
            aerate_core::spec::MAX_BUBBLES_PER_VOXEL,
            plan.params.radius_min / plan.scale,
            plan.params.radius_max / plan.scale,
        );
        say!("  hint: a larger --radius-min makes fewer and larger bubbles");
    }
}

/// Settings that make no voxel, or a large share of the water's voxels,
/// trap air: said even with `--quiet`, since the output is not what the
/// user wants. `most_births` is the frame where bubbles were born in the
/// largest share of the water voxels, and that share.
pub(super) fn warnings(plan: &Plan, t: &Totals, most_births: Option<(i64, f64)>) {
    let u = 1.0 / plan.scale;
    let cell = plan.params.cell_size * u;
    if t.frames > 0 && t.jets == 0 && plan.params.entrainment != aerate_core::Entrainment::Off {
        say!(
            "warning: --entrainment plunging found no jet in {} frames: no falling water passed the surface {} m/s faster than the pool beside it while falling at least half as far as it is wide",
            t.frames,
            plan.params.entrain_onset
        );
        say!(
            "  hint: a jet is seen when it is a voxel of {cell} wide or more, with the solver's velocities; --entrain-onset sets the onset"
        );
    }
    if t.frames > 0 && t.emitted == 0 {
        if plan.params.emission == aerate_core::Emission::Trapped {
            say!(
                "warning: no bubble was born in {} frames: no pocket of air closed under this water (voxels of {cell})",
                t.frames
            );
            say!(
                "  hint: water that never folds over air traps none; a cell near twice the particle spacing (`aerate inspect` measures it) sees the pockets; `--emission paper` emits under any water"
            );
        } else {
            say!(
                "warning: no bubble was born in {} frames: no voxel of {cell} traps air under this water",
                t.frames
            );
            say!(
                "  hint: a cell size near twice the particle spacing (`aerate inspect` measures it) finds the air pockets; or lower --emit-water-above-min"
            );
        }
    }
    if t.air_skipped > 0 {
        say!(
            "warning: trapped air was not looked for at {} of {} frames: the water is too sparse in its box (more than 64 voxels a water voxel, and 4M), so no bubble was born there",
            t.air_skipped,
            t.frames
        );
        say!(
            "  hint: particles far from the rest of the water make its box sparse: give --bounds around the water (auto bounds include them), or use --emission paper"
        );
    }
    if let Some((frame, share)) = most_births
        && share > 0.25
    {
        say!(
            "warning: at frame {frame}, bubbles were born in {:.0}% as many voxels as hold water: voxels of {cell} are too small for this water, whose gaps between particles count as air",
            100.0 * share
        );
        say!("  hint: give a larger --cell-size, about twice the particle spacing");
    }
}
