//! The report plot of a co-design run as a PNG: the loss of every episode, the best loss so far
//! and each weighted loss term on a log axis, and under it the morphology P of every episode.

use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::{EpisodeLog, EpisodeRow, ReportError};
use crate::morph::{NUM_PARAMS, PARAM_NAMES};

/// Width and height of the report plot in pixels.
pub const PLOT_SIZE: (u32, u32) = (960, 860);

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
        out.push(curve(label, color, 1, true, &|r| term.weight * r.terms[k]));
    }
    out
}

// the drawing area every panel is drawn on.
type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

// a plotters error as a report error.
fn draw_err(e: impl std::fmt::Display) -> ReportError {
    ReportError::Draw(e.to_string())
}

// the grid, axes and tick labels of a panel (episode across, `y_desc` up).
fn draw_mesh<Y>(
    chart: &mut ChartContext<'_, BitMapBackend<'_>, Cartesian2d<RangedCoordf64, Y>>,
    y_desc: &str,
) -> Result<(), ReportError>
where
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    chart
        .configure_mesh()
        .x_desc("episode")
        .y_desc(y_desc)
        .light_line_style(RGBColor(238, 238, 238))
        .x_label_formatter(&|v| tick_label(*v))
        .y_label_formatter(&|v| tick_label(*v))
        .label_style((FONT, 15))
        .draw()
        .map_err(draw_err)
}

// the loss panel: every curve against the episode, on a log axis over the positive values (or a
// linear one when none is positive).
fn draw_loss_panel(area: &Area<'_>, curves: &[Curve], x_max: f64) -> Result<(), ReportError> {
    let values = || curves.iter().flat_map(|c| c.points.iter().map(|p| p.1));
    let positive = values().filter(|v| *v > 0.0);
    let lo = positive.clone().fold(f64::INFINITY, f64::min);
    let hi = positive.fold(0.0, f64::max);
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(16)
        .x_label_area_size(40)
        .y_label_area_size(72);
    let style = |c: &Curve| c.color.stroke_width(c.width);
    if lo.is_finite() {
        let mut chart = builder
            .build_cartesian_2d(0.0..x_max, (lo / 1.5..hi * 1.5).log_scale())
            .map_err(draw_err)?;
        draw_mesh(&mut chart, "loss (log scale)")?;
        for c in curves {
            let pts = c.points.iter().copied().filter(|p| p.1 > 0.0);
            let color = c.color;
            chart
                .draw_series(LineSeries::new(pts, style(c)))
                .map_err(draw_err)?
                .label(c.label.clone())
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], color.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 15))
            .draw()
            .map_err(draw_err)?;
    } else {
        let lo = values().fold(f64::INFINITY, f64::min);
        let hi = values().fold(f64::NEG_INFINITY, f64::max).max(lo + 1.0);
        let mut chart = builder
            .build_cartesian_2d(0.0..x_max, lo..hi)
            .map_err(draw_err)?;
        draw_mesh(&mut chart, "loss")?;
        for c in curves {
            chart
                .draw_series(LineSeries::new(c.points.iter().copied(), style(c)))
                .map_err(draw_err)?;
        }
    }
    Ok(())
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
fn draw_morph_panel(area: &Area<'_>, log: &EpisodeLog, x_max: f64) -> Result<(), ReportError> {
    let (chart_area, legend_area) = area.split_horizontally(area.dim_in_pixel().0 * 4 / 5);
    let ps = || log.rows.iter().flat_map(|r| r.morph.iter().copied());
    let lo = ps().fold(f64::INFINITY, f64::min);
    let hi = ps().fold(f64::NEG_INFINITY, f64::max);
    let pad = 0.1 * (hi - lo).max(0.5);
    let mut chart = ChartBuilder::on(&chart_area)
        .margin(16)
        .x_label_area_size(40)
        .y_label_area_size(72)
        .build_cartesian_2d(0.0..x_max, lo - pad..hi + pad)
        .map_err(draw_err)?;
    draw_mesh(&mut chart, "morphology P")?;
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
    for (k, (&(r, g, b), name)) in PARAM_COLORS.iter().zip(PARAM_NAMES).enumerate() {
        let y = 24 + 22 * k as i32;
        let color = RGBColor(r, g, b);
        legend_area
            .draw(&PathElement::new([(4, y), (26, y)], color.stroke_width(3)))
            .map_err(draw_err)?;
        legend_area
            .draw(&Text::new(format!("P{k} {name}"), (32, y - 8), (FONT, 14)))
            .map_err(draw_err)?;
    }
    Ok(())
}

/// Renders the report plot of `log` under `title` as an RGB8 buffer of [`PLOT_SIZE`]: above, the
/// loss of every episode, the best loss so far and each weighted term on a logarithmic axis
/// (non-positive points are left out; linear when no value is positive); below, the nine
/// morphology parameters P of every episode (colours [`PARAM_COLORS`]).
pub fn render_loss_plot(title: &str, log: &EpisodeLog) -> Result<Vec<u8>, ReportError> {
    log.check()?;
    font_ready()?;
    let curves = curves(log);
    let values = curves.iter().flat_map(|c| c.points.iter().map(|p| p.1));
    let morph = log.rows.iter().flat_map(|r| r.morph.iter().copied());
    if let Some(bad) = values.chain(morph).find(|v| !v.is_finite()) {
        return Err(ReportError::Draw(format!("a plotted value is {bad}")));
    }
    let x_max = log.rows.last().map_or(1.0, |r| r.episode.max(1) as f64);
    let (w, h) = PLOT_SIZE;
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let root = root.titled(title, (FONT, 24)).map_err(draw_err)?;
        let (upper, lower) = root.split_vertically(LOSS_PANEL_HEIGHT);
        draw_loss_panel(&upper, &curves, x_max)?;
        draw_morph_panel(&lower, log, x_max)?;
        root.present().map_err(draw_err)?;
    }
    Ok(buf)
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

/// Renders the loss plot of `log` (see [`render_loss_plot`]) and writes it to `path` as a PNG,
/// atomically.
pub fn write_loss_plot(path: &Path, title: &str, log: &EpisodeLog) -> Result<(), ReportError> {
    let png = encode_png(&render_loss_plot(title, log)?, PLOT_SIZE)?;
    crate::fs::write_atomic(path, &png).map_err(|source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    })
}
