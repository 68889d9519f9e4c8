//! The animated SVG: SMIL animation, no script, so it plays in an `<img>`.

use crate::measure::Measure;
use crate::sample::{Animation, Sampling, fit};
use crate::trace::Trace;
use modlearn_sim::Pos;
use std::convert::Infallible;
use std::fmt::Write as _;

/// Whether modules carry their id.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Labels {
    /// Ids on robots of at most 100 modules.
    #[default]
    Auto,
    /// Always.
    Always,
    /// Never.
    Never,
}

/// How to render the SVG.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SvgOptions {
    /// Size of one cell in pixels (the `width`/`height` attributes; scaled
    /// down so that the picture is at most `max_width_px` wide).
    pub cell_px: u32,
    /// Widest picture, in pixels.
    pub max_width_px: u32,
    /// Module ids on the modules.
    pub labels: Labels,
    /// How long one frame shows, in milliseconds.
    pub frame_ms: u32,
    /// How many frames the last one holds before the animation loops.
    pub end_pause_frames: u32,
    /// At most this many frames (the episode is sampled coarser beyond).
    pub max_frames: usize,
    /// The size bound: the episode is sampled coarser until the SVG fits.
    /// It always fits for robots of up to 20,000 modules (start and end
    /// alone cost about 200 bytes a module).
    pub max_bytes: usize,
}

impl Default for SvgOptions {
    fn default() -> SvgOptions {
        SvgOptions {
            cell_px: 24,
            max_width_px: 1200,
            labels: Labels::Auto,
            frame_ms: 200,
            end_pause_frames: 5,
            max_frames: 1001,
            max_bytes: 4 << 20,
        }
    }
}

/// Renders `trace` as an animated SVG: ground, obstacles, modules (ids
/// optional), the centre of mass and its trail, and a turn counter, one frame
/// per turn (sampled coarser to stay within `max_frames` and `max_bytes`).
/// A task's trace adds its goal (a star), its target cells (outlined,
/// filled while a module stands on one), its measure in the counter
/// (`turn 3/80 · d = 5`) and, on the last frame, the success.
///
/// Modules are `<rect>`s that move by a discrete `<animateTransform>` listing
/// only the frames where they changed cell, in "unfallen" coordinates (the
/// row plus the total fall so far); the whole robot's falls are one
/// animation of its group. So the file grows with the number of module moves
/// shown, not with modules × frames.
pub fn render_svg(trace: &Trace, options: &SvgOptions) -> Animation<String> {
    let max_frames = options.max_frames.clamp(2, 20_000);
    let Ok(animation) =
        fit::<_, Infallible>(trace, max_frames, options.max_bytes, |s| Ok(draw(trace, options, s)), String::len);
    animation
}

/// Appends `k / total` with 5 decimals, trailing zeros trimmed.
fn frac(out: &mut String, k: usize, total: usize) {
    if k == 0 {
        out.push('0');
        return;
    }
    let v = format!("{:.5}", k as f64 / total as f64);
    out.push_str(v.trim_end_matches('0').trim_end_matches('.'));
}

/// Appends a number with at most 2 decimals.
fn num(out: &mut String, x: f64) {
    let v = format!("{x:.2}");
    let v = v.trim_end_matches('0').trim_end_matches('.');
    out.push_str(if v == "-0" { "0" } else { v });
}

struct Timing {
    total: usize,
    dur: String,
}

impl Timing {
    /// `<animate…>` attributes for values at `frames` (sampled frame numbers).
    fn attrs(&self, out: &mut String, frames: &[usize]) {
        out.push_str("\" keyTimes=\"");
        for (i, &k) in frames.iter().enumerate() {
            if i > 0 {
                out.push(';');
            }
            frac(out, k, self.total);
        }
        let _ = write!(out, "\" dur=\"{}\" calcMode=\"discrete\" repeatCount=\"indefinite\"/>", self.dur);
    }
}

