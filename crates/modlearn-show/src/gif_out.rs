//! The GIF: the same picture as the SVG, rasterised, for places where SVG
//! animation does not play.

use crate::raster::{Canvas, PALETTE, TASK_PALETTE, colour};
use crate::sample::{Animation, Sampling, fit};
use crate::trace::Trace;

/// How to render the GIF.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct GifOptions {
    /// Size of one cell in pixels (shrunk, down to 1, to fit the maxima).
    pub cell_px: u32,
    /// Widest image, in pixels (exceeded only by episodes wider than this
    /// many cells, drawn at 1 pixel a cell).
    pub max_width_px: u32,
    /// Tallest image, in pixels (as above).
    pub max_height_px: u32,
    /// How long one frame shows, in milliseconds (GIF counts in 10 ms).
    pub frame_ms: u32,
    /// How long the last frame holds before the animation loops, in ms.
    pub end_pause_ms: u32,
    /// At most this many frames (the episode is sampled coarser beyond).
    pub max_frames: usize,
    /// The size bound: the episode is sampled coarser until the GIF fits.
    pub max_bytes: usize,
}

impl Default for GifOptions {
    fn default() -> GifOptions {
        GifOptions {
            cell_px: 12,
            max_width_px: 1200,
            max_height_px: 800,
            frame_ms: 200,
            end_pause_ms: 1000,
            max_frames: 500,
            max_bytes: 4 << 20,
        }
    }
}

/// The most pixels a GIF frame may hold (4096 × 4096): an episode too wide
/// and tall to draw within it at one pixel a cell is refused.
pub const MAX_GIF_PIXELS: u64 = 1 << 24;

/// Why no GIF was made.
#[derive(Debug, thiserror::Error)]
pub enum GifError {
    /// The encoder failed (it writes to memory, so only for impossible sizes).
    #[error("GIF encoding failed: {0}")]
    Encoding(#[from] gif::EncodingError),
    /// The episode spans more cells than a GIF frame may hold.
    #[error(
        "the episode spans {cols} × {rows} cells: a GIF of it would hold {pixels} pixels a frame, more than the limit of {max} (an SVG or the HTML viewer can show it)",
        max = MAX_GIF_PIXELS
    )]
    TooLarge {
        /// Columns to draw.
        cols: u64,
        /// Rows to draw.
        rows: u64,
        /// Pixels a frame would need at one pixel a cell.
        pixels: u64,
    },
}

/// Renders `trace` as an animated GIF: ground, obstacles, modules, the
/// task's cells (the goal a gold disc, target cells outlined in green, a
/// module on one filled green), the centre of mass and its trail and a turn
/// counter, one frame per turn (sampled
/// coarser to stay within `max_frames` and `max_bytes`). Frames after the
/// first hold only the rectangle that changed.
pub fn render_gif(trace: &Trace, options: &GifOptions) -> Result<Animation<Vec<u8>>, GifError> {
    let e = trace.extent();
    let (cols, rows) = (e.width() as u64 + 2, e.height() as u64 + 2);
    let pixels = cols.saturating_mul(rows + 8);
    if pixels > MAX_GIF_PIXELS {
        return Err(GifError::TooLarge { cols, rows, pixels });
    }
    Ok(fit(trace, options.max_frames.max(2), options.max_bytes, |s| encode(trace, options, s), Vec::len)?)
}

struct Layout {
    cell: i64,
    x0: i32,
    y_top: i32,
    band: i64,
    width: usize,
    height: usize,
    scale: i64,
}

impl Layout {
    fn new(trace: &Trace, o: &GifOptions) -> Layout {
        let e = trace.extent();
        let cols = e.width() as i64 + 2;
        let rows = e.height() as i64 + 2; // a margin row above, the ground row below
        let fit_w = o.max_width_px as i64 / cols;
        let fit_h = o.max_height_px as i64 * 7 / 8 / rows;
        let cell = (o.cell_px as i64).min(fit_w).min(fit_h).max(1);
        let scale = ((cols * cell) / 160).clamp(1, 4);
        let band = 7 * scale;
        let width = (cols * cell).min(u16::MAX as i64) as usize;
        let height = (band + rows * cell).min(u16::MAX as i64) as usize;
        Layout { cell, x0: e.x_min - 1, y_top: e.y_max + 1, band, width, height, scale }
    }

    /// The top-left pixel of cell `(x, y)`.
    fn pixel(&self, x: i32, y: i32) -> (i64, i64) {
        ((x - self.x0) as i64 * self.cell, self.band + (self.y_top - y) as i64 * self.cell)
    }

