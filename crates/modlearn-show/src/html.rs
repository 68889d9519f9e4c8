//! The self-contained HTML viewer: one file, inline script and style, the
//! trace embedded as JSON.

use crate::trace::Trace;
use modlearn_sim::Pos;
use std::fmt::Write as _;

/// The viewer page; `/*TITLE*/` and `/*DATA*/` are filled in, and the
/// marks `/*@NAME*/` and `<!--@NAME-->` take the task's parts (for a plain
/// locomotion trace, nothing: its page is what it was before tasks).
pub(crate) const TEMPLATE: &str = include_str!("viewer.html");

/// The task's parts of the page: a preface, then `@@NAME` lines, each
/// starting a part that runs to the next.
pub(crate) const TASK_PARTS: &str = include_str!("viewer_task.html");

/// The task's parts, `(name, text)`, in the file's order.
fn task_parts() -> impl Iterator<Item = (&'static str, &'static str)> {
    TASK_PARTS.split("\n@@").skip(1).map(|part| {
        let (name, text) = part.split_once('\n').unwrap_or((part, ""));
        (name.trim(), text)
    })
}

/// The template with its marks filled: the task's parts, or nothing.
fn page(with_task: bool) -> String {
    let mut page = TEMPLATE.to_string();
    for (name, text) in task_parts() {
        let text = if with_task { text } else { "" };
        for mark in [format!("/*@{name}*/"), format!("<!--@{name}-->")] {
            page = page.replace(&mark, text);
        }
    }
    page
}

/// How to render the HTML viewer.
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash)]
pub struct HtmlOptions {
    /// The page's heading (default: a description of the episode).
    pub title: Option<String>,
}

/// Renders the interactive viewer for `trace`: a single HTML file that needs
/// no network, with play/pause, stepping by action or by turn, a scrub
/// slider, a speed control and a panel with the acting module's 3×3
/// observation, its action and whether it moved. A trace of a task also
/// shows its cells (the goal a star, target cells outlined, a module on one
/// green), a panel with the task's measure (reach: the goal's distance to
/// the nearest module, by a breadth-first search in the page; tower: the
/// height; shape: the modules on targets), the sensors' values, the
/// success, and a chart of the measure over the episode.
///
/// The trace is embedded compactly in a `<script type="application/json"
/// id="modlearn-trace">` tag: the header, then three numbers per action,
/// `module, obs, action + 9·moved + 18·fall` (`from` and `to` follow from
/// the replay), and for a task its name, sensors, cells and success. The
/// file is at most 48 KiB + 16 bytes per action + 16 bytes per module,
/// obstacle or target cell.
///
/// The page exposes `window.modlearnViewer` (`frameCount()`, `frame()`,
/// `goto(i)`, `positions()` (the cells drawn, `[[x, y], ...]` by module id),
/// `pixelOf(x, y)`, `stepAction(d)`, `stepTurn(d)`, `play()`, `pause()`; for
/// a task also `task()`, `measure()`, `measures()` and `success()`) and
/// sets `document.documentElement.dataset.viewer = "ready"` once drawn.
pub fn render_html(trace: &Trace, options: &HtmlOptions) -> String {
    let data = data_json(trace);
    let h = &trace.header;
    let plain = h.is_plain_locomotion();
    let title = options.title.clone().unwrap_or_else(|| {
        let task = if plain { String::new() } else { format!(", {} task", h.task) };
        format!(
            "modlearn episode: {} modules, {} turns, {} motion, {} observations{task}",
            h.modules.len(),
            trace.turn_count(),
            h.motion,
            h.observation
        )
    });
    let template = page(!plain);
    let mut out = String::with_capacity(template.len() + data.len() + 256);
    let (head, rest) = template.split_once("/*DATA*/").expect("the template has a data slot");
    out.push_str(&head.replace("/*TITLE*/", &escape_html(&title)));
    out.push_str(&data);
    out.push_str(rest);
    out
}

fn escape_html(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

fn push_flat(out: &mut String, cells: &[Pos]) {
    out.push('[');
    for (i, p) in cells.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        let _ = write!(out, "{},{}", p.x, p.y);
    }
    out.push(']');
}

/// The embedded JSON. It holds only numbers and setting names, so it cannot
/// contain `</script>`; `<` is escaped anyway as a precaution.
fn data_json(trace: &Trace) -> String {
    let h = &trace.header;
    let e = trace.extent();
    let mut s = String::with_capacity(64 + trace.steps.len() * 12 + h.modules.len() * 8);
    let _ = write!(
        s,
        "{{\"format\":\"modlearn-viewer\",\"version\":1,\"motion\":\"{}\",\"observation\":\"{}\",\"ground\":\"{}\",\"turns\":{},\"order\":\"{}\",\"extent\":[{},{},{}],\"obstacles\":",
        h.motion, h.observation, h.ground, h.turns, h.order, e.x_min, e.x_max, e.y_max
    );
    push_flat(&mut s, &h.obstacles);
    s.push_str(",\"modules\":");
    push_flat(&mut s, &h.modules);
    s.push_str(",\"turn_ends\":[");
    for (i, f) in trace.turn_ends().iter().enumerate() {
        if i > 0 {
            s.push(',');
        }
        let _ = write!(s, "{f}");
    }
    s.push_str("],\"steps\":[");
    for (i, st) in trace.steps.iter().enumerate() {
        if i > 0 {
            s.push(',');
        }
        let code = st.action.index() as u64 + 9 * u64::from(st.moved) + 18 * st.fall as u64;
        let _ = write!(s, "{},{},{}", st.module.0, st.obs.0, code);
    }
    s.push(']');
    match &trace.end {
        Some(end) => {
            s.push_str(",\"reward\":");
            match end.reward {
                Some(r) if r.is_finite() => {
                    let _ = write!(s, "{r}");
                }
                _ => s.push_str("null"),
            }
        }
        None => s.push_str(",\"reward\":null"),
    }
    if !h.is_plain_locomotion() {
        let _ = write!(s, ",\"task\":\"{}\",\"sensors\":[", h.task);
        for (i, k) in h.sensors.iter().enumerate() {
            let _ = write!(s, "{}\"{k}\"", if i > 0 { "," } else { "" });
        }
        s.push(']');
        if let Some(g) = h.cells.goal {
            let _ = write!(s, ",\"goal\":[{},{}]", g.x, g.y);
        }
        s.push_str(",\"targets\":");
        push_flat(&mut s, &h.cells.targets);
        let success = trace.end.as_ref().and_then(|e| e.success);
        let _ = write!(s, ",\"success\":{}", success.map_or("null", |b| if b { "true" } else { "false" }));
    }
    s.push('}');
    s.replace('<', "\\u003c")
}
