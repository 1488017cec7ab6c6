//! Stacked chart panels for training logs and experiments: line series (with an optional
//! shaded band, e.g. mean ± std), point series (scatter plots, with an optional y = x diagonal),
//! on linear or logarithmic y axes; drawn as PNG and SVG at a size for a two-column paper
//! (docs/figures.md): sizes are logical pixels of 1/96 in, the PNG has `SCALE` pixels per
//! logical pixel, the text is 8-9 pt, every axis has labelled ticks and the legend sits under the
//! plot, off the data.

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use super::ReportError;
use super::axis::Axis;
use super::figure::{Formats, render_rgb, render_svg, write_figure};
use super::layout::{Area, draw_err, draw_heading, draw_legend, legend_height, text_width};
use super::loss_plot::FONT;

/// PNG pixels per logical pixel (1/96 in) of a chart: 288 dpi.
const SCALE: u32 = 3;

// the title's font size in logical pixels: plotters' size is 1.24 times the em, so 9 pt (12 px).
const TITLE_PX: f64 = 12.0 * 1.24;
// every other text's font size in logical pixels: 8.25 pt (11 px).
const TEXT_PX: f64 = 11.0 * 1.24;

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SeriesStyle {
    /// A polyline through the points.
    Line,
    /// One dot per point.
    Points,
}

/// One named series of `(x, y)` points.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// RGB colour.
    pub color: (u8, u8, u8),
    /// The points.
    pub points: Vec<(f64, f64)>,
    /// A shaded band `(x, lo, hi)` drawn under the series (empty: none).
    pub band: Vec<(f64, f64, f64)>,
    /// Line or points.
    pub style: SeriesStyle,
}

impl Series {
    /// A line series.
    pub fn line(label: impl Into<String>, color: (u8, u8, u8), points: Vec<(f64, f64)>) -> Self {
        Series {
            label: label.into(),
            color,
            points,
            band: Vec::new(),
            style: SeriesStyle::Line,
        }
    }

    /// A point (scatter) series.
    pub fn points(label: impl Into<String>, color: (u8, u8, u8), points: Vec<(f64, f64)>) -> Self {
        Series {
            style: SeriesStyle::Points,
            ..Series::line(label, color, points)
        }
    }
}

/// One chart panel.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    /// Caption above the panel (wrapped to its width).
    pub caption: String,
    /// x axis label.
    pub x_label: String,
    /// y axis label.
    pub y_label: String,
    /// Logarithmic y axis (non-positive values are left out).
    pub log_y: bool,
    /// Draw the diagonal y = x (scatter plots comparing two losses; implies equal axes).
    pub diagonal: bool,
    /// The x values count things (tasks, episodes): ticks at whole numbers only.
    pub x_integer: bool,
    /// The series.
    pub series: Vec<Series>,
}

// (min, max) of the finite values (positive ones only when `log`); None when there are none.
fn extent(values: impl Iterator<Item = f64>, log: bool) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && (!log || *v > 0.0))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    lo.is_finite().then_some((lo, hi))
}

// a y (or diagonal) axis over an extent, with a margin.
fn value_axis(e: Option<(f64, f64)>, log: bool, max: usize) -> Axis {
    match (e, log) {
        (Some((lo, hi)), true) => Axis::log(lo / 1.2, hi * 1.2, max),
        (Some((lo, hi)), false) => {
            let pad = 0.05 * (hi - lo);
            Axis::linear(lo - pad, hi + pad, max, false)
        }
        (None, true) => Axis::log(0.1, 10.0, max),
        (None, false) => Axis::linear(0.0, 1.0, max, false),
    }
}

// the x and y axes of a panel whose plot is about `w` × `h` pixels at scale `s`.
fn panel_axes(panel: &Panel, (w, h): (u32, u32), s: f64) -> (Axis, Axis) {
    let xs = || {
        panel
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.0))
    };
    let ys = || {
        panel.series.iter().flat_map(|s| {
            s.points
                .iter()
                .map(|p| p.1)
                .chain(s.band.iter().flat_map(|b| [b.1, b.2]))
        })
    };
    let x_max = ((w as f64 / (TEXT_PX * s * 4.5)) as usize).clamp(2, 10);
    let y_max = ((h as f64 / (TEXT_PX * s * 2.5)) as usize).clamp(2, 10);
    if panel.diagonal {
        let both = extent(xs().chain(ys()), panel.log_y);
        let axis = value_axis(both, panel.log_y, x_max.min(y_max));
        return (axis.clone(), axis);
    }
    // a margin of 3% each side, so that no dot is cut in half by the frame.
    let x = match extent(xs(), false) {
        Some((lo, hi)) => {
            let pad = 0.03 * (hi - lo);
            Axis::linear(lo - pad, hi + pad, x_max, panel.x_integer)
        }
        None => Axis::linear(0.0, 1.0, x_max, panel.x_integer),
    };
    (x, value_axis(extent(ys(), panel.log_y), panel.log_y, y_max))
}

