//! Sampling an episode at turn ends, for the animations.

use crate::trace::Trace;

/// A rendered animation and how it was sampled.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Animation<T> {
    /// The file's contents.
    pub data: T,
    /// How many frames it shows.
    pub frames: usize,
    /// How many turns one frame advances (1 unless the episode had to be
    /// sampled coarser to fit the size bound or the frame cap).
    pub turns_per_frame: u32,
}

/// The frames an animation shows: the start, the end of every `stride`-th
/// turn, and the last frame.
#[derive(Clone, Debug)]
pub(crate) struct Sampling {
    /// Frame indices (into the trace's frames), increasing.
    pub frames: Vec<usize>,
    /// For each, the number of whole turns done.
    pub turns_done: Vec<u32>,
}

impl Sampling {
    pub fn new(trace: &Trace, stride: u32) -> Sampling {
        let ends = trace.turn_ends();
        let stride = stride.max(1) as usize;
        let last = ends.len() - 1;
        let mut frames = Vec::with_capacity(last / stride + 2);
        let mut turns_done = Vec::with_capacity(last / stride + 2);
        for (t, &f) in ends.iter().enumerate() {
            if t % stride == 0 || t == last {
                frames.push(f);
                turns_done.push(t as u32);
            }
        }
        Sampling { frames, turns_done }
    }

    pub fn len(&self) -> usize {
        self.frames.len()
    }
}

/// The first stride that keeps the number of frames within `max_frames`.
pub(crate) fn first_stride(trace: &Trace, max_frames: usize) -> u32 {
    let turns = trace.turn_count().max(1);
    // `max_frames - 1` intervals between the start and the end.
    let intervals = max_frames.saturating_sub(1).max(1) as u32;
    turns.div_ceil(intervals).max(1)
}

/// Renders with stride 1, 2, 4, ... (starting from the frame cap's stride)
/// until the output fits `max_bytes`, or the stride covers the whole episode.
pub(crate) fn fit<T, E>(
    trace: &Trace,
    max_frames: usize,
    max_bytes: usize,
    mut render: impl FnMut(&Sampling) -> Result<T, E>,
    size: impl Fn(&T) -> usize,
) -> Result<Animation<T>, E> {
    let turns = trace.turn_count().max(1);
    let mut stride = first_stride(trace, max_frames);
    loop {
        let sampling = Sampling::new(trace, stride);
        let data = render(&sampling)?;
        if size(&data) <= max_bytes || stride >= turns {
            return Ok(Animation { data, frames: sampling.len(), turns_per_frame: stride });
        }
        stride = stride.saturating_mul(2).min(turns);
    }
}
