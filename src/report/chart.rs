//! Stacked chart panels as PNG for training logs and experiments: line series (with an optional
//! shaded band, e.g. mean ± std), point series (scatter plots, with an optional y = x diagonal),
//! on linear or logarithmic y axes.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::ReportError;
use super::loss_plot::{FONT, encode_png, font_ready, tick_label};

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
    /// Caption above the panel.
    pub caption: String,
    /// x axis label.
    pub x_label: String,
    /// y axis label.
    pub y_label: String,
    /// Logarithmic y axis (non-positive values are left out).
    pub log_y: bool,
    /// Draw the diagonal y = x (scatter plots comparing two losses; implies equal axes).
    pub diagonal: bool,
    /// The series.
    pub series: Vec<Series>,
}

// a plotters error as a report error.
fn draw_err(e: impl std::fmt::Display) -> ReportError {
    ReportError::Draw(e.to_string())
}

// (min, max) of the finite values, with a margin; (0, 1) when there are none.
fn span(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && (!log || *v > 0.0))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return if log { (0.1, 10.0) } else { (0.0, 1.0) };
    }
    if log {
        (lo / 1.5, hi * 1.5)
    } else {
        let pad = 0.05 * (hi - lo).max(1e-9 + lo.abs() * 1e-3);
        (lo - pad, hi + pad)
    }
}

// draw one panel into `area`.
fn draw_panel(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    panel: &Panel,
) -> Result<(), ReportError> {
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
    let (mut x0, mut x1) = span(xs(), panel.diagonal && panel.log_y);
    let (mut y0, mut y1) = span(ys(), panel.log_y);
    if panel.diagonal {
        x0 = x0.min(y0);
        y0 = x0;
        x1 = x1.max(y1);
        y1 = x1;
    }
    let mut builder = ChartBuilder::on(area);
    builder
        .caption(&panel.caption, (FONT, 18))
        .margin(14)
        .x_label_area_size(40)
        .y_label_area_size(72);
    macro_rules! body {
        ($chart:expr) => {{
            let mut chart = $chart;
            chart
                .configure_mesh()
                .x_desc(panel.x_label.as_str())
                .y_desc(panel.y_label.as_str())
                .light_line_style(RGBColor(238, 238, 238))
                .x_label_formatter(&|v| {
                    if panel.diagonal && panel.log_y {
                        log_axis_label(*v)
                    } else {
                        tick_label(*v)
                    }
                })
                .y_label_formatter(&|v| tick_label(*v))
                .label_style((FONT, 14))
                .draw()
                .map_err(draw_err)?;
            if panel.diagonal {
                chart
                    .draw_series(LineSeries::new([(x0, y0), (x1, y1)], BLACK.stroke_width(1)))
                    .map_err(draw_err)?;
            }
            let keep = |y: f64| y.is_finite() && (!panel.log_y || y > 0.0);
            for s in &panel.series {
                let color = RGBColor(s.color.0, s.color.1, s.color.2);
                if !s.band.is_empty() {
                    let mut poly: Vec<(f64, f64)> = s
                        .band
                        .iter()
                        .filter(|b| keep(b.1) && keep(b.2))
                        .map(|b| (b.0, b.2))
                        .collect();
                    poly.extend(
                        s.band
                            .iter()
                            .rev()
                            .filter(|b| keep(b.1) && keep(b.2))
                            .map(|b| (b.0, b.1)),
                    );
                    chart
                        .draw_series(std::iter::once(Polygon::new(
                            poly,
                            color.mix(0.18).filled(),
                        )))
                        .map_err(draw_err)?;
                }
                let pts: Vec<(f64, f64)> = s
                    .points
                    .iter()
                    .copied()
                    .filter(|p| p.0.is_finite() && keep(p.1))
                    .collect();
                let anno = match s.style {
                    SeriesStyle::Line => chart
                        .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                        .map_err(draw_err)?,
                    SeriesStyle::Points => chart
                        .draw_series(pts.into_iter().map(|p| Circle::new(p, 3, color.filled())))
                        .map_err(draw_err)?,
                };
                anno.label(s.label.clone()).legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], color.stroke_width(3))
                });
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font((FONT, 14))
                .draw()
                .map_err(draw_err)?;
        }};
    }
    if panel.log_y {
        if panel.diagonal {
            body!(
                builder
                    .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
                    .map_err(draw_err)?
            );
        } else {
            body!(
                builder
                    .build_cartesian_2d(x0..x1, (y0..y1).log_scale())
                    .map_err(draw_err)?
            );
        }
    } else {
        body!(
            builder
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(draw_err)?
        );
    }
    Ok(())
}