fn draw(trace: &Trace, o: &SvgOptions, s: &Sampling) -> String {
    let h = &trace.header;
    let n = h.modules.len();
    let ext = trace.extent();
    let labels = match o.labels {
        Labels::Auto => n <= 100,
        Labels::Always => true,
        Labels::Never => false,
    };

    // Replay in unfallen coordinates, recording each module's cell at the
    // sampled frames where it changed.
    let mut ux: Vec<i32> = h.modules.iter().map(|p| p.x).collect();
    let mut uy: Vec<i32> = h.modules.iter().map(|p| p.y).collect();
    let mut changes: Vec<Vec<(u32, i32, i32)>> = vec![Vec::new(); n];
    let mut dirty: Vec<u32> = Vec::new();
    let mut is_dirty = vec![false; n];
    let (mut sum_x, mut sum_uy) =
        (ux.iter().map(|&x| x as i64).sum::<i64>(), uy.iter().map(|&y| y as i64).sum::<i64>());
    let mut fallen: i64 = 0;
    let mut falls: Vec<(usize, i64)> = Vec::new();
    let mut com: Vec<(f64, f64)> = Vec::with_capacity(s.len());
    let record_com = |com: &mut Vec<(f64, f64)>, sum_x: i64, sum_uy: i64, fallen: i64| {
        let n = n as f64;
        com.push((sum_x as f64 / n, (sum_uy - fallen * n as i64) as f64 / n));
    };
    record_com(&mut com, sum_x, sum_uy, fallen);
    let mut next = 1;
    for (j, st) in trace.steps.iter().enumerate() {
        if st.moved {
            let m = st.module.index();
            let (nx, ny) = (st.to.x, (st.to.y as i64 + fallen) as i32);
            sum_x += (nx - ux[m]) as i64;
            sum_uy += (ny - uy[m]) as i64;
            ux[m] = nx;
            uy[m] = ny;
            if !is_dirty[m] {
                is_dirty[m] = true;
                dirty.push(m as u32);
            }
        }
        fallen += st.fall as i64;
        if next < s.len() && s.frames[next] == j + 1 {
            for &m in &dirty {
                let m = m as usize;
                is_dirty[m] = false;
                let last = changes[m].last().map_or((h.modules[m].x, h.modules[m].y), |&(_, x, y)| (x, y));
                if last != (ux[m], uy[m]) {
                    changes[m].push((next as u32, ux[m], uy[m]));
                }
            }
            dirty.clear();
            if falls.last().map_or(0, |f| f.1) != fallen {
                falls.push((next, fallen));
            }
            record_com(&mut com, sum_x, sum_uy, fallen);
            next += 1;
        }
    }

    let total = s.len() + o.end_pause_frames as usize;
    let timing = Timing { total, dur: format!("{}ms", total as u64 * o.frame_ms.max(1) as u64) };

    // View: one margin column each side, the ground row below, a margin row
    // and a band for the counter above. SVG y grows down: cell (x, y) is the
    // unit square at (x, -y - 1).
    let x0 = ext.x_min - 1;
    let w = ext.width() + 2;
    let font = (w as f64 / 30.0).max(1.0);
    let band = (font * 1.5).ceil() as i32;
    let top = -(ext.y_max + 2) - band;
    let ht = ext.y_max + 3 + band;
    let cell_px = (o.cell_px.max(1) as f64).min(o.max_width_px.max(1) as f64 / w as f64);

    let mut out = String::with_capacity(4096 + n * 64);
    let _ = writeln!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"{x0} {top} {w} {ht}\" width=\"{}\" height=\"{}\" font-family=\"sans-serif\">",
        (w as f64 * cell_px).round(),
        (ht as f64 * cell_px).round()
    );
    let task = task_frames(trace, s);
    let _ = write!(
        out,
        "<title>modlearn episode: {n} modules, {} turns, {} motion{}</title>\n\
         <style>.m{{fill:#3b6fd4;stroke:#1d3c7a;stroke-width:.08}}.o{{fill:#4a4a4a}}.l{{fill:#fff;font-size:.5px;text-anchor:middle;dominant-baseline:central}}.c{{font-size:{font:.2}px;fill:#222}}{}</style>\n",
        trace.turn_count(),
        h.motion,
        if task.is_some() { format!(", {} task", h.task) } else { String::new() },
        if task.is_some() { TASK_STYLE } else { "" }
    );
    let _ = writeln!(out, "<rect x=\"{x0}\" y=\"{top}\" width=\"{w}\" height=\"{ht}\" fill=\"#fff\"/>");
    let _ = writeln!(out, "<rect x=\"{x0}\" y=\"0\" width=\"{w}\" height=\"1\" fill=\"#8d6e4c\"/>");
    for p in &h.obstacles {
        let _ = writeln!(out, "<rect class=\"o\" x=\"{}\" y=\"{}\" width=\"1\" height=\"1\"/>", p.x, -p.y - 1);
    }

    // The trail of the centre of mass, revealed frame by frame by moving a
    // single dash along it.
    let pts: Vec<(f64, f64)> = com.iter().map(|&(x, y)| (x + 0.5, -y - 0.5)).collect();
    let mut cum = vec![0.0; pts.len()];
    for i in 1..pts.len() {
        cum[i] = cum[i - 1] + ((pts[i].0 - pts[i - 1].0).powi(2) + (pts[i].1 - pts[i - 1].1).powi(2)).sqrt();
    }
    let length = cum.last().copied().unwrap_or(0.0);
    if length > 0.0 {
        out.push_str("<polyline fill=\"none\" stroke=\"#f08080\" stroke-width=\".15\" points=\"");
        for (i, &(x, y)) in pts.iter().enumerate() {
            if i > 0 {
                out.push(' ');
            }
            num(&mut out, x);
            out.push(',');
            num(&mut out, y);
        }
        let l = (length * 100.0).ceil() / 100.0;
        out.push_str("\" stroke-dasharray=\"");
        num(&mut out, l);
        out.push(' ');
        num(&mut out, l + 1.0);
        out.push_str("\" stroke-dashoffset=\"");
        num(&mut out, l);
        out.push_str("\"><animate attributeName=\"stroke-dashoffset\" values=\"");
        for (i, &c) in cum.iter().enumerate() {
            if i > 0 {
                out.push(';');
            }
            num(&mut out, l - c);
        }
        let all: Vec<usize> = (0..pts.len()).collect();
        timing.attrs(&mut out, &all);
        out.push_str("</polyline>\n");
    }

    // The robot.
    out.push_str("<g>");
    if !falls.is_empty() {
        out.push_str("<animateTransform attributeName=\"transform\" type=\"translate\" values=\"0 0");
        let mut at = vec![0];
        for &(k, f) in &falls {
            let _ = write!(out, ";0 {f}");
            at.push(k);
        }
        timing.attrs(&mut out, &at);
    }
    out.push('\n');
    let mut at = Vec::new();
    for (m, start) in h.modules.iter().enumerate() {
        let (x, y) = (start.x, -start.y - 1);
        let rect = format!("<rect class=\"m\" x=\"{x}\" y=\"{y}\" width=\"1\" height=\"1\"/>");
        let ch = &changes[m];
        if labels {
            let _ =
                write!(out, "<g>{rect}<text class=\"l\" x=\"{}\" y=\"{}\">{m}</text>", x as f64 + 0.5, y as f64 + 0.5);
        } else if ch.is_empty() {
            out.push_str(&rect);
        } else {
            let _ = write!(out, "<rect class=\"m\" x=\"{x}\" y=\"{y}\" width=\"1\" height=\"1\">");
        }
        if !ch.is_empty() {
            out.push_str("<animateTransform attributeName=\"transform\" type=\"translate\" values=\"0 0");
            at.clear();
            at.push(0);
            for &(k, cx, cy) in ch {
                let _ = write!(out, ";{} {}", cx - start.x, start.y - cy);
                at.push(k as usize);
            }
            timing.attrs(&mut out, &at);
        }
        if labels {
            out.push_str("</g>");
        } else if !ch.is_empty() {
            out.push_str("</rect>");
        }
        out.push('\n');
    }
    out.push_str("</g>\n");
    if let Some(task) = &task {
        draw_task_cells(&mut out, trace, task, &timing);
    }

    // The centre of mass.
    if let Some(&(cx, cy)) = pts.first() {
        out.push_str("<circle r=\".3\" cx=\"");
        num(&mut out, cx);
        out.push_str("\" cy=\"");
        num(&mut out, cy);
        out.push_str("\" fill=\"#d62828\" stroke=\"#fff\" stroke-width=\".06\">");
        if length > 0.0 {
            out.push_str("<animateTransform attributeName=\"transform\" type=\"translate\" values=\"");
            for (i, &(x, y)) in pts.iter().enumerate() {
                if i > 0 {
                    out.push(';');
                }
                num(&mut out, x - cx);
                out.push(' ');
                num(&mut out, y - cy);
            }
            let all: Vec<usize> = (0..pts.len()).collect();
            timing.attrs(&mut out, &all);
        }
        out.push_str("</circle>\n");
    }

    // The turn counter: one text per frame, visible during its frame.
    let tx = x0 as f64 + 0.3;
    let ty = top as f64 + band as f64 * 0.7;
    for (k, &t) in s.turns_done.iter().enumerate() {
        let _ = write!(out, "<text class=\"c\" x=\"{tx:.1}\" y=\"{ty:.2}\"");
        let last = k + 1 == s.len();
        let measure = task.as_ref().map_or(String::new(), |task| task.caption(trace, k, last));
        if s.len() == 1 {
            let _ = writeln!(out, ">turn {t}/{}{measure}</text>", h.turns);
            continue;
        }
        let _ = write!(
            out,
            " visibility=\"hidden\">turn {t}/{}{measure}<animate attributeName=\"visibility\" values=\"",
            h.turns
        );
        match (k, last) {
            (0, _) => {
                out.push_str("visible;hidden");
                timing.attrs(&mut out, &[0, 1]);
            }
            (_, true) => {
                out.push_str("hidden;visible");
                timing.attrs(&mut out, &[0, k]);
            }
            _ => {
                out.push_str("hidden;visible;hidden");
                timing.attrs(&mut out, &[0, k, k + 1]);
            }
        }
        out.push_str("</text>\n");
    }
    out.push_str("</svg>\n");
    out
}

