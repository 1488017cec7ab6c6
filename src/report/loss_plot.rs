//! The report plot of a co-design run as PNG and SVG: the loss of every episode, the best loss
//! so far and each weighted loss term on a log axis, and under it the morphology P of every
//! episode. It is a double-column figure: its SVG is 7 in wide (text about 8 pt, docs/figures.md).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::prelude::*;

use super::axis::Axis;
use super::figure::{Formats, render_rgb, render_svg, write_figure};
use super::layout::{Area, draw_err};
use super::{EpisodeLog, EpisodeRow, ReportError};
use crate::morph::{NUM_PARAMS, param_label};

/// Width and height of the report plot in pixels.
pub const PLOT_SIZE: (u32, u32) = (960, 860);

// the width its SVG declares: a double-column figure.
const PLOT_WIDTH_IN: f64 = 7.0;

// height of the loss panel (the morphology panel takes the rest, under the title).
const LOSS_PANEL_HEIGHT: u32 = 500;

// the font family every label uses, registered once from egui's embedded Ubuntu Light.
pub(super) const FONT: &str = "sans-serif";

// register the embedded font with plotters (once per process).
pub(super) fn font_ready() -> Result<(), ReportError> {
    static READY: OnceLock<bool> = OnceLock::new();
    let ok = *READY.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, epaint_default_fonts::UBUNTU_LIGHT)
            .is_ok()
    });
    ok.then_some(())
        .ok_or_else(|| ReportError::Draw("the embedded font could not be loaded".into()))
}

// a tick label: plain for ordinary magnitudes, scientific for very large or small ones.
pub(super) fn tick_label(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-2..1e5).contains(&a) {
        format!("{v:.0e}")
    } else if a >= 100.0 || v.fract() == 0.0 {
        format!("{v:.0}")
    } else {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

// the colours of a start the run did not keep (its loss, its best so far, its P).
const DIMMED: RGBColor = RGBColor(215, 215, 215);
const DIMMED_BEST: RGBColor = RGBColor(170, 170, 170);

// one plotted curve: a label, a colour, a stroke width and its (episode, value) points.
struct Curve {
    label: String,
    color: RGBColor,
    width: u32,
    points: Vec<(f64, f64)>,
}

// the curves of a log: loss, best so far, weight × term for each term (of the kept start; the
// loss and best so far of another start first, dimmed).
fn curves(log: &EpisodeLog) -> Vec<Curve> {
    let curve =
        |label: String, color, width, kept: bool, value: &dyn Fn(&EpisodeRow) -> f64| Curve {
            label,
            color,
            width,
            points: log
                .rows
                .iter()
                .filter(|r| log.is_kept(r) == kept)
                .map(|r| (r.episode as f64, value(r)))
                .collect(),
        };
    let mut out = Vec::new();
    if let Some(other) = log.rows.iter().find(|r| !log.is_kept(r)) {
        let name = other.start.unwrap_or_default();
        out.extend([
            curve(format!("{name} start (not kept)"), DIMMED, 1, false, &|r| {
                r.loss
            }),
            curve(
                format!("{name}: best so far"),
                DIMMED_BEST,
                2,
                false,
                &|r| r.best_loss,
            ),
        ]);
    }
    out.extend([
        curve("loss".into(), RGBColor(150, 180, 230), 1, true, &|r| r.loss),
        curve("best so far".into(), RGBColor(20, 50, 160), 3, true, &|r| {
            r.best_loss
        }),
    ]);
    let palette = [
        RGBColor(220, 110, 20),
        RGBColor(30, 150, 60),
        RGBColor(190, 40, 60),
        RGBColor(130, 70, 170),
    ];
    for (k, term) in log.scenario.loss_terms().iter().enumerate() {
        let label = format!("{} × {}", tick_label(term.weight), term.name);
        let color = palette[k % palette.len()];
        out.push(curve(label, color, 2, true, &|r| term.weight * r.terms[k]));
    }
    out
}

// the grid, axes and tick labels of a panel (episode across, `y_desc` up).
fn draw_mesh<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<Axis, Axis>>,
    (x, y): (&Axis, &Axis),
    y_desc: &str,
) -> Result<(), ReportError> {
    chart
        .configure_mesh()
        .x_desc("episode")
        .y_desc(y_desc)
        .light_line_style(RGBColor(238, 238, 238))
        .x_label_formatter(&|v| x.label(*v))
        .y_label_formatter(&|v| y.label(*v))
        .label_style((FONT, TEXT))
        .axis_desc_style((FONT, TEXT))
        .draw()
        .map_err(draw_err)
}

