//! Pictures: `aerate render` draws water (and bubble) caches into PNG frames
//! with a side and a top view, a contact sheet and an animated GIF;
//! `aerate plot` draws a stats CSV as a chart. Encoding by the `png` and
//! `gif` crates; the drawing (points, discs, a 5x7 pixel font) is ours.

use std::fs;
use std::path::{Path, PathBuf};

use aerate_core::{Aabb, UpAxis, Vec3};

mod error;

pub use error::DrawError;

use crate::io;
use crate::sequence::{FrameRange, Pattern, Sequence, evenly_spaced};
use crate::water::{LENGTH_NAMES, water_of};

/// An RGB image with float channels, for blending.
#[derive(Clone, Debug)]
pub struct Canvas {
    /// Width (px).
    pub width: usize,
    /// Height (px).
    pub height: usize,
    px: Vec<[f32; 3]>,
}

/// 5x7 glyphs, one byte per row (low 5 bits, leftmost pixel = bit 4).
fn glyph(c: char) -> [u8; 7] {
    match c.to_ascii_lowercase() {
        '0' => [14, 17, 19, 21, 25, 17, 14],
        '1' => [4, 12, 4, 4, 4, 4, 14],
        '2' => [14, 17, 1, 2, 4, 8, 31],
        '3' => [30, 1, 1, 14, 1, 1, 30],
        '4' => [2, 6, 10, 18, 31, 2, 2],
        '5' => [31, 16, 30, 1, 1, 17, 14],
        '6' => [6, 8, 16, 30, 17, 17, 14],
        '7' => [31, 1, 2, 4, 8, 8, 8],
        '8' => [14, 17, 17, 14, 17, 17, 14],
        '9' => [14, 17, 17, 15, 1, 2, 12],
        'a' => [0, 0, 14, 1, 15, 17, 15],
        'b' => [16, 16, 30, 17, 17, 17, 30],
        'c' => [0, 0, 14, 16, 16, 17, 14],
        'd' => [1, 1, 15, 17, 17, 17, 15],
        'e' => [0, 0, 14, 17, 31, 16, 14],
        'f' => [6, 8, 28, 8, 8, 8, 8],
        'g' => [0, 15, 17, 17, 15, 1, 14],
        'h' => [16, 16, 30, 17, 17, 17, 17],
        'i' => [4, 0, 12, 4, 4, 4, 14],
        'j' => [2, 0, 6, 2, 2, 18, 12],
        'k' => [16, 16, 18, 20, 24, 20, 18],
        'l' => [12, 4, 4, 4, 4, 4, 14],
        'm' => [0, 0, 26, 21, 21, 21, 21],
        'n' => [0, 0, 30, 17, 17, 17, 17],
        'o' => [0, 0, 14, 17, 17, 17, 14],
        'p' => [0, 0, 30, 17, 30, 16, 16],
        'q' => [0, 0, 15, 17, 15, 1, 1],
        'r' => [0, 0, 22, 25, 16, 16, 16],
        's' => [0, 0, 15, 16, 14, 1, 30],
        't' => [8, 8, 28, 8, 8, 9, 6],
        'u' => [0, 0, 17, 17, 17, 19, 13],
        'v' => [0, 0, 17, 17, 17, 10, 4],
        'w' => [0, 0, 17, 17, 21, 21, 10],
        'x' => [0, 0, 17, 10, 4, 10, 17],
        'y' => [0, 17, 17, 15, 1, 17, 14],
        'z' => [0, 0, 31, 2, 4, 8, 31],
        '.' => [0, 0, 0, 0, 0, 12, 12],
        ',' => [0, 0, 0, 0, 12, 4, 8],
        ':' => [0, 12, 12, 0, 12, 12, 0],
        '-' => [0, 0, 0, 31, 0, 0, 0],
        '(' => [2, 4, 8, 8, 8, 4, 2],
        ')' => [8, 4, 2, 2, 2, 4, 8],
        '/' => [1, 1, 2, 4, 8, 16, 16],
        _ => [0; 7],
    }
}

