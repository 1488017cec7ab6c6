//! A figure's files: the formats it is written in (`--format png,svg`; PNG and SVG by default)
//! and the physical size an SVG declares, so that it drops into a paper at the size its text was
//! set for (docs/figures.md).

use std::path::{Path, PathBuf};
use std::str::FromStr;

use plotters::prelude::*;

use super::ReportError;
use super::layout::{Area, draw_err};
use super::loss_plot::{encode_png, font_ready};

/// The file formats a figure is written in. PDF is not one of them: plotters has no PDF
/// backend; convert the SVG (`rsvg-convert -f pdf fig.svg -o fig.pdf`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Formats {
    /// A PNG (raster, for screens and READMEs).
    pub png: bool,
    /// An SVG beside it (vector, real text, for papers).
    pub svg: bool,
}

impl Default for Formats {
    /// PNG and SVG.
    fn default() -> Self {
        Formats {
            png: true,
            svg: true,
        }
    }
}

impl FromStr for Formats {
    type Err = String;

    /// A comma-separated list of `png` and `svg`, e.g. `png,svg` or `svg`.
    fn from_str(s: &str) -> Result<Self, String> {
        let mut f = Formats {
            png: false,
            svg: false,
        };
        for part in s.split(',').map(str::trim) {
            match part.to_ascii_lowercase().as_str() {
                "png" => f.png = true,
                "svg" => f.svg = true,
                "pdf" => {
                    return Err(
                        "PDF is not written (plotters has no PDF backend): write the \
                                SVG and convert it, e.g. `rsvg-convert -f pdf fig.svg -o fig.pdf`"
                            .into(),
                    );
                }
                other => {
                    return Err(format!(
                        "unknown figure format `{other}`: expected png, svg or both (png,svg)"
                    ));
                }
            }
        }
        if !f.png && !f.svg {
            return Err("no figure format given: expected png, svg or both (png,svg)".into());
        }
        Ok(f)
    }
}

impl Formats {
    /// The files of a figure named by its PNG path `png` (`run.loss.png`): that PNG and/or the
    /// SVG beside it (`run.loss.svg`).
    pub fn paths(&self, png: &Path) -> Vec<PathBuf> {
        let mut out = Vec::new();
        if self.png {
            out.push(png.to_path_buf());
        }
        if self.svg {
            out.push(png.with_extension("svg"));
        }
        out
    }
}

/// Renders a figure of `size` pixels with `draw` into an RGB8 buffer.
pub(super) fn render_rgb(
    size: (u32, u32),
    draw: impl FnOnce(&Area<BitMapBackend<'_>>) -> Result<(), ReportError>,
) -> Result<Vec<u8>, ReportError> {
    font_ready()?;
    let (w, h) = size;
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        draw(&root)?;
        root.present().map_err(draw_err)?;
    }
    Ok(buf)
}

/// Renders a figure of `size` pixels with `draw` as SVG text declaring `width_in` inches of
/// width (the height in proportion).
pub(super) fn render_svg(
    size: (u32, u32),
    width_in: f64,
    draw: impl FnOnce(&Area<SVGBackend<'_>>) -> Result<(), ReportError>,
) -> Result<String, ReportError> {
    font_ready()?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        draw(&root)?;
        root.present().map_err(draw_err)?;
    }
    Ok(physical_size(&svg, size, width_in))
}

// The SVG with its width and height in inches (the viewBox stays in pixels): plotters writes
// `width="W" height="H"`, which a viewer takes as 96 px an inch.
fn physical_size(svg: &str, (w, h): (u32, u32), width_in: f64) -> String {
    let height_in = width_in * h as f64 / w as f64;
    let from = format!("width=\"{w}\" height=\"{h}\"");
    let to = format!("width=\"{width_in:.2}in\" height=\"{height_in:.2}in\"");
    svg.replacen(&from, &to, 1)
}

/// Writes a figure's files (`formats` of [`Formats::paths`] for `png`), each atomically;
/// returns the paths written.
pub(super) fn write_figure(
    png: &Path,
    formats: Formats,
    size: (u32, u32),
    rgb: impl FnOnce() -> Result<Vec<u8>, ReportError>,
    svg: impl FnOnce() -> Result<String, ReportError>,
) -> Result<Vec<PathBuf>, ReportError> {
    let write = |path: &Path, bytes: &[u8]| {
        crate::fs::write_atomic(path, bytes).map_err(|source| ReportError::Io {
            path: path.to_path_buf(),
            source,
        })
    };
    let mut written = Vec::new();
    if formats.png {
        write(png, &encode_png(&rgb()?, size)?)?;
        written.push(png.to_path_buf());
    }
    if formats.svg {
        let path = png.with_extension("svg");
        write(&path, svg()?.as_bytes())?;
        written.push(path);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_parse_png_svg_and_refuse_pdf_and_typos() {
        assert_eq!("png,svg".parse::<Formats>().unwrap(), Formats::default());
        let svg: Formats = "svg".parse().unwrap();
        assert!(svg.svg && !svg.png);
        assert_eq!(
            svg.paths("a/run.loss.png".as_ref()),
            [PathBuf::from("a/run.loss.svg")]
        );
        let pdf = "png,pdf".parse::<Formats>().unwrap_err();
        assert!(pdf.contains("PDF") && pdf.contains("rsvg-convert"), "{pdf}");
        let typo = "jpg".parse::<Formats>().unwrap_err();
        assert!(typo.contains("`jpg`"), "{typo}");
    }

    #[test]
    fn an_svg_declares_its_physical_size() {
        let svg = "<svg width=\"978\" height=\"489\" viewBox=\"0 0 978 489\">";
        assert_eq!(
            physical_size(svg, (978, 489), 3.4),
            "<svg width=\"3.40in\" height=\"1.70in\" viewBox=\"0 0 978 489\">"
        );
    }
}