// the font size of every label but the title: 19 px of 960 is 8 pt in the 7 in SVG.
const TEXT: u32 = 19;

// a legend beside a panel's chart, in `area`: a swatch and a label per entry, top down.
fn draw_side_legend<DB: DrawingBackend>(
    area: &Area<DB>,
    entries: impl Iterator<Item = (String, RGBColor)>,
) -> Result<(), ReportError> {
    for (k, (label, color)) in entries.enumerate() {
        let y = 26 + 26 * k as i32;
        area.draw(&PathElement::new([(4, y), (26, y)], color.stroke_width(3)))
            .map_err(draw_err)?;
        area.draw(&Text::new(label, (32, y - 10), (FONT, TEXT)))
            .map_err(draw_err)?;
    }
    Ok(())
}

// a panel split into its chart (left) and the legend beside it (right), the same for both
// panels so that their episode axes line up.
fn chart_and_legend<DB: DrawingBackend>(area: &Area<DB>) -> (Area<DB>, Area<DB>) {
    area.split_horizontally(area.dim_in_pixel().0 * 3 / 4)
}

// the loss panel: every curve against the episode, on a log axis over the positive values (or a
// linear one when none is positive).
fn draw_loss_panel<DB: DrawingBackend>(
    area: &Area<DB>,
    curves: &[Curve],
    x_max: f64,
) -> Result<(), ReportError> {
    let values = || curves.iter().flat_map(|c| c.points.iter().map(|p| p.1));
    let positive = values().filter(|v| *v > 0.0);
    let lo = positive.clone().fold(f64::INFINITY, f64::min);
    let hi = positive.fold(0.0, f64::max);
    let (chart_area, legend_area) = chart_and_legend(area);
    let mut builder = ChartBuilder::on(&chart_area);
    builder
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(84);
    let style = |c: &Curve| c.color.stroke_width(c.width);
    let x = Axis::linear(0.0, x_max, 8, true);
    if lo.is_finite() {
        let y = Axis::log(lo / 1.5, hi * 1.5, 8);
        let mut chart = builder
            .build_cartesian_2d(x.clone(), y.clone())
            .map_err(draw_err)?;
        draw_mesh(&mut chart, (&x, &y), "loss (log scale)")?;
        for c in curves {
            let pts = c.points.iter().copied().filter(|p| p.1 > 0.0);
            chart
                .draw_series(LineSeries::new(pts, style(c)))
                .map_err(draw_err)?;
        }
    } else {
        let lo = values().fold(f64::INFINITY, f64::min);
        let hi = values().fold(f64::NEG_INFINITY, f64::max).max(lo + 1.0);
        let y = Axis::linear(lo, hi, 8, false);
        let mut chart = builder
            .build_cartesian_2d(x.clone(), y.clone())
            .map_err(draw_err)?;
        draw_mesh(&mut chart, (&x, &y), "loss")?;
        for c in curves {
            chart
                .draw_series(LineSeries::new(c.points.iter().copied(), style(c)))
                .map_err(draw_err)?;
        }
    }
    draw_side_legend(
        &legend_area,
        curves.iter().map(|c| (c.label.clone(), c.color)),
    )
}

/// Colours of the nine morphology parameters in the plot's lower panel, in parameter order.
pub const PARAM_COLORS: [(u8, u8, u8); NUM_PARAMS] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (23, 190, 207),
];

