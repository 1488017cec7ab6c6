//! A small software rasteriser for the viewport's frame (what [`super::video`] encodes): filled
//! triangles with per-vertex colours (in the order given: the viewport sorts them far to near,
//! the painter's algorithm), line segments of a width, and filled discs, into an RGB buffer
//! drawn at a multiple of the output size and averaged down (supersampling, so edges are smooth).
//! No GPU and no window: it runs wherever the CLI does.

use egui::{Color32, Pos2};

/// An RGB image being drawn at `scale` times its output size.
pub(crate) struct Canvas {
    width: usize,
    height: usize,
    scale: usize,
    // rgb of the supersampled image, row-major.
    pixels: Vec<[f32; 3]>,
}

impl Canvas {
    /// A canvas of `width × height` output pixels filled with `background`, drawn at `scale` times
    /// that size (`scale ≥ 1`). Coordinates passed to the drawing calls are output pixels.
    pub fn new(width: usize, height: usize, scale: usize, background: Color32) -> Self {
        let scale = scale.max(1);
        Self {
            width,
            height,
            scale,
            pixels: vec![rgb(background); width * scale * height * scale],
        }
    }

    /// Fills triangle `p` with colours `c` interpolated across it (either winding).
    pub fn triangle(&mut self, p: [Pos2; 3], c: [Color32; 3]) {
        let s = self.scale as f32;
        let q = p.map(|v| [v.x * s, v.y * s]);
        let area = edge(q[0], q[1], q[2]);
        if area.abs() < 1e-12 || !area.is_finite() {
            return;
        }
        let (w, h) = (self.width * self.scale, self.height * self.scale);
        let lo_x = q.iter().map(|v| v[0]).fold(f32::INFINITY, f32::min);
        let hi_x = q.iter().map(|v| v[0]).fold(f32::NEG_INFINITY, f32::max);
        let lo_y = q.iter().map(|v| v[1]).fold(f32::INFINITY, f32::min);
        let hi_y = q.iter().map(|v| v[1]).fold(f32::NEG_INFINITY, f32::max);
        let x0 = lo_x.floor().max(0.0) as usize;
        let y0 = lo_y.floor().max(0.0) as usize;
        let x1 = (hi_x.ceil().max(0.0) as usize).min(w);
        let y1 = (hi_y.ceil().max(0.0) as usize).min(h);
        let cols = c.map(rgb);
        for y in y0..y1 {
            for x in x0..x1 {
                let at = [x as f32 + 0.5, y as f32 + 0.5];
                let b = [
                    edge(q[1], q[2], at) / area,
                    edge(q[2], q[0], at) / area,
                    edge(q[0], q[1], at) / area,
                ];
                if b.iter().all(|&v| v >= 0.0) {
                    let px = &mut self.pixels[y * w + x];
                    for k in 0..3 {
                        px[k] = b[0] * cols[0][k] + b[1] * cols[1][k] + b[2] * cols[2][k];
                    }
                }
            }
        }
    }

    /// Draws the segment `ends` `width` output pixels wide (as a quad).
    pub fn line(&mut self, ends: [Pos2; 2], width: f32, colour: Color32) {
        let [a, b] = ends;
        let d = b - a;
        let len = d.length();
        if !len.is_finite() || len < 1e-6 {
            return;
        }
        let n = egui::vec2(-d.y, d.x) * (0.5 * width.max(0.5) / len);
        let c = [colour; 3];
        self.triangle([a + n, b + n, b - n], c);
        self.triangle([a + n, b - n, a - n], c);
    }

    /// Fills a disc of `radius` output pixels at `centre`.
    pub fn disc(&mut self, centre: Pos2, radius: f32, colour: Color32) {
        const SEGMENTS: usize = 16;
        if !centre.x.is_finite() || !centre.y.is_finite() {
            return;
        }
        let at = |k: usize| {
            let t = std::f32::consts::TAU * k as f32 / SEGMENTS as f32;
            centre + egui::vec2(t.cos(), t.sin()) * radius
        };
        for k in 0..SEGMENTS {
            self.triangle([centre, at(k), at(k + 1)], [colour; 3]);
        }
    }

    /// The image at its output size, RGB bytes row-major (each output pixel the mean of its
    /// `scale × scale` samples).
    pub fn to_rgb(&self) -> Vec<u8> {
        let (s, w) = (self.scale, self.width * self.scale);
        let norm = 1.0 / (s * s) as f32;
        let mut out = Vec::with_capacity(3 * self.width * self.height);
        for y in 0..self.height {
            for x in 0..self.width {
                let mut sum = [0.0f32; 3];
                for dy in 0..s {
                    for dx in 0..s {
                        let px = self.pixels[(y * s + dy) * w + x * s + dx];
                        for k in 0..3 {
                            sum[k] += px[k];
                        }
                    }
                }
                out.extend(sum.map(|v| (v * norm).round().clamp(0.0, 255.0) as u8));
            }
        }
        out
    }
}

// twice the signed area of (a, b, p).
fn edge(a: [f32; 2], b: [f32; 2], p: [f32; 2]) -> f32 {
    (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
}

// a colour's rgb as floats 0..255 (alpha ignored: the viewport's colours are opaque or nearly).
fn rgb(c: Color32) -> [f32; 3] {
    [f32::from(c.r()), f32::from(c.g()), f32::from(c.b())]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_triangle_covers_its_inside_and_not_its_outside() {
        let mut c = Canvas::new(20, 20, 2, Color32::BLACK);
        let p = [
            Pos2::new(2.0, 2.0),
            Pos2::new(18.0, 2.0),
            Pos2::new(2.0, 18.0),
        ];
        c.triangle(p, [Color32::WHITE; 3]);
        let img = c.to_rgb();
        let at = |x: usize, y: usize| img[3 * (y * 20 + x)];
        assert_eq!(at(4, 4), 255);
        assert_eq!(at(17, 17), 0);
        // its edge is partly covered: supersampling averages it.
        let diagonal = at(10, 9);
        assert!(diagonal > 0 && diagonal < 255, "{diagonal}");
    }

    #[test]
    fn colours_interpolate_and_lines_and_discs_draw() {
        let mut c = Canvas::new(40, 10, 1, Color32::BLACK);
        let p = [
            Pos2::new(0.0, 0.0),
            Pos2::new(40.0, 0.0),
            Pos2::new(0.0, 40.0),
        ];
        c.triangle(p, [Color32::BLACK, Color32::WHITE, Color32::BLACK]);
        let img = c.to_rgb();
        assert!(
            img[3 * 30] > img[3 * 10],
            "brighter towards the white corner"
        );
        let mut c = Canvas::new(10, 10, 2, Color32::BLACK);
        c.line(
            [Pos2::new(0.0, 5.0), Pos2::new(10.0, 5.0)],
            2.0,
            Color32::RED,
        );
        c.disc(Pos2::new(5.0, 2.0), 1.5, Color32::GREEN);
        let img = c.to_rgb();
        assert!(img[3 * (5 * 10 + 7)] > 200, "the line is red");
        assert!(img[3 * (2 * 10 + 5) + 1] > 200, "the disc is green");
        assert_eq!(img[3 * (8 * 10 + 8)], 0, "elsewhere stays background");
    }
}
