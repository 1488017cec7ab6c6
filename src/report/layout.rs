//! Text and legend layout of a figure panel: wrapping a title or caption to the figure's width,
//! and a legend laid out in columns under the plot, where it covers no data (docs/figures.md).

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::ReportError;
use super::chart::{Series, SeriesStyle};
use super::loss_plot::FONT;

/// The area a figure is drawn on, of any backend (bitmap, SVG).
pub(super) type Area<DB> = DrawingArea<DB, Shift>;

// a plotters error as a report error.
pub(super) fn draw_err(e: impl std::fmt::Display) -> ReportError {
    ReportError::Draw(e.to_string())
}

// The width a text takes in a viewer's sans-serif, which may be wider than the embedded font
// the layout measures with.
const WIDTH_SLACK: f64 = 1.15;

// the width of `text` at `px`, with the slack.
pub(super) fn text_width<DB: DrawingBackend>(
    area: &Area<DB>,
    text: &str,
    px: f64,
) -> Result<u32, ReportError> {
    let (w, _) = area
        .estimate_text_size(text, &(FONT, px).into_text_style(area))
        .map_err(draw_err)?;
    Ok((w as f64 * WIDTH_SLACK).ceil() as u32)
}

// `text` broken into lines at spaces, each at most `width` pixels wide at `px` (a word longer
// than the width gets a line of its own).
pub(super) fn wrap<DB: DrawingBackend>(
    area: &Area<DB>,
    text: &str,
    px: f64,
    width: u32,
) -> Result<Vec<String>, ReportError> {
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        let candidate = if line.is_empty() {
            word.to_string()
        } else {
            format!("{line} {word}")
        };
        if line.is_empty() || text_width(area, &candidate, px)? <= width {
            line = candidate;
        } else {
            lines.push(std::mem::replace(&mut line, word.to_string()));
        }
    }
    if !line.is_empty() {
        lines.push(line);
    }
    Ok(lines)
}

/// Draws `text` wrapped and centred at the top of `area` at `px`; returns the area under it.
pub(super) fn draw_heading<DB: DrawingBackend>(
    area: &Area<DB>,
    text: &str,
    px: f64,
    pad: u32,
) -> Result<Area<DB>, ReportError> {
    let (w, _) = area.dim_in_pixel();
    let lines = wrap(area, text, px, w.saturating_sub(2 * pad))?;
    let line_h = (px * 1.25).ceil() as i32;
    let style = (FONT, px)
        .into_text_style(area)
        .pos(Pos::new(HPos::Center, VPos::Top));
    for (i, line) in lines.iter().enumerate() {
        let y = pad as i32 + i as i32 * line_h;
        area.draw_text(line, &style, (w as i32 / 2, y))
            .map_err(draw_err)?;
    }
    let used = pad as i32 + lines.len() as i32 * line_h;
    Ok(area.split_vertically(used.max(0) as u32).1)
}

// Geometry of a legend: columns of equal width, rows of equal height.
struct Grid {
    cols: usize,
    col_w: u32,
    row_h: u32,
    swatch: u32,
}

// the legend's grid for `series` in an area `width` wide at `px`.
fn grid<DB: DrawingBackend>(
    area: &Area<DB>,
    series: &[Series],
    px: f64,
    width: u32,
) -> Result<Grid, ReportError> {
    let swatch = (px * 1.6).round() as u32;
    let mut widest = 0;
    for s in series {
        widest = widest.max(text_width(area, &s.label, px)?);
    }
    let col_w = widest + swatch + (px * 1.4) as u32;
    let cols = ((width / col_w.max(1)) as usize).clamp(1, series.len().max(1));
    Ok(Grid {
        cols,
        col_w,
        row_h: (px * 1.35).ceil() as u32,
        swatch,
    })
}

/// The height a legend of `series` takes under a plot `width` wide at `px`.
pub(super) fn legend_height<DB: DrawingBackend>(
    area: &Area<DB>,
    series: &[Series],
    px: f64,
    width: u32,
) -> Result<u32, ReportError> {
    if series.is_empty() {
        return Ok(0);
    }
    let g = grid(area, series, px, width)?;
    let rows = series.len().div_ceil(g.cols) as u32;
    Ok(rows * g.row_h + g.row_h / 3)
}

/// Draws the legend of `series` into `area` (from [`legend_height`]): a swatch (a line, or a
/// dot for points) and the label of each, in columns, centred.
pub(super) fn draw_legend<DB: DrawingBackend>(
    area: &Area<DB>,
    series: &[Series],
    px: f64,
    stroke: u32,
) -> Result<(), ReportError> {
    let (w, _) = area.dim_in_pixel();
    let g = grid(area, series, px, w)?;
    let used = g.cols as u32 * g.col_w;
    let left = (w.saturating_sub(used) / 2) as i32;
    let style = (FONT, px)
        .into_text_style(area)
        .pos(Pos::new(HPos::Left, VPos::Center));
    for (i, s) in series.iter().enumerate() {
        let x = left + (i % g.cols) as i32 * g.col_w as i32;
        let y = g.row_h as i32 / 3 + (i / g.cols) as i32 * g.row_h as i32 + g.row_h as i32 / 2;
        let color = RGBColor(s.color.0, s.color.1, s.color.2);
        let sw = g.swatch as i32;
        match s.style {
            SeriesStyle::Line => area
                .draw(&PathElement::new(
                    [(x, y), (x + sw, y)],
                    color.stroke_width(stroke + stroke / 2),
                ))
                .map_err(draw_err)?,
            SeriesStyle::Points => area
                .draw(&Circle::new(
                    (x + sw / 2, y),
                    (px * 0.3).round() as i32,
                    color.filled(),
                ))
                .map_err(draw_err)?,
        }
        let tx = x + sw + (px * 0.4) as i32;
        area.draw_text(&s.label, &style, (tx, y))
            .map_err(draw_err)?;
    }
    Ok(())
}