impl Canvas {
    /// A canvas filled with `bg`.
    #[must_use]
    pub fn new(width: usize, height: usize, bg: [f32; 3]) -> Self {
        Self {
            width,
            height,
            px: vec![bg; width * height],
        }
    }

    /// Blends `color` with opacity `alpha` into pixel (x, y), if inside.
    pub fn blend(&mut self, x: i64, y: i64, color: [f32; 3], alpha: f32) {
        if x < 0 || y < 0 || x as usize >= self.width || y as usize >= self.height {
            return;
        }
        let p = &mut self.px[y as usize * self.width + x as usize];
        for (c, k) in p.iter_mut().zip(color) {
            *c += (k - *c) * alpha;
        }
    }

    /// A filled disc of radius `r` (px), antialiased at its edge.
    pub fn disc(&mut self, cx: f32, cy: f32, r: f32, color: [f32; 3], alpha: f32) {
        let r = r.max(0.7);
        let (x0, x1) = ((cx - r - 1.0).floor() as i64, (cx + r + 1.0).ceil() as i64);
        let (y0, y1) = ((cy - r - 1.0).floor() as i64, (cy + r + 1.0).ceil() as i64);
        for y in y0..=y1 {
            for x in x0..=x1 {
                let d = ((x as f32 + 0.5 - cx).powi(2) + (y as f32 + 0.5 - cy).powi(2)).sqrt();
                let cover = (r + 0.5 - d).clamp(0.0, 1.0);
                if cover > 0.0 {
                    self.blend(x, y, color, alpha * cover);
                }
            }
        }
    }

    /// A line from (x0, y0) to (x1, y1), one pixel wide.
    pub fn line(&mut self, x0: f32, y0: f32, x1: f32, y1: f32, color: [f32; 3]) {
        let n = ((x1 - x0).abs().max((y1 - y0).abs()).ceil() as usize).max(1);
        for i in 0..=n {
            let t = i as f32 / n as f32;
            self.blend(
                (x0 + (x1 - x0) * t) as i64,
                (y0 + (y1 - y0) * t) as i64,
                color,
                1.0,
            );
        }
    }

    /// Text in the 5x7 font, `scale` pixels per font pixel.
    pub fn text(&mut self, x: i64, y: i64, s: &str, scale: i64, color: [f32; 3]) {
        for (k, ch) in s.chars().enumerate() {
            let g = glyph(ch);
            for (row, bits) in g.iter().enumerate() {
                for col in 0..5 {
                    if bits & (16 >> col) != 0 {
                        for dy in 0..scale {
                            for dx in 0..scale {
                                self.blend(
                                    x + (k as i64 * 6 + col) * scale + dx,
                                    y + row as i64 * scale + dy,
                                    color,
                                    1.0,
                                );
                            }
                        }
                    }
                }
            }
        }
    }

    /// Copies `other` into this canvas at (x, y), shrunk by an integer `factor`.
    pub fn paste_scaled(&mut self, other: &Canvas, x: usize, y: usize, factor: usize) {
        for ty in 0..other.height / factor {
            for tx in 0..other.width / factor {
                let mut acc = [0.0f32; 3];
                for dy in 0..factor {
                    for dx in 0..factor {
                        let p = other.px[(ty * factor + dy) * other.width + tx * factor + dx];
                        for (a, c) in acc.iter_mut().zip(p) {
                            *a += c;
                        }
                    }
                }
                let (px, py) = (x + tx, y + ty);
                if px < self.width && py < self.height {
                    self.px[py * self.width + px] = acc.map(|a| a / (factor * factor) as f32);
                }
            }
        }
    }

    /// 8-bit RGB bytes.
    #[must_use]
    pub fn rgb8(&self) -> Vec<u8> {
        self.px
            .iter()
            .flat_map(|p| p.map(|c| (c.clamp(0.0, 1.0) * 255.0 + 0.5) as u8))
            .collect()
    }