// the band of a series as a polygon (upper edge forward, lower edge back), finite points only.
fn band_polygon(s: &Series, keep: impl Fn(f64) -> bool) -> Vec<(f64, f64)> {
    let ok = |b: &&(f64, f64, f64)| keep(b.1) && keep(b.2);
    let mut poly: Vec<(f64, f64)> = s.band.iter().filter(ok).map(|b| (b.0, b.2)).collect();
    poly.extend(s.band.iter().rev().filter(ok).map(|b| (b.0, b.1)));
    poly
}

// draw one panel into `area` at scale `s`: its caption, the plot, the legend under it.
fn draw_panel<DB: DrawingBackend>(
    area: &Area<DB>,
    panel: &Panel,
    s: f64,
) -> Result<(), ReportError> {
    let px = |v: f64| (v * s).round() as u32;
    let text = TEXT_PX * s;
    let area = draw_heading(area, &panel.caption, text, px(4.0))?;
    let (w, h) = area.dim_in_pixel();
    let legend_h = legend_height(&area, &panel.series, text, w)?;
    let (plot_area, legend_area) = area.split_vertically(h.saturating_sub(legend_h));
    let (x_axis, y_axis) = panel_axes(panel, plot_area.dim_in_pixel(), s);
    let mut widest = 0;
    for t in y_axis.ticks() {
        widest = widest.max(text_width(&plot_area, &y_axis.label(*t), text)?);
    }
    let stroke = px(1.0).max(1);
    let mut chart = ChartBuilder::on(&plot_area)
        .margin_top(px(4.0))
        .margin_right(px(10.0))
        .margin_left(px(2.0))
        .x_label_area_size(px(TEXT_PX * 2.5))
        .y_label_area_size(widest + px(TEXT_PX * 1.7))
        .build_cartesian_2d(x_axis.clone(), y_axis.clone())
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .bold_line_style(RGBColor(215, 215, 215).stroke_width(stroke))
        .light_line_style(RGBColor(242, 242, 242).stroke_width(stroke))
        .axis_style(BLACK.stroke_width(stroke))
        .set_all_tick_mark_size(px(3.0))
        .x_label_formatter(&|v| x_axis.label(*v))
        .y_label_formatter(&|v| y_axis.label(*v))
        .label_style((FONT, text))
        .axis_desc_style((FONT, text))
        .draw()
        .map_err(draw_err)?;
    let keep = |y: f64| y.is_finite() && (!panel.log_y || y > 0.0);
    if panel.diagonal {
        let (lo, hi) = x_axis.bounds();
        chart
            .draw_series(LineSeries::new(
                [(lo, lo), (hi, hi)],
                BLACK.stroke_width(stroke),
            ))
            .map_err(draw_err)?;
    }
    for series in &panel.series {
        let color = RGBColor(series.color.0, series.color.1, series.color.2);
        if !series.band.is_empty() {
            let poly = band_polygon(series, keep);
            chart
                .draw_series(std::iter::once(Polygon::new(
                    poly,
                    color.mix(0.18).filled(),
                )))
                .map_err(draw_err)?;
        }
        let pts = series
            .points
            .iter()
            .copied()
            .filter(|p| p.0.is_finite() && keep(p.1));
        match series.style {
            SeriesStyle::Line => chart
                .draw_series(LineSeries::new(pts, color.stroke_width(px(1.5))))
                .map_err(draw_err)?,
            SeriesStyle::Points => chart
                .draw_series(pts.map(|p| Circle::new(p, px(2.2), color.filled())))
                .map_err(draw_err)?,
        };
    }
    draw_legend(&legend_area, &panel.series, text, stroke)
}

// draw `panels` under `title` on `root` at scale `s`, panel k taking `shares[k]` of the height
// over the sum of the shares (evenly when `shares` is empty).
fn draw_panels<DB: DrawingBackend>(
    root: &Area<DB>,
    title: &str,
    panels: &[Panel],
    shares: &[f64],
    s: f64,
) -> Result<(), ReportError> {
    if panels.is_empty() {
        return Err(ReportError::Draw("a chart needs at least one panel".into()));
    }
    let rest = draw_heading(root, title, TITLE_PX * s, (4.0 * s) as u32)?;
    let rest = rest.margin(0, (4.0 * s) as u32, (4.0 * s) as u32, (4.0 * s) as u32);
    let areas = if shares.len() == panels.len() && shares.iter().all(|w| *w > 0.0) {
        let (total, h) = (shares.iter().sum::<f64>(), rest.dim_in_pixel().1 as f64);
        let mut at = 0.0;
        let breaks: Vec<i32> = shares[..shares.len() - 1]
            .iter()
            .map(|w| {
                at += w / total;
                (at * h).round() as i32
            })
            .collect();
        rest.split_by_breakpoints(Vec::<i32>::new(), breaks)
    } else {
        rest.split_evenly((panels.len(), 1))
    };
    for (area, panel) in areas.iter().zip(panels) {
        draw_panel(area, panel, s)?;
    }
    Ok(())
}

