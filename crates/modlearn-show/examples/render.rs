//! Renders a trace file, or a random episode, into `OUT.svg`, `OUT.gif` and
//! `OUT.html` (until the `modlearn show` command exists):
//!
//! ```text
//! cargo run -p modlearn-show --example render -- OUT [TRACE.jsonl]
//! cargo run -p modlearn-show --example render -- OUT --random MODULES TURNS SEED
//! ```

use modlearn_show::{GifOptions, HtmlOptions, SvgOptions, Trace, render_gif, render_html, render_svg};
use modlearn_sim::{Pos, RandomController, World, WorldConfig, default_shape, rng_from_seed};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(out) = args.first() else {
        return Err("usage: render OUT [TRACE.jsonl | --random MODULES TURNS SEED]".into());
    };
    let trace = match args.get(1).map(String::as_str) {
        Some("--random") => {
            let arg = |i: usize, d: u64| args.get(i).and_then(|s| s.parse().ok()).unwrap_or(d);
            let config = WorldConfig { turns: arg(3, 50) as u32, ..WorldConfig::default() };
            let mut world = World::new(config, &[], &default_shape(arg(2, 9) as usize, Pos::new(0, 0)))?;
            Trace::record(&mut world, &mut RandomController, &mut rng_from_seed(arg(4, 1)))
        }
        Some(path) => Trace::parse(&std::fs::read_to_string(path)?)?,
        None => return Err("give a trace file or --random".into()),
    };
    let svg = render_svg(&trace, &SvgOptions::default());
    std::fs::write(format!("{out}.svg"), &svg.data)?;
    let gif = render_gif(&trace, &GifOptions::default())?;
    std::fs::write(format!("{out}.gif"), &gif.data)?;
    let html = render_html(&trace, &HtmlOptions::default());
    std::fs::write(format!("{out}.html"), &html)?;
    println!(
        "{out}.svg: {} bytes, {} frames ({} turns each); {out}.gif: {} bytes, {} frames; {out}.html: {} bytes",
        svg.data.len(),
        svg.frames,
        svg.turns_per_frame,
        gif.data.len(),
        gif.frames,
        html.len()
    );
    Ok(())
}