    /// Encodes as PNG and writes it atomically.
    ///
    /// # Errors
    /// Encoding or writing failed.
    pub fn save_png(&self, path: &Path) -> Result<(), DrawError> {
        let encode = |e: png::EncodingError| DrawError::Encode {
            path: path.to_owned(),
            message: e.to_string(),
        };
        let mut bytes = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut bytes, self.width as u32, self.height as u32);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut w = enc.write_header().map_err(encode)?;
            w.write_image_data(&self.rgb8()).map_err(encode)?;
        }
        io::write_atomic(path, &bytes).map_err(DrawError::Write)
    }
}

const BG: [f32; 3] = [0.07, 0.08, 0.11];
const WATER: [f32; 3] = [0.25, 0.55, 1.0];
const BUBBLE: [f32; 3] = [1.0, 1.0, 1.0];
const FOAM: [f32; 3] = [1.0, 0.9, 0.55];
const INK: [f32; 3] = [0.9, 0.9, 0.9];

/// A frame to draw: water positions, bubble positions and radii (m).
pub struct Scene<'a> {
    /// Frame number.
    pub frame: i64,
    /// Water particle positions.
    pub water: &'a [Vec3],
    /// Bubble centres.
    pub bubbles: &'a [Vec3],
    /// Bubble radii.
    pub radii: &'a [f32],
    /// Which bubbles are foam points (drawn pale yellow); empty for none.
    pub foam: &'a [bool],
    /// Water particle spacing (m), if known: water dots are drawn that
    /// size, and more opaque where few particles overlap along the view (a
    /// 2D slice is one layer deep).
    pub spacing: Option<f32>,
    /// The scene's up axis: the side view looks along the other horizontal
    /// axis with up up, the top view looks down it.
    pub up: UpAxis,
}

/// The band at the top of each frame the header's two text lines take, a
/// glyph scale (px): the views are drawn under it.
const HEADER: f32 = 24.0;

/// The header's glyph scale for views `panel` px square: 2 from 240 px,
/// else 1 (small views keep room to draw).
fn text_scale(panel: usize) -> i64 {
    if panel >= 240 { 2 } else { 1 }
}

