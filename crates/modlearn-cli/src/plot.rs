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
    /// On a log x axis, the x values to mark and label instead of the
    /// automatic ticks (only 1, 2 and 5 times a power of ten): the sizes a
    /// plot's points sit at. Empty: the automatic ticks. A linear axis
    /// ignores it.
    pub x_ticks: Vec<f64>,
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
    write_atomic(&stem.with_extension("svg"), render_svg(plot)?.as_bytes())?;
    let (w, h) = (800u32, 500u32);
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    register();
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        draw(plot, root)?;
    }
    write_atomic(&stem.with_extension("png"), &encode_png(&rgb, w, h)?)?;
    Ok(())
}

/// The plot as an SVG document.
fn render_svg(plot: &Plot<'_>) -> Result<String> {
    register();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (800, 500)).into_drawing_area();
        draw(plot, root)?;
    }
    Ok(svg)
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
    let (xl, xr) = if plot.log_x { (x0.max(f64::MIN_POSITIVE) / 1.15, x1 * 1.15) } else { (x0 - xpad, x1 + xpad) };
    let ticks: Vec<f64> =
        if plot.log_x { plot.x_ticks.iter().copied().filter(|x| (xl..=xr).contains(x)).collect() } else { Vec::new() };
    // Given ticks are all labelled; automatic ones on a log axis only at 1, 2, 5.
    let thin = plot.log_x && ticks.is_empty();
    let mut builder = ChartBuilder::on(&root);
    builder.caption(plot.title, ("sans-serif", 20)).margin(15).x_label_area_size(40).y_label_area_size(70);
    macro_rules! body {
        ($chart:expr) => {{
            let mut chart = $chart;
            let integer_x = plot.series.iter().flat_map(|s| s.points.iter()).all(|p| p.0.fract() == 0.0);
            chart
                .configure_mesh()
                .x_label_formatter(&|x: &f64| x_label(*x, integer_x, thin))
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
    match (plot.log_x, plot.log_y, ticks.is_empty()) {
        (false, false, _) => body!(builder.build_cartesian_2d(xl..xr, y0..y1).map_err(err)?),
        (false, true, _) => body!(builder.build_cartesian_2d(xl..xr, (y0..y1).log_scale()).map_err(err)?),
        (true, false, true) => body!(builder.build_cartesian_2d((xl..xr).log_scale(), y0..y1).map_err(err)?),
        (true, false, false) => {
            body!(builder.build_cartesian_2d((xl..xr).log_scale().with_key_points(ticks), y0..y1).map_err(err)?)
        }
        (true, true, true) => {
            body!(builder.build_cartesian_2d((xl..xr).log_scale(), (y0..y1).log_scale()).map_err(err)?)
        }
        (true, true, false) => body!(
            builder
                .build_cartesian_2d((xl..xr).log_scale().with_key_points(ticks), (y0..y1).log_scale())
                .map_err(err)?
        ),
    }
    root.present().map_err(err)?;
    Ok(())
}

/// An x tick's label. With `thin` (a log axis's automatic ticks) only 1, 2
/// and 5 times a power of ten are labelled (every decade's nine ticks would
/// overlap); labels never show the binary rounding of a tick (0.0020000001);
/// integers from 1,000 on have thousands separators.
fn x_label(x: f64, integer: bool, thin: bool) -> String {
    if thin && x > 0.0 {
        let mantissa = x / 10f64.powf(x.log10().floor());
        if ![1.0, 2.0, 5.0, 10.0].iter().any(|m| (mantissa - m).abs() < 1e-6 * m) {
            return String::new();
        }
    }
    if integer { thousands(x) } else { format!("{}", (x * 1e9).round() / 1e9) }
}

/// `x` rounded to an integer, with commas between thousands: `1,000`.
fn thousands(x: f64) -> String {
    let digits = format!("{:.0}", x.abs());
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i) % 3 == 0 {
            out.push(',');
        }
        out.push(c);
    }
    if x < 0.0 && digits != "0" { format!("-{out}") } else { out }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_axes_label_one_two_five() {
        assert_eq!(x_label(0.002, false, true), "0.002");
        assert_eq!(x_label(0.0020000000001, false, true), "0.002");
        assert_eq!(x_label(0.03, false, true), "");
        assert_eq!(x_label(50.0, true, true), "50");
        assert_eq!(x_label(7.0, true, true), "");
        assert_eq!(x_label(7.0, true, false), "7");
        assert_eq!(x_label(1000.0, true, false), "1,000");
        assert_eq!(x_label(-1234567.0, true, false), "-1,234,567");
    }

    /// The x axis's tick labels of a rendered plot: the SVG's centred texts
    /// just below the plot area.
    fn x_axis_labels(svg: &str) -> Vec<String> {
        svg.split("<text")
            .skip(1)
            .filter_map(|t| {
                let attr = |name: &str| t.split(&format!(" {name}=\"")).nth(1)?.split('"').next();
                let y: f64 = attr("y")?.parse().ok()?;
                let text = t.split('>').nth(1)?.split('<').next()?.trim().to_string();
                (attr("text-anchor") == Some("middle") && y > 440.0 && y < 470.0).then_some(text)
            })
            .collect()
    }

    /// The issue: Figure 4's log x axis was labelled only at 10, 20 (or 10,
    /// 100, 1000) while its points sit at 4, 9, 25, 50, 100, 1,000.
    #[test]
    fn a_log_axis_labels_the_sizes_it_is_given() {
        let sizes = [4.0, 9.0, 16.0, 20.0, 25.0, 50.0, 100.0, 1000.0];
        let plot = Plot {
            title: "t",
            x_label: "modules (log scale)",
            y_label: "reward",
            series: vec![Series {
                name: "a".into(),
                points: sizes.iter().map(|&n: &f64| (n, 50.0 - n.ln(), 1.0)).collect(),
            }],
            log_y: false,
            log_x: true,
            x_ticks: sizes.to_vec(),
            legend: SeriesLabelPosition::LowerRight,
        };
        let labels = x_axis_labels(&render_svg(&plot).unwrap());
        assert_eq!(labels, ["4", "9", "16", "20", "25", "50", "100", "1,000"], "{labels:?}");
        // Without ticks the automatic ones: 1, 2 and 5 times a power of ten.
        let labels = x_axis_labels(&render_svg(&Plot { x_ticks: Vec::new(), ..plot }).unwrap());
        assert!(
            labels.iter().all(|l| ["10", "20", "50", "100", "200", "500", "1,000"].contains(&l.as_str())),
            "{labels:?}"
        );
    }
}
