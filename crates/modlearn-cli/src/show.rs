//! `modlearn show`: an episode as an animated SVG, a GIF or an HTML viewer.

use crate::output::write_atomic;
use anyhow::Result;
use clap::Args;
use modlearn_run::WorldOptions;
use modlearn_run::{controller, rules_world_defaults};
use modlearn_show::{GifOptions, HtmlOptions, Labels, SvgOptions, Trace, render_gif, render_html, render_svg};
use modlearn_sim::rng_from_seed;
use std::path::PathBuf;

/// Flags of `modlearn show`.
#[derive(Args, Debug)]
pub struct ShowArgs {
    #[command(flatten)]
    pub world: WorldOptions,
    /// Show this trace file (SPEC section 11) instead of running an episode
    #[arg(long, value_name = "FILE")]
    pub trace: Option<PathBuf>,
    /// Controller of the episode: random, hand-fast, hand-shape, rules:FILE, policy:FILE, greedy:FILE [default: hand-fast]
    #[arg(long, conflicts_with = "trace")]
    pub controller: Option<String>,
    /// Seed of the episode
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Write an animated SVG (plays without script; for READMEs and docs)
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    /// Write an animated GIF
    #[arg(long, value_name = "FILE")]
    pub gif: Option<PathBuf>,
    /// Write a self-contained HTML viewer (play, step, scrub, observation panel; a task's cells, measure and success)
    #[arg(long, value_name = "FILE")]
    pub html: Option<PathBuf>,
    /// Module ids on the SVG: auto (when the robot is small), always, never
    #[arg(long, default_value = "auto")]
    pub labels: String,
    /// Milliseconds per frame (one frame per turn) in the SVG and GIF
    #[arg(long, default_value_t = 200)]
    pub frame_ms: u32,
    /// Also write the episode's trace here (when it was run, not read)
    #[arg(long, value_name = "FILE")]
    pub save_trace: Option<PathBuf>,
}

pub fn main(args: ShowArgs) -> Result<()> {
    anyhow::ensure!(
        args.svg.is_some() || args.gif.is_some() || args.html.is_some(),
        "say what to write: --svg FILE, --gif FILE and/or --html FILE"
    );
    let labels = match args.labels.as_str() {
        "auto" => Labels::Auto,
        "always" => Labels::Always,
        "never" => Labels::Never,
        other => anyhow::bail!("unknown --labels `{other}` (expected auto, always, never)"),
    };
    let (trace, title) = match &args.trace {
        Some(path) => {
            let text = modlearn_run::read_text(path, "trace")?;
            let trace = Trace::parse(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
            (trace, path.display().to_string())
        }
        None => {
            let name = args.controller.as_deref().unwrap_or("hand-fast");
            let mut world_args = args.world.clone();
            rules_world_defaults(name, &mut world_args)?;
            let resolved = world_args.resolve()?;
            let mut world = resolved.world()?;
            modlearn_run::check_trace(&world)?;
            let mut ctrl = controller(name, &world)?;
            let trace = Trace::record(&mut world, &mut ctrl, &mut rng_from_seed(args.seed));
            if let Some(path) = &args.save_trace {
                let mut tw = modlearn_sim::TraceWriter::new(Vec::new());
                let mut world = resolved.world()?;
                let mut ctrl = controller(name, &world)?;
                world.run_episode(&mut ctrl, &mut rng_from_seed(args.seed), &mut tw);
                write_atomic(path, &tw.finish()?)?;
            }
            let task = match resolved.config.task {
                modlearn_sim::TaskKind::Locomotion => String::new(),
                task => format!(", {task} task"),
            };
            let title = format!(
                "{} — {} modules, {} motion{task}, seed {}",
                name,
                world.len(),
                resolved.config.motion,
                args.seed
            );
            (trace, title)
        }
    };
    if let Some(success) = trace.end.as_ref().and_then(|e| e.success) {
        let how = if success {
            format!("succeeded in turn {}", trace.turn_count().saturating_sub(1))
        } else {
            "did not succeed".into()
        };
        eprintln!("the {} episode {how} ({} of {} turns)", trace.header.task, trace.turn_count(), trace.header.turns);
    }
    if let Some(path) = &args.svg {
        let svg = render_svg(&trace, &SvgOptions { labels, frame_ms: args.frame_ms, ..SvgOptions::default() });
        write_atomic(path, svg.data.as_bytes())?;
        eprintln!("wrote {} ({} frames, {} KB)", path.display(), svg.frames, svg.data.len() / 1024);
    }
    if let Some(path) = &args.gif {
        let gif = render_gif(&trace, &GifOptions { frame_ms: args.frame_ms, ..GifOptions::default() })?;
        write_atomic(path, &gif.data)?;
        eprintln!("wrote {} ({} frames, {} KB)", path.display(), gif.frames, gif.data.len() / 1024);
    }
    if let Some(path) = &args.html {
        let html = render_html(&trace, &HtmlOptions { title: Some(title) });
        write_atomic(path, html.as_bytes())?;
        eprintln!("wrote {} ({} KB)", path.display(), html.len() / 1024);
    }
    Ok(())
}