/// Draws a side view (x right, up up) and a top view (x right, looking
/// down) of the box `lo..hi`, each `panel` px square, under a header band.
/// Water dots and bubbles are drawn together from the far side of the view
/// to the near, so a bubble inside the water shows through the water in
/// front of it, and one in front of the water over it.
#[must_use]
pub fn draw(scene: &Scene<'_>, lo: Vec3, hi: Vec3, panel: usize) -> Canvas {
    let mut c = Canvas::new(2 * panel, panel, BG);
    let ext = (hi - lo).max(Vec3::splat(1e-9));
    let span = ext.x.max(ext.y).max(ext.z);
    let k = text_scale(panel);
    let header = HEADER * k as f32;
    let s = ((panel as f32 - 40.0 - header) / span).max(1e-9);
    // (screen x axis, screen y axis, panel offset, y flipped, depth axis,
    // the depth axis's sign toward the viewer)
    let views: [(usize, usize, usize, bool, usize, f32); 2] = match scene.up {
        // Y up: side x-y seen from +z, top x-z seen from +y (z toward the
        // viewer at the bottom).
        UpAxis::Y => [(0, 1, 0, true, 2, 1.0), (0, 2, panel, false, 1, 1.0)],
        // Z up: side x-z seen from -y, top x-y seen from +z (y away from
        // the viewer at the top).
        UpAxis::Z => [(0, 2, 0, true, 1, -1.0), (0, 1, panel, true, 2, 1.0)],
    };
    let mut order: Vec<(f32, u32)> = Vec::with_capacity(scene.water.len() + scene.bubbles.len());
    for (u, v, x0, flip, depth_axis, toward) in views {
        let map = |p: Vec3| -> (f32, f32) {
            let px = x0 as f32 + 20.0 + (p[u] - lo[u]) * s;
            let py = if flip {
                panel as f32 - 20.0 - (p[v] - lo[v]) * s
            } else {
                20.0 + header + (p[v] - lo[v]) * s
            };
            (px, py)
        };
        // The box outline.
        let (a, b) = (map(lo), map(hi));
        for (p, q) in [
            ((a.0, a.1), (b.0, a.1)),
            ((b.0, a.1), (b.0, b.1)),
            ((b.0, b.1), (a.0, b.1)),
            ((a.0, b.1), (a.0, a.1)),
        ] {
            c.line(p.0, p.1, q.0, q.1, [0.3, 0.3, 0.35]);
        }
        let (dot, alpha) = match scene.spacing {
            Some(sp) if sp > 0.0 => {
                let layers = (ext[depth_axis] / sp).max(1.0);
                (
                    (0.5 * sp * s).clamp(0.7, 6.0),
                    (2.0 / layers).clamp(0.08, 0.6),
                )
            }
            _ => ((0.6 * s * span / 400.0).clamp(0.7, 2.5), 0.12),
        };
        // Far to near: water dots (indices below the water's count) and
        // bubbles (above), by their depth toward the viewer; ties keep
        // the water first.
        let nw = scene.water.len();
        order.clear();
        order.extend(
            scene
                .water
                .iter()
                .enumerate()
                .map(|(i, p)| (toward * p[depth_axis], i as u32)),
        );
        order.extend(
            scene
                .bubbles
                .iter()
                .enumerate()
                .map(|(i, p)| (toward * p[depth_axis], (nw + i) as u32)),
        );
        order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for &(_, k) in &order {
            let k = k as usize;
            if k < nw {
                let (x, y) = map(scene.water[k]);
                c.disc(x, y, dot, WATER, alpha);
                continue;
            }
            let i = k - nw;
            let (x, y) = map(scene.bubbles[i]);
            let r = scene.radii.get(i).copied().unwrap_or(0.0);
            if scene.foam.get(i).copied().unwrap_or(false) {
                c.disc(x, y, (0.6 * r * s).max(1.0), FOAM, 0.8);
            } else {
                c.disc(x, y, (r * s).max(1.2), BUBBLE, 0.9);
            }
        }
    }
    c.text(4 * k, 4 * k, &format!("frame {}", scene.frame), k, INK);
    c.text(
        4 * k,
        14 * k,
        &format!(
            "water {}  bubbles {}  foam {}",
            scene.water.len(),
            scene.bubbles.len() - scene.foam.iter().filter(|f| **f).count(),
            scene.foam.iter().filter(|f| **f).count()
        ),
        k,
        INK,
    );
    c.text(panel as i64 + 4 * k, 4 * k, "top", k, INK);
    c.text(panel as i64 - 30 * k, 4 * k, "side", k, INK);
    c
}

/// What `aerate render` wrote.
#[derive(Debug, Default)]
pub struct Rendered {
    /// The frame PNGs.
    pub frames: Vec<PathBuf>,
    /// The contact sheet.
    pub sheet: Option<PathBuf>,
    /// The animated GIF.
    pub gif: Option<PathBuf>,
}

fn radii_of(c: &io::PointCloud) -> Vec<f32> {
    for n in LENGTH_NAMES {
        if let Some(a) = c.attribute(n)
            && let io::Values::Float(v) = &a.values
            && a.components == 1
        {
            return v.clone();
        }
    }
    vec![0.0; c.len()]
}

/// The up axis the water of sequence `water` shows: the one it falls along
/// between its first two frames, or a few pairs further on
/// (`crate::run::detect_gravity`), at 24 fps (the axis does not depend on
/// the rate), if any.
#[must_use]
pub fn detected_up(water: &str) -> Option<UpAxis> {
    let seq = Sequence::find(water, FrameRange::default()).ok()?;
    let units = crate::run::Units {
        scale: 1.0,
        uni: None,
        usd_prim: None,
    };
    let (g, ..) = crate::run::detect_gravity(&seq, &[], units, 24.0).0.ok()?;
    match g.axis {
        1 => Some(UpAxis::Y),
        2 => Some(UpAxis::Z),
        _ => None,
    }
}