    fn centre(&self, x: f64, y: f64) -> (i64, i64) {
        let c = self.cell as f64;
        (
            ((x - self.x0 as f64 + 0.5) * c).round() as i64,
            (self.band as f64 + (self.y_top as f64 - y + 0.5) * c).round() as i64,
        )
    }
}

fn encode(trace: &Trace, o: &GifOptions, s: &Sampling) -> Result<Vec<u8>, gif::EncodingError> {
    let h = &trace.header;
    let l = Layout::new(trace, o);
    let mut base = Canvas::new(l.width, l.height, colour::BACKGROUND);
    let (gx, gy) = l.pixel(l.x0, -1);
    base.fill_rect(gx, gy, l.width as i64, l.cell, colour::GROUND);
    for p in &h.obstacles {
        let (x, y) = l.pixel(p.x, p.y);
        base.fill_rect(x, y, l.cell, l.cell, colour::OBSTACLE);
    }

    // Task cells: the palette grows only for traces that have them.
    let cells = &h.cells;
    let has_task = !h.is_plain_locomotion();
    let edge = (l.cell / 6).max(1);
    let outline = |c: &mut Canvas, p: &modlearn_sim::Pos| {
        let (x, y) = l.pixel(p.x, p.y);
        c.fill_rect(x, y, l.cell, edge, colour::TARGET);
        c.fill_rect(x, y + l.cell - edge, l.cell, edge, colour::TARGET);
        c.fill_rect(x, y, edge, l.cell, colour::TARGET);
        c.fill_rect(x + l.cell - edge, y, edge, l.cell, colour::TARGET);
    };
    let palette: &[u8] = if has_task { &TASK_PALETTE } else { &PALETTE };

    let mut out = Vec::new();
    {
        let mut enc = gif::Encoder::new(&mut out, l.width as u16, l.height as u16, palette)?;
        enc.set_repeat(gif::Repeat::Infinite)?;
        let mut replay = trace.replay();
        let mut previous: Option<Canvas> = None;
        let mut last_com: Option<(i64, i64)> = None;
        let thick = (l.cell / 4).max(1);
        for (k, (&f, &t)) in s.frames.iter().zip(&s.turns_done).enumerate() {
            replay.advance_to(f);
            let (cx, cy) = replay.center_of_mass();
            let com = l.centre(cx, cy);
            // The trail goes on the base layer, so it accumulates.
            if let Some(prev) = last_com {
                base.line(prev, com, thick, colour::TRAIL);
            }
            last_com = Some(com);
            let mut c = base.clone();
            // Target outlines over the trail, under the modules.
            cells.targets.iter().for_each(|p| outline(&mut c, p));
            for p in replay.positions() {
                let (x, y) = l.pixel(p.x, p.y);
                let fill = if cells.targets.binary_search(p).is_ok() { colour::ON_TARGET } else { colour::MODULE };
                if l.cell >= 4 {
                    c.fill_rect(x, y, l.cell, l.cell, colour::BORDER);
                    c.fill_rect(x + 1, y + 1, l.cell - 2, l.cell - 2, fill);
                } else {
                    c.fill_rect(x, y, l.cell, l.cell, fill);
                }
            }
            if let Some(g) = cells.goal {
                // A gold disc with a dark rim, over whatever stands there.
                let (gx, gy) = l.centre(g.x as f64, g.y as f64);
                let r = (l.cell * 2 / 5).max(1);
                c.disc(gx, gy, r, colour::GOAL_EDGE);
                if r > 2 {
                    c.disc(gx, gy, r - 1, colour::GOAL);
                }
            }
            c.disc(com.0, com.1, (l.cell / 3).max(1), colour::COM);
            c.text(l.scale, l.scale, l.scale, &format!("{t}/{}", h.turns), colour::TEXT);

            let last = k + 1 == s.len();
            let ms = o.frame_ms + if last { o.end_pause_ms } else { 0 };
            let delay = (ms / 10).clamp(2, u16::MAX as u32) as u16;
            let (x, y, w, hh) = match &previous {
                None => (0, 0, l.width, l.height),
                Some(p) => c.diff_box(p).unwrap_or((0, 0, 1, 1)),
            };
            let mut frame = gif::Frame::from_indexed_pixels(w as u16, hh as u16, c.crop(x, y, w, hh), None);
            frame.left = x as u16;
            frame.top = y as u16;
            frame.delay = delay;
            frame.dispose = gif::DisposalMethod::Keep;
            enc.write_frame(&frame)?;
            previous = Some(c);
        }
    }
    Ok(out)
}