// A tick label of a horizontal log axis: only at 1, 2 and 5 times a power of ten, so the labels
// of a decade's upper ticks (7000, 8000, 9000, 10000) do not run into each other.
fn log_axis_label(v: f64) -> String {
    if v <= 0.0 || !v.is_finite() {
        return tick_label(v);
    }
    let lead = v / 10f64.powf(v.log10().floor());
    if [1.0, 2.0, 5.0, 10.0]
        .iter()
        .any(|d| (lead - d).abs() < 1e-6)
    {
        tick_label(v)
    } else {
        String::new()
    }
}

/// Renders `panels` stacked top to bottom under `title` as an RGB8 buffer of `size` pixels.
pub fn render_panels(
    title: &str,
    panels: &[Panel],
    size: (u32, u32),
) -> Result<Vec<u8>, ReportError> {
    font_ready()?;
    if panels.is_empty() {
        return Err(ReportError::Draw("a chart needs at least one panel".into()));
    }
    let (w, h) = size;
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let root = root
            .titled(title, (FONT, title_font_size(&root, title, w)?))
            .map_err(draw_err)?;
        let areas = root.split_evenly((panels.len(), 1));
        for (area, panel) in areas.iter().zip(panels) {
            draw_panel(area, panel)?;
        }
        root.present().map_err(draw_err)?;
    }
    Ok(buf)
}

// The title's font size: 22 px, smaller (down to 12) when a long title (a scenario, seed and
// model file name) would not fit the picture's width with a margin.
fn title_font_size<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    width: u32,
) -> Result<f64, ReportError> {
    let mut size = 22.0;
    while size > 12.0 {
        let (tw, _) = area
            .estimate_text_size(title, &(FONT, size).into_text_style(area))
            .map_err(draw_err)?;
        if tw + 24 <= width {
            break;
        }
        size -= 1.0;
    }
    Ok(size)
}

/// Renders `panels` (see [`render_panels`]) and writes them to `path` as a PNG, atomically.
pub fn write_panels(
    path: &Path,
    title: &str,
    panels: &[Panel],
    size: (u32, u32),
) -> Result<(), ReportError> {
    let png = encode_png(&render_panels(title, panels, size)?, size)?;
    crate::fs::write_atomic(path, &png).map_err(|source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_log_axis_is_labelled_at_one_two_and_five_only() {
        for v in [1000.0, 2000.0, 5000.0, 10000.0, 0.02] {
            assert_eq!(log_axis_label(v), tick_label(v), "{v}");
        }
        for v in [3000.0, 7000.0, 8000.0, 9000.0, 0.09] {
            assert!(log_axis_label(v).is_empty(), "{v}");
        }
    }

    #[test]
    fn a_long_title_shrinks_to_fit_the_picture() {
        // An experiment title naming the scenario, seed and model file: at 22 px it is wider than
        // an 820-pixel scatter and used to be cut at both edges.
        let title = "finger-reach scatter: 100 tasks of the test stream of seed 3 (test), model \
                     bundled:finger_reach.json";
        let panel = Panel {
            caption: "controls only".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            log_y: true,
            diagonal: true,
            series: vec![Series::points(
                "a",
                (200, 30, 30),
                vec![(1000.0, 2000.0), (3000.0, 2500.0)],
            )],
        };
        let (w, h) = (820u32, 780u32);
        let buf = render_panels(title, &[panel], (w, h)).unwrap();
        let white = |x: u32, y: u32| {
            let i = ((y * w + x) * 3) as usize;
            buf[i..i + 3] == [255, 255, 255]
        };
        // The title band: the leftmost and rightmost 6 columns stay white, and the title is drawn.
        let band = 0..28u32;
        assert!(
            band.clone()
                .all(|y| (0..6).all(|x| white(x, y) && white(w - 1 - x, y)))
        );
        assert!(band.clone().any(|y| (0..w).any(|x| !white(x, y))));
    }
}