/// Renders a water sequence (and its bubbles) into `out`: `frame_####.png`,
/// `contact_sheet.png` and `animation.gif`.
///
/// # Errors
/// A frame that cannot be read, a picture that cannot be written.
pub fn render(
    water: &str,
    bubbles: Option<&str>,
    out: &Path,
    range: FrameRange,
    panel: usize,
    up: UpAxis,
) -> Result<Rendered, DrawError> {
    let seq = Sequence::find(water, range).map_err(DrawError::Sequence)?;
    let bub = bubbles
        .map(|b| {
            Pattern::parse(b).ok_or_else(|| DrawError::NoPlaceholder {
                pattern: b.to_owned(),
            })
        })
        .transpose()?;
    fs::create_dir_all(out).map_err(|source| DrawError::File {
        path: out.to_owned(),
        doing: "cannot create",
        source,
    })?;
    let (lo, hi, spacing) = framing(&seq)?;
    let n = seq.frames.len();
    let mut done = Rendered::default();
    let mut thumbs: Vec<Canvas> = Vec::new();
    let picks: Vec<usize> = evenly_spaced(n, 12).collect();
    let gif_path = out.join("animation.gif");
    let mut gif_bytes = Vec::new();
    {
        let (gw, gh) = (panel as u16, (panel / 2) as u16);
        let gif_error = |e: gif::EncodingError| DrawError::Encode {
            path: gif_path.clone(),
            message: e.to_string(),
        };
        let mut enc = gif::Encoder::new(&mut gif_bytes, gw, gh, &[]).map_err(gif_error)?;
        enc.set_repeat(gif::Repeat::Infinite).map_err(gif_error)?;
        for (i, f) in seq.frames.iter().enumerate() {
            let (_, wc) = read_frame(f)?;
            let w = water_of(&wc, 1.0);
            let b = match &bub {
                Some(p) => BubbleFrame::read(f.frame, &p.path(f.frame))?,
                None => BubbleFrame::default(),
            };
            let canvas = draw(
                &Scene {
                    frame: f.frame,
                    water: &w.positions,
                    bubbles: &b.positions,
                    radii: &b.radii,
                    foam: &b.foam,
                    spacing,
                    up,
                },
                lo,
                hi,
                panel,
            );
            let path = out.join(format!("frame_{:04}.png", f.frame));
            canvas.save_png(&path)?;
            done.frames.push(path);
            let mut small = Canvas::new(panel, panel / 2, BG);
            small.paste_scaled(&canvas, 0, 0, 2);
            let mut rgba: Vec<u8> = small
                .rgb8()
                .chunks_exact(3)
                .flat_map(|p| [p[0], p[1], p[2], 255])
                .collect();
            let mut frame = gif::Frame::from_rgba_speed(gw, gh, &mut rgba, 20);
            frame.delay = 4;
            enc.write_frame(&frame).map_err(gif_error)?;
            if picks.contains(&i) {
                thumbs.push(small);
            }
        }
    }
    io::write_atomic(&gif_path, &gif_bytes).map_err(DrawError::Write)?;
    done.gif = Some(gif_path);
    // Contact sheet: up to 12 evenly spaced frames, 3 per row.
    let cols = 3;
    let rows = thumbs.len().div_ceil(cols);
    let mut sheet = Canvas::new(cols * panel, rows * panel / 2, BG);
    for (k, t) in thumbs.iter().enumerate() {
        sheet.paste_scaled(t, (k % cols) * panel, (k / cols) * panel / 2, 1);
    }
    let sheet_path = out.join("contact_sheet.png");
    sheet.save_png(&sheet_path)?;
    done.sheet = Some(sheet_path);
    Ok(done)
}

/// The water of frame `f` (at its time code, for a time-sampled layer).
fn read_frame(f: &crate::sequence::FrameFile) -> Result<(io::Format, io::PointCloud), DrawError> {
    f.read().map_err(|source| DrawError::Frame {
        frame: f.frame,
        source,
    })
}