/// The task's classes: the goal (a star) and target cells (outlined, filled
/// while a module stands on them).
const TASK_STYLE: &str =
    ".g{fill:#ffc800;stroke:#7a5c00;stroke-width:.06}.t{fill:#2a9d3a;stroke:#2a9d3a;stroke-width:.12}";

/// What the task shows at each sampled frame.
struct TaskFrames {
    measures: Vec<Measure>,
    /// For each target cell, the sampled frames where its occupancy changed
    /// (to the state given).
    target_changes: Vec<Vec<(usize, bool)>>,
    target_start: Vec<bool>,
}

impl TaskFrames {
    /// The counter's text after `turn t/T`: the measure and, on the last
    /// frame, the success.
    fn caption(&self, trace: &Trace, k: usize, last: bool) -> String {
        let success = match (last, trace.end.as_ref().and_then(|e| e.success)) {
            (true, Some(true)) => " \u{b7} success",
            (true, Some(false)) => " \u{b7} no success",
            _ => "",
        };
        format!(" \u{b7} {}{success}", self.measures[k])
    }
}

/// The task's measure and target occupancy at the sampled frames: `None`
/// for locomotion (whose picture stays as it was, byte for byte).
fn task_frames(trace: &Trace, s: &Sampling) -> Option<TaskFrames> {
    let h = &trace.header;
    if h.is_plain_locomotion() {
        return None;
    }
    let measure = trace.task_measure();
    let targets = &h.cells.targets;
    let mut replay = trace.replay();
    let mut measures = Vec::with_capacity(s.len());
    let mut now = vec![false; targets.len()];
    let mut target_start = Vec::new();
    let mut target_changes = vec![Vec::new(); targets.len()];
    for (k, &f) in s.frames.iter().enumerate() {
        replay.advance_to(f);
        measures.push(measure.at(replay.positions()));
        let mut next = vec![false; targets.len()];
        for p in replay.positions() {
            if let Ok(i) = targets.binary_search(p) {
                next[i] = true;
            }
        }
        if k == 0 {
            target_start.clone_from(&next);
        } else {
            for (i, (&a, &b)) in now.iter().zip(&next).enumerate() {
                if a != b {
                    target_changes[i].push((k, b));
                }
            }
        }
        now = next;
    }
    Some(TaskFrames { measures, target_changes, target_start })
}

