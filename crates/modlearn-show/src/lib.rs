//! Pictures of modlearn episodes: an animated SVG, a GIF and a self-contained
//! HTML viewer, all rendered from an episode trace (SPEC section 11).
//!
//! The main types are [`Trace`] (a parsed, checked trace), its frame model
//! ([`Trace::frames`], [`Replay`]: the robot after each action) and the three
//! renderers [`render_svg`], [`render_gif`] and [`render_html`]. This crate
//! does no file I/O: it reads trace text and returns strings and bytes, and
//! its caller (the `modlearn show` command) writes them.
//!
//! Traces of a task (SPEC v3 section 13) carry its cells, and the pictures
//! draw them: the goal of `reach`, the target cells of `shape`, the task's
//! measure ([`Trace::task_measure`], [`Measure`]) and the success. A plain
//! locomotion trace is drawn byte for byte as before tasks existed.
//!
//! ```
//! use modlearn_show::{render_gif, render_html, render_svg, GifOptions, HtmlOptions, SvgOptions, Trace};
//! use modlearn_sim::{default_shape, rng_from_seed, Pos, RandomController, World, WorldConfig};
//!
//! let config = WorldConfig { turns: 5, ..WorldConfig::default() };
//! let mut world = World::new(config, &[], &default_shape(9, Pos::new(0, 0)))?;
//! let trace = Trace::record(&mut world, &mut RandomController, &mut rng_from_seed(1));
//! assert_eq!(trace.frame_count(), 1 + 5 * 9);
//!
//! let svg = render_svg(&trace, &SvgOptions::default());
//! assert!(svg.data.starts_with("<svg"));
//! let gif = render_gif(&trace, &GifOptions::default())?;
//! assert_eq!(&gif.data[..6], b"GIF89a");
//! let html = render_html(&trace, &HtmlOptions::default());
//! assert!(html.contains("modlearnViewer"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Size bounds
//!
//! The SVG and the GIF show one frame per turn and sample coarser (every 2,
//! 4, 8, ... turns) until the file fits [`SvgOptions::max_bytes`] /
//! [`GifOptions::max_bytes`] (4 MiB by default) and at most `max_frames`
//! frames. The coarsest sampling, start and end only, costs about 200 bytes a
//! module in SVG, so the bound holds for any episode of up to 20,000 modules
//! (tested: 10,000 modules × 50 turns with every module moving every turn,
//! and 1,000 turns). The HTML viewer must hold every action, so it grows
//! linearly: at most 48 KiB + 16 bytes per action + 16 bytes per module or
//! obstacle (see `docs/viewer.md`).
#![warn(missing_docs)]

mod frame;
mod gif_out;
mod html;
mod measure;
mod parse;
mod raster;
mod sample;
mod svg;
mod trace;

pub use frame::{Extent, Frame, Frames, Replay};
pub use gif_out::{GifError, GifOptions, MAX_GIF_PIXELS, render_gif};
pub use html::{HtmlOptions, render_html};
pub use measure::{Measure, TaskMeasure};
pub use sample::Animation;
pub use svg::{Labels, SvgOptions, render_svg};
pub use trace::{End, Header, Step, Trace, TraceError, TraceProblem};

#[cfg(test)]
mod task_tests;
#[cfg(test)]
mod tests;
