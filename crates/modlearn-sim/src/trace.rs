//! The episode trace of SPEC section 11: JSON Lines, one header, one line per
//! module action, one end line. Written by hand so that the bytes are exactly
//! the SPEC's (key order, no spaces).

use crate::episode::{ActionEvent, EpisodeOutcome, Observer};
use crate::geometry::Pos;
use crate::world::World;
use std::fmt::Write as _;
use std::io;

/// An [`Observer`] that writes the trace of every episode it watches to `out`.
/// I/O errors are kept and returned by [`TraceWriter::finish`].
pub struct TraceWriter<W: io::Write> {
    out: W,
    line: String,
    error: Option<io::Error>,
}

impl<W: io::Write> TraceWriter<W> {
    /// A writer into `out` (wrap files in a `BufWriter`).
    pub fn new(out: W) -> TraceWriter<W> {
        TraceWriter { out, line: String::with_capacity(256), error: None }
    }

    /// Flushes and returns the destination, or the first I/O error.
    pub fn finish(mut self) -> io::Result<W> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        self.out.flush()?;
        Ok(self.out)
    }

    fn emit(&mut self) {
        self.line.push('\n');
        if self.error.is_none()
            && let Err(e) = self.out.write_all(self.line.as_bytes())
        {
            self.error = Some(e);
        }
        self.line.clear();
    }
}

fn push_cells(s: &mut String, cells: &[Pos]) {
    s.push('[');
    for (i, p) in cells.iter().enumerate() {
        if i > 0 {
            s.push(',');
        }
        let _ = write!(s, "[{},{}]", p.x, p.y);
    }
    s.push(']');
}

/// The header line of a trace for `world` as it stands now (no newline).
pub fn header_line(world: &World) -> String {
    let c = world.config();
    let mut s = String::new();
    let _ = write!(
        s,
        "{{\"trace\":\"modlearn-episode\",\"version\":1,\"motion\":\"{}\",\"observation\":\"{}\",\"ground\":\"{}\",\"turns\":{},\"order\":\"{}\",",
        c.motion, c.observation, c.ground, c.turns, c.order
    );
    // Only a non-default timing is written, so that sequential traces keep
    // their SPEC v1 bytes.
    if !c.timing.is_sequential() {
        let _ = write!(s, "\"timing\":\"{}\",", c.timing);
    }
    // Likewise the task (SPEC v3 section 13): written only when not locomotion.
    if !c.task.is_locomotion() {
        let _ = write!(s, "\"task\":\"{}\",", c.task);
    }
    if !c.sensors.is_empty() {
        s.push_str("\"sensors\":[");
        for (i, k) in c.sensors.iter().enumerate() {
            let _ = write!(s, "{}\"{k}\"", if i > 0 { "," } else { "" });
        }
        s.push_str("],");
    }
    let cells = world.task_cells();
    if let Some(g) = cells.goal {
        let _ = write!(s, "\"goal\":[{},{}],", g.x, g.y);
    }
    if !cells.targets.is_empty() {
        s.push_str("\"targets\":");
        push_cells(&mut s, &cells.targets);
        s.push(',');
    }
    s.push_str("\"obstacles\":");
    push_cells(&mut s, world.obstacles());
    s.push_str(",\"modules\":");
    push_cells(&mut s, world.positions());
    s.push('}');
    s
}

/// Formats a reward as a JSON number.
pub fn json_number(x: f64) -> String {
    if x.is_finite() { format!("{x}") } else { "null".to_string() }
}

impl<W: io::Write> Observer for TraceWriter<W> {
    fn episode_start(&mut self, world: &World) {
        self.line = header_line(world);
        self.emit();
    }

    fn action(&mut self, _world: &World, e: &ActionEvent) {
        let o = &e.outcome;
        let _ = write!(
            self.line,
            "{{\"turn\":{},\"module\":{},\"obs\":{},\"action\":{},\"moved\":{},\"from\":[{},{}],\"to\":[{},{}],\"fall\":{}}}",
            e.turn,
            e.module.0,
            e.observation.0,
            e.action.index(),
            o.moved,
            o.from.x,
            o.from.y,
            o.to.x,
            o.to.y,
            o.fall
        );
        self.emit();
    }

    fn episode_end(&mut self, world: &World, outcome: &EpisodeOutcome<'_>) {
        let _ = write!(self.line, "{{\"end\":true,\"reward\":{},\"local_rewards\":[", json_number(outcome.reward));
        for (i, r) in outcome.local_rewards.iter().enumerate() {
            if i > 0 {
                self.line.push(',');
            }
            let _ = write!(self.line, "{r}");
        }
        self.line.push(']');
        if !world.config().task.is_locomotion() {
            let success = match outcome.success {
                Some(b) => {
                    if b {
                        "true"
                    } else {
                        "false"
                    }
                }
                None => "null",
            };
            let _ = write!(self.line, ",\"success\":{success}");
        }
        self.line.push('}');
        self.emit();
    }
}
