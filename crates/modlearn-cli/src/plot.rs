//! Line plots with error bars, as PNG and SVG (plotters), written atomically.

use crate::output::write_atomic;
use anyhow::{Result, anyhow};
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

/// One line: points `(x, mean, std)`.
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64, f64)>,
}

/// What to draw.
pub struct Plot<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub series: Vec<Series>,
    /// Log scale on y.
    pub log_y: bool,
    /// Log scale on x (for robot sizes from a few to a thousand).
    pub log_x: bool,
    /// Where the legend goes.
    pub legend: SeriesLabelPosition,
}

const FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
// Ten distinct colours: the report's largest plot has nine series.
const COLORS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(90, 90, 90),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(188, 189, 34),
];

fn register() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Writes `stem.png` and `stem.svg`.
pub fn write(plot: &Plot<'_>, stem: &Path) -> Result<()> {
    register();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (800, 500)).into_drawing_area();
        draw(plot, root)?;
    }
    write_atomic(&stem.with_extension("svg"), svg.as_bytes())?;
    let (w, h) = (800u32, 500u32);
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        draw(plot, root)?;
    }
    write_atomic(&stem.with_extension("png"), &encode_png(&rgb, w, h)?)?;
    Ok(())
}

fn encode_png(rgb: &[u8], w: u32, h: u32) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header()?;
        writer.write_image_data(rgb)?;
    }
    Ok(out)
}

fn draw<DB: DrawingBackend>(plot: &Plot<'_>, root: DrawingArea<DB, plotters::coord::Shift>) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing {}: {e:?}", plot.title);
    root.fill(&WHITE).map_err(err)?;
    let pts = plot.series.iter().flat_map(|s| s.points.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for &(x, m, s) in pts {
        if !(x.is_finite() && m.is_finite()) {
            continue;
        }
        let s = if s.is_finite() { s } else { 0.0 };
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(m - s);
        y1 = y1.max(m + s);
    }
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    let xpad = ((x1 - x0) * 0.05).max(0.5);
    if plot.log_y {
        // On a log axis a lower error bar can reach zero; the axis starts a
        // factor below the smallest mean instead, and bars are clipped there.
        let smallest = plot
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|p| p.1.is_finite() && p.1 > 0.0)
            .map(|p| p.1)
            .fold(f64::INFINITY, f64::min);
        y0 = if smallest.is_finite() { (smallest / 4.0).max(1.0) } else { 1.0 };
        y1 = (y1.max(y0 * 2.0)) * 1.4;
    } else {
        // Non-negative data (rewards, fractions) start at zero; the pad is a
        // share of the range, so a fraction's axis ends near 1.
        let ypad = if y1 > y0 { (y1 - y0) * 0.08 } else { 0.5 };
        y0 = if y0 >= 0.0 { 0.0 } else { y0 - ypad };
        y1 += ypad;
    }
    let mut builder = ChartBuilder::on(&root);
    builder.caption(plot.title, ("sans-serif", 20)).margin(15).x_label_area_size(40).y_label_area_size(70);
    macro_rules! body {
        ($chart:expr) => {{
            let mut chart = $chart;
            let integer_x = plot.series.iter().flat_map(|s| s.points.iter()).all(|p| p.0.fract() == 0.0);
            chart
                .configure_mesh()
                .x_label_formatter(&|x: &f64| x_label(*x, integer_x, plot.log_x))
                .x_desc(plot.x_label)
                .y_desc(plot.y_label)
                .label_style(("sans-serif", 14))
                .draw()
                .map_err(err)?;
            for (i, s) in plot.series.iter().enumerate() {
                let color = COLORS[i % COLORS.len()];
                let pts: Vec<(f64, f64, f64)> =
                    s.points.iter().copied().filter(|p| p.0.is_finite() && p.1.is_finite()).collect();
                chart
                    .draw_series(LineSeries::new(pts.iter().map(|p| (p.0, p.1)), color.stroke_width(2)))
                    .map_err(err)?
                    .label(s.name.as_str())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
                // A dense curve (a learning curve, a profile) is a line; a few points get markers.
                let markers = if pts.len() <= 40 { &pts[..] } else { &pts[..0] };
                chart.draw_series(markers.iter().map(|p| Circle::new((p.0, p.1), 4, color.filled()))).map_err(err)?;
                chart
                    .draw_series(pts.iter().filter(|p| p.2.is_finite() && p.2 > 0.0).map(|p| {
                        let lo = if plot.log_y { (p.1 - p.2).max(y0) } else { p.1 - p.2 };
                        ErrorBar::new_vertical(p.0, lo, p.1, p.1 + p.2, color.stroke_width(1), 8)
                    }))
                    .map_err(err)?;
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 14))
                .position(plot.legend.clone())
                .draw()
                .map_err(err)?;
        }};
    }
    let (xl, xr) = if plot.log_x { (x0.max(f64::MIN_POSITIVE) / 1.15, x1 * 1.15) } else { (x0 - xpad, x1 + xpad) };
    match (plot.log_x, plot.log_y) {
        (false, false) => body!(builder.build_cartesian_2d(xl..xr, y0..y1).map_err(err)?),
        (false, true) => body!(builder.build_cartesian_2d(xl..xr, (y0..y1).log_scale()).map_err(err)?),
        (true, false) => body!(builder.build_cartesian_2d((xl..xr).log_scale(), y0..y1).map_err(err)?),
        (true, true) => body!(builder.build_cartesian_2d((xl..xr).log_scale(), (y0..y1).log_scale()).map_err(err)?),
    }
    root.present().map_err(err)?;
    Ok(())
}

/// An x tick's label. On a log axis only 1, 2 and 5 times a power of ten are
/// labelled (every decade's nine ticks would overlap); labels never show
/// the binary rounding of a tick (0.0020000001).
fn x_label(x: f64, integer: bool, log: bool) -> String {
    if log && x > 0.0 {
        let mantissa = x / 10f64.powf(x.log10().floor());
        if ![1.0, 2.0, 5.0, 10.0].iter().any(|m| (mantissa - m).abs() < 1e-6 * m) {
            return String::new();
        }
    }
    if integer { format!("{x:.0}") } else { format!("{}", (x * 1e9).round() / 1e9) }
}

#[cfg(test)]
mod tests {
    use super::x_label;

    #[test]
    fn log_axes_label_one_two_five() {
        assert_eq!(x_label(0.002, false, true), "0.002");
        assert_eq!(x_label(0.0020000000001, false, true), "0.002");
        assert_eq!(x_label(0.03, false, true), "");
        assert_eq!(x_label(50.0, true, true), "50");
        assert_eq!(x_label(7.0, true, true), "");
        assert_eq!(x_label(7.0, true, false), "7");
    }
}