/// The box that frames every picture of `seq` (the water's over 12 frames
/// sampled across it, padded by 3%), and the water's spacing.
fn framing(seq: &Sequence) -> Result<(Vec3, Vec3, Option<f32>), DrawError> {
    let mut frame_box: Option<Aabb> = None;
    let mut spacing = None;
    for k in evenly_spaced(seq.frames.len(), 12) {
        let f = &seq.frames[k];
        let (_, c) = read_frame(f)?;
        let w = water_of(&c, 1.0);
        if spacing.is_none() {
            spacing = aerate_core::estimate_spacing(&w.positions);
        }
        if let Some(b) = Aabb::of_finite(w.positions.iter().copied()) {
            frame_box = Some(frame_box.map_or(b, |f| f.union(b)));
        }
    }
    let Some(Aabb { min: lo, max: hi }) = frame_box else {
        return Err(DrawError::NoWater);
    };
    let pad = (hi - lo).max_element() * 0.03;
    Ok((lo - pad, hi + pad, spacing))
}

/// One frame's bubbles as drawn: positions, radii, and which are foam
/// points (`type` 1).
#[derive(Default)]
struct BubbleFrame {
    positions: Vec<Vec3>,
    radii: Vec<f32>,
    foam: Vec<bool>,
}

impl BubbleFrame {
    /// The bubbles of frame `frame` in the file at `path`.
    fn read(frame: i64, path: &Path) -> Result<Self, DrawError> {
        let (_, bc) = io::read(path).map_err(|source| DrawError::Frame { frame, source })?;
        Ok(Self {
            radii: radii_of(&bc),
            foam: bc
                .ints(&["type"])
                .map(|(_, t)| t.iter().map(|&t| t == 1).collect())
                .unwrap_or_default(),
            positions: bc.positions.iter().map(|p| Vec3::from_array(*p)).collect(),
        })
    }
}