// the PNG's pixel size of a chart of `size` logical pixels.
fn png_size(size: (u32, u32)) -> (u32, u32) {
    (size.0 * SCALE, size.1 * SCALE)
}

/// Renders `panels` stacked top to bottom under `title` as an RGB8 buffer of `size` logical
/// pixels times `SCALE` (a chart 326 logical pixels wide is 3.4 in, a column of a two-column
/// paper).
fn render_panels(title: &str, panels: &[Panel], size: (u32, u32)) -> Result<Vec<u8>, ReportError> {
    render_panels_shared(title, panels, &[], size)
}

// [`render_panels`] with the panels' shares of the height (see `draw_panels`).
fn render_panels_shared(
    title: &str,
    panels: &[Panel],
    shares: &[f64],
    size: (u32, u32),
) -> Result<Vec<u8>, ReportError> {
    render_rgb(png_size(size), |root| {
        draw_panels(root, title, panels, shares, SCALE as f64)
    })
}

/// Renders `panels` (see [`render_panels`]) as SVG text `size.0 / 96` inches wide, its text as
/// text (font family sans-serif).
fn render_panels_svg(
    title: &str,
    panels: &[Panel],
    size: (u32, u32),
) -> Result<String, ReportError> {
    render_panels_svg_shared(title, panels, &[], size)
}

// [`render_panels_svg`] with the panels' shares of the height (see `draw_panels`).
fn render_panels_svg_shared(
    title: &str,
    panels: &[Panel],
    shares: &[f64],
    size: (u32, u32),
) -> Result<String, ReportError> {
    render_svg(png_size(size), size.0 as f64 / 96.0, |root| {
        draw_panels(root, title, panels, shares, SCALE as f64)
    })
}

/// Renders `panels` (laid out as `render_panels` draws them) and writes them as `png` and/or the
/// SVG beside it (`formats`), atomically; returns the files written.
pub fn write_panels(
    png: &Path,
    formats: Formats,
    title: &str,
    panels: &[Panel],
    size: (u32, u32),
) -> Result<Vec<PathBuf>, ReportError> {
    write_figure(
        png,
        formats,
        png_size(size),
        || render_panels(title, panels, size),
        || render_panels_svg(title, panels, size),
    )
}

/// [`write_panels`] with panel k taking `shares[k]` of the height over the sum of the shares
/// (e.g. a small second panel under a large first one); evenly when `shares` is not one positive
/// value per panel.
pub fn write_panels_shared(
    png: &Path,
    formats: Formats,
    title: &str,
    (panels, shares): (&[Panel], &[f64]),
    size: (u32, u32),
) -> Result<Vec<PathBuf>, ReportError> {
    write_figure(
        png,
        formats,
        png_size(size),
        || render_panels_shared(title, panels, shares, size),
        || render_panels_svg_shared(title, panels, shares, size),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_title_wraps_inside_the_picture() {
        // An experiment title naming the scenario, seed and model file is wider than a column.
        let title = "finger-reach scatter: 100 tasks of the test stream of seed 3 (test), model \
                     bundled:finger_reach.json";
        let panel = Panel {
            caption: "controls only".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            log_y: true,
            diagonal: true,
            x_integer: false,
            series: vec![Series::points(
                "a",
                (200, 30, 30),
                vec![(1000.0, 2000.0), (3000.0, 2500.0)],
            )],
        };
        let size = (326u32, 340u32);
        let buf = render_panels(title, &[panel], size).unwrap();
        let (w, _) = png_size(size);
        let white = |x: u32, y: u32| {
            let i = ((y * w + x) * 3) as usize;
            buf[i..i + 3] == [255, 255, 255]
        };
        // Two lines of title: the outer 6 columns stay white, and both lines are drawn.
        let line = (TITLE_PX * 1.25 * SCALE as f64) as u32;
        let band = 0..2 * line + 12;
        assert!(
            band.clone()
                .all(|y| (0..6).all(|x| white(x, y) && white(w - 1 - x, y)))
        );
        let inked =
            |rows: std::ops::Range<u32>| rows.into_iter().any(|y| (0..w).any(|x| !white(x, y)));
        assert!(inked(12..line + 12) && inked(line + 12..2 * line + 12));
    }
}