// the morphology panel: the nine parameters P against the episode, a legend beside the chart.
fn draw_morph_panel<DB: DrawingBackend>(
    area: &Area<DB>,
    log: &EpisodeLog,
    x_max: f64,
) -> Result<(), ReportError> {
    let (chart_area, legend_area) = chart_and_legend(area);
    let ps = || log.rows.iter().flat_map(|r| r.morph.iter().copied());
    let lo = ps().fold(f64::INFINITY, f64::min);
    let hi = ps().fold(f64::NEG_INFINITY, f64::max);
    let pad = 0.1 * (hi - lo).max(0.5);
    let (x, y) = (
        Axis::linear(0.0, x_max, 8, true),
        Axis::linear(lo - pad, hi + pad, 8, false),
    );
    let mut chart = ChartBuilder::on(&chart_area)
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(84)
        .build_cartesian_2d(x.clone(), y.clone())
        .map_err(draw_err)?;
    draw_mesh(&mut chart, (&x, &y), "morphology P")?;
    // a start the run did not keep first, its colours faded; then the kept start.
    for kept in [false, true] {
        for (k, &(r, g, b)) in PARAM_COLORS.iter().enumerate() {
            let pts = log
                .rows
                .iter()
                .filter(|row| log.is_kept(row) == kept)
                .map(|row| (row.episode as f64, row.morph[k]));
            let color = RGBColor(r, g, b);
            let style = if kept {
                color.stroke_width(2)
            } else {
                color.mix(0.25).stroke_width(1)
            };
            chart
                .draw_series(LineSeries::new(pts, style))
                .map_err(draw_err)?;
        }
    }
    draw_side_legend(
        &legend_area,
        PARAM_COLORS
            .iter()
            .enumerate()
            .map(|(k, &(r, g, b))| (param_label(k), RGBColor(r, g, b))),
    )
}

// the curves of `log`, after checking that every plotted value is finite.
fn checked_curves(log: &EpisodeLog) -> Result<Vec<Curve>, ReportError> {
    log.check()?;
    let curves = curves(log);
    let values = curves.iter().flat_map(|c| c.points.iter().map(|p| p.1));
    let morph = log.rows.iter().flat_map(|r| r.morph.iter().copied());
    if let Some(bad) = values.chain(morph).find(|v| !v.is_finite()) {
        return Err(ReportError::Draw(format!("a plotted value is {bad}")));
    }
    Ok(curves)
}

// draw the report plot of `log` (its curves `curves`) under `title` on `root`.
fn draw_loss_plot<DB: DrawingBackend>(
    root: &Area<DB>,
    title: &str,
    log: &EpisodeLog,
    curves: &[Curve],
) -> Result<(), ReportError> {
    let x_max = log.rows.last().map_or(1.0, |r| r.episode.max(1) as f64);
    let root = root.titled(title, (FONT, 24)).map_err(draw_err)?;
    let (upper, lower) = root.split_vertically(LOSS_PANEL_HEIGHT);
    draw_loss_panel(&upper, curves, x_max)?;
    draw_morph_panel(&lower, log, x_max)
}

/// Renders the report plot of `log` under `title` as an RGB8 buffer of [`PLOT_SIZE`]: above, the
/// loss of every episode, the best loss so far and each weighted term on a logarithmic axis
/// (non-positive points are left out; linear when no value is positive); below, the nine
/// morphology parameters P of every episode (colours [`PARAM_COLORS`]).
pub fn render_loss_plot(title: &str, log: &EpisodeLog) -> Result<Vec<u8>, ReportError> {
    let curves = checked_curves(log)?;
    render_rgb(PLOT_SIZE, |root| draw_loss_plot(root, title, log, &curves))
}

/// Renders the report plot of `log` (see [`render_loss_plot`]) as SVG text, 7 in wide.
pub fn render_loss_plot_svg(title: &str, log: &EpisodeLog) -> Result<String, ReportError> {
    let curves = checked_curves(log)?;
    render_svg(PLOT_SIZE, PLOT_WIDTH_IN, |root| {
        draw_loss_plot(root, title, log, &curves)
    })
}

// encode an RGB8 buffer of `size` pixels as PNG bytes.
pub(super) fn encode_png(rgb: &[u8], size: (u32, u32)) -> Result<Vec<u8>, ReportError> {
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, size.0, size.1);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder
        .write_header()
        .and_then(|mut w| w.write_image_data(rgb))
        .map_err(|e| ReportError::Draw(format!("PNG encoding: {e}")))?;
    Ok(bytes)
}

/// Renders the loss plot of `log` (see [`render_loss_plot`]) and writes it as `png` and/or the
/// SVG beside it (`formats`), atomically; returns the files written.
pub fn write_loss_plot(
    png: &Path,
    formats: Formats,
    title: &str,
    log: &EpisodeLog,
) -> Result<Vec<PathBuf>, ReportError> {
    write_figure(
        png,
        formats,
        PLOT_SIZE,
        || render_loss_plot(title, log),
        || render_loss_plot_svg(title, log),
    )
}