/// Draws `aerate run --stats` output: bubbles alive, emitted and burst per frame.
///
/// # Errors
/// An unreadable or malformed CSV, an unwritable PNG.
pub fn plot(stats: &Path, out: &Path) -> Result<(), DrawError> {
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        fs::create_dir_all(dir).map_err(|source| DrawError::File {
            path: dir.to_owned(),
            doing: "cannot create",
            source,
        })?;
    }
    let text = fs::read_to_string(stats).map_err(|source| DrawError::File {
        path: stats.to_owned(),
        doing: "cannot read",
        source,
    })?;
    let bad = |message: String| DrawError::Stats {
        path: stats.to_owned(),
        message,
    };
    let mut lines = text.lines();
    let header: Vec<&str> = lines
        .next()
        .ok_or_else(|| bad("empty".into()))?
        .split(',')
        .collect();
    let col = |n: &str| {
        header
            .iter()
            .position(|h| *h == n)
            .ok_or_else(|| bad(format!("no `{n}` column")))
    };
    let (cf, ca, ce, cb) = (col("frame")?, col("alive")?, col("emitted")?, col("burst")?);
    // Bursts that became foam (`--foam`) and bubbles that left the water
    // (isolated, escaped, in spray); older files may have no such column.
    let cfoam = col("foamed").ok();
    let ciso = col("culled_isolated").ok();
    let mut rows: Vec<[f64; 6]> = Vec::new();
    for (i, l) in lines.enumerate() {
        let f: Vec<&str> = l.split(',').collect();
        let get = |c: usize| {
            f.get(c)
                .and_then(|v| v.parse::<f64>().ok())
                .ok_or_else(|| bad(format!("line {}: bad number", i + 2)))
        };
        let optional = |c: Option<usize>| c.map_or(Ok(0.0), get);
        rows.push([
            get(cf)?,
            get(ca)?,
            get(ce)?,
            get(cb)?,
            optional(cfoam)?,
            optional(ciso)?,
        ]);
    }
    if rows.is_empty() {
        return Err(bad("no rows".into()));
    }
    let (w, h) = (960usize, 480usize);
    let mut c = Canvas::new(w, h, BG);
    let (left, right, top, bottom) = (70.0, 20.0, 50.0, 40.0);
    let f0 = rows[0][0];
    let f1 = rows[rows.len() - 1][0].max(f0 + 1.0);
    let ymax = rows
        .iter()
        .flat_map(|r| [r[1], r[2], r[3], r[4], r[5]])
        .fold(1.0f64, f64::max);
    let px = |f: f64| left + (f - f0) / (f1 - f0) * (w as f64 - left - right);
    let py = |v: f64| h as f64 - bottom - v / ymax * (h as f64 - top - bottom);
    c.line(
        left as f32,
        py(0.0) as f32,
        (w as f64 - right) as f32,
        py(0.0) as f32,
        INK,
    );
    c.line(left as f32, top as f32, left as f32, py(0.0) as f32, INK);
    c.text(8, py(ymax) as i64 - 4, &format!("{ymax:.0}"), 1, INK);
    c.text(8, py(0.0) as i64 - 4, "0", 1, INK);
    c.text(
        left as i64,
        h as i64 - 20,
        &format!("frame {f0:.0}"),
        1,
        INK,
    );
    c.text(
        w as i64 - 90,
        h as i64 - 20,
        &format!("frame {f1:.0}"),
        1,
        INK,
    );
    let series: [(usize, [f32; 3], &str); 5] = [
        (1, [1.0, 1.0, 1.0], "alive"),
        (2, [0.3, 0.8, 1.0], "emitted"),
        (3, [1.0, 0.5, 0.3], "burst"),
        (4, [1.0, 0.9, 0.55], "to foam"),
        (5, [0.7, 0.55, 1.0], "isolated"),
    ];
    for (k, (idx, color, name)) in series.iter().enumerate() {
        for pair in rows.windows(2) {
            c.line(
                px(pair[0][0]) as f32,
                py(pair[0][*idx]) as f32,
                px(pair[1][0]) as f32,
                py(pair[1][*idx]) as f32,
                *color,
            );
        }
        c.text(left as i64 + 10 + k as i64 * 170, 14, name, 2, *color);
    }
    c.save_png(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bubble_behind_water_is_drawn_under_it_and_one_in_front_over_it() {
        // A slab of water dots, ten layers at z 0.45 to 0.54, over x, y in
        // [0.3, 0.7], and two
        // bubbles at the slab's middle, one behind it (z = 0.1) and one in
        // front (z = 0.9), seen from +z in the side view of a Y-up scene.
        let mut water = Vec::new();
        for i in 0..40 {
            for j in 0..40 {
                for k in 0..10 {
                    let z = 0.45 + 0.01 * k as f32;
                    water.push(Vec3::new(0.3 + 0.01 * i as f32, 0.3 + 0.01 * j as f32, z));
                }
            }
        }
        let brightness = |z: f32| {
            let bubbles = [Vec3::new(0.5, 0.5, z)];
            let scene = Scene {
                frame: 1,
                water: &water,
                bubbles: &bubbles,
                radii: &[0.03],
                foam: &[],
                spacing: Some(0.01),
                up: UpAxis::Y,
            };
            let c = draw(&scene, Vec3::ZERO, Vec3::ONE, 400);
            // The bubble's centre in the side view: x 20 + 0.5 s, y from
            // the bottom 20 + 0.5 s.
            let s = (400.0 - 40.0 - 2.0 * HEADER) / 1.0;
            let (x, y) = (20.0 + 0.5 * s, 400.0 - 20.0 - 0.5 * s);
            // Red: white bubbles have it, blue water little.
            c.px[y as usize * c.width + x as usize][0]
        };
        let (behind, front) = (brightness(0.1), brightness(0.9));
        assert!(front > 0.85, "in front: {front}");
        assert!(
            behind < 0.7 * front,
            "behind {behind} against in front {front}"
        );
    }
}