/// Target cells above the modules (a module on one shows through its
/// fill), then the goal's star.
fn draw_task_cells(out: &mut String, trace: &Trace, task: &TaskFrames, timing: &Timing) {
    let opacity = |on: bool| if on { ".55" } else { "0" };
    let mut at = Vec::new();
    for (i, p) in trace.header.cells.targets.iter().enumerate() {
        let start = task.target_start[i];
        out.push_str("<rect class=\"t\" x=\"");
        num(out, p.x as f64 + 0.08);
        out.push_str("\" y=\"");
        num(out, -p.y as f64 - 0.92);
        let _ = write!(out, "\" width=\".84\" height=\".84\" fill-opacity=\"{}\"", opacity(start));
        let changes = &task.target_changes[i];
        if changes.is_empty() {
            out.push_str("/>\n");
            continue;
        }
        let _ = write!(out, "><animate attributeName=\"fill-opacity\" values=\"{}", opacity(start));
        at.clear();
        at.push(0);
        for &(k, on) in changes {
            let _ = write!(out, ";{}", opacity(on));
            at.push(k);
        }
        timing.attrs(out, &at);
        out.push_str("</rect>\n");
    }
    if let Some(g) = trace.header.cells.goal {
        out.push_str("<polygon class=\"g\" points=\"");
        star(out, g);
        out.push_str("\"/>\n");
    }
}

/// The points of a five-pointed star in cell `g`.
fn star(out: &mut String, g: Pos) {
    let (cx, cy) = (g.x as f64 + 0.5, -g.y as f64 - 0.5);
    for i in 0..10 {
        let r = if i % 2 == 0 { 0.45 } else { 0.19 };
        let a = std::f64::consts::PI * (i as f64 / 5.0 - 0.5);
        if i > 0 {
            out.push(' ');
        }
        num(out, cx + r * a.cos());
        out.push(',');
        num(out, cy + r * a.sin());
    }
}
