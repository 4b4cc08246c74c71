//! A heatmap as a standalone SVG: a grid of cells coloured by value over
//! two categorical axes, with the value written in each cell, marked cells
//! crossed out, and the colour scale's ends. Hand-written SVG like
//! [`crate::report::plot`], so the text is rendered by the viewer's fonts.

use std::fmt::Write;

use crate::report::fmt_number;
use crate::report::plot::FONT;

/// A heatmap: `values[row][column]`, rows along y, columns along x.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Heatmap {
    /// Title at the top.
    pub title: String,
    /// The x axis (columns): its label.
    pub x_label: String,
    /// The y axis (rows): its label.
    pub y_label: String,
    /// A label per column.
    pub x_ticks: Vec<String>,
    /// A label per row.
    pub y_ticks: Vec<String>,
    /// The cells (`None`: no value, drawn grey).
    pub values: Vec<Vec<Option<f64>>>,
    /// Cells crossed out (e.g. a failed or unhealthy run).
    pub marked: Vec<Vec<bool>>,
    /// Lines written under the title (what was aggregated, what a cross means).
    pub notes: Vec<String>,
}

const CELL_W: f64 = 90.0;
const CELL_H: f64 = 34.0;
const LEFT: f64 = 190.0;
const TOP: f64 = 40.0;
const NOTE_H: f64 = 16.0;
/// Title font size (px).
const TITLE_PX: f64 = 15.0;
/// Note font size (px).
const NOTE_PX: f64 = 12.0;
/// Width of one character (em) assumed when sizing the canvas: wider than
/// DejaVu Sans's mean advance (about 0.6 em), so a title always fits.
const CHAR_WIDTH_EM: f64 = 0.7;
/// Margin (px) left and right of the widest title or note line.
const TEXT_MARGIN: f64 = 20.0;

/// The estimated width (px) of `text` at `size_px`.
fn text_width(text: &str, size_px: f64) -> f64 {
    text.chars().count() as f64 * CHAR_WIDTH_EM * size_px
}
const BOTTOM: f64 = 90.0;
/// Colour scale stops (low -> high): viridis' ends and middle.
const STOPS: [[f64; 3]; 3] = [
    [68.0, 1.0, 84.0],
    [33.0, 145.0, 140.0],
    [253.0, 231.0, 37.0],
];

/// The colour of `f` in 0..1 on [`STOPS`].
fn colour(f: f64) -> String {
    let f = if f.is_finite() {
        f.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let s = f * (STOPS.len() - 1) as f64;
    let i = (s.floor() as usize).min(STOPS.len() - 2);
    let u = s - i as f64;
    let c: Vec<u8> = (0..3)
        .map(|k| (STOPS[i][k] + u * (STOPS[i + 1][k] - STOPS[i][k])).round() as u8)
        .collect();
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

impl Heatmap {
    /// The heatmap as a standalone SVG document.
    pub fn to_svg(&self) -> String {
        let (rows, cols) = (self.y_ticks.len(), self.x_ticks.len());
        let top = TOP + NOTE_H * self.notes.len() as f64;
        // Wide enough for the grid and for the title and notes, which are
        // centred on the canvas.
        let text_w = self
            .notes
            .iter()
            .map(|n| text_width(n, NOTE_PX))
            .fold(text_width(&self.title, TITLE_PX), f64::max);
        let width = (LEFT + CELL_W * cols.max(1) as f64 + 30.0).max(text_w + 2.0 * TEXT_MARGIN);
        let height = top + CELL_H * rows.max(1) as f64 + BOTTOM;
        let finite: Vec<f64> = self.values.iter().flatten().flatten().copied().collect();
        let lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let span = if hi > lo { hi - lo } else { 1.0 };
        let mut s = String::new();
        let _ = write!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="{FONT}" font-size="12">"#
        );
        let _ = write!(
            s,
            r#"<rect width="100%" height="100%" fill="white"/><text x="{}" y="22" font-size="{TITLE_PX}" text-anchor="middle">{}</text>"#,
            width / 2.0,
            escape(&self.title)
        );
        for (i, note) in self.notes.iter().enumerate() {
            let _ = write!(
                s,
                r##"<text x="{}" y="{}" text-anchor="middle" fill="#444">{}</text>"##,
                width / 2.0,
                TOP + NOTE_H * i as f64,
                escape(note)
            );
        }
        for r in 0..rows {
            let y = top + CELL_H * r as f64;
            let _ = write!(
                s,
                r#"<text x="{}" y="{}" text-anchor="end">{}</text>"#,
                LEFT - 6.0,
                y + CELL_H / 2.0 + 4.0,
                escape(&self.y_ticks[r])
            );
            for c in 0..cols {
                let x = LEFT + CELL_W * c as f64;
                let v = self
                    .values
                    .get(r)
                    .and_then(|row| row.get(c))
                    .copied()
                    .flatten();
                let fill = v.map_or("#cccccc".to_string(), |v| colour((v - lo) / span));
                let text_fill = match v {
                    Some(v) if (v - lo) / span > 0.6 => "black",
                    Some(_) => "white",
                    None => "black",
                };
                let _ = write!(
                    s,
                    r#"<rect x="{x}" y="{y}" width="{CELL_W}" height="{CELL_H}" fill="{fill}" stroke="white"/><text x="{}" y="{}" text-anchor="middle" fill="{text_fill}">{}</text>"#,
                    x + CELL_W / 2.0,
                    y + CELL_H / 2.0 + 4.0,
                    fmt_number(v)
                );
                if self.marked.get(r).and_then(|row| row.get(c)) == Some(&true) {
                    let _ = write!(
                        s,
                        r##"<path d="M{} {} L{} {} M{} {} L{} {}" stroke="#d62728" stroke-width="2"/>"##,
                        x + 4.0,
                        y + 4.0,
                        x + CELL_W - 4.0,
                        y + CELL_H - 4.0,
                        x + CELL_W - 4.0,
                        y + 4.0,
                        x + 4.0,
                        y + CELL_H - 4.0
                    );
                }
            }
        }
        let base = top + CELL_H * rows as f64;
        for c in 0..cols {
            let _ = write!(
                s,
                r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
                LEFT + CELL_W * (c as f64 + 0.5),
                base + 16.0,
                escape(&self.x_ticks[c])
            );
        }
        let _ = write!(
            s,
            r#"<text x="{}" y="{}" text-anchor="middle">{}</text><text x="{}" y="{}" text-anchor="middle" transform="rotate(-90 {} {})">{}</text>"#,
            LEFT + CELL_W * cols as f64 / 2.0,
            base + 36.0,
            escape(&self.x_label),
            14.0,
            top + CELL_H * rows as f64 / 2.0,
            14.0,
            top + CELL_H * rows as f64 / 2.0,
            escape(&self.y_label)
        );
        if !finite.is_empty() {
            let _ = write!(
                s,
                r#"<text x="{}" y="{}">colour: {} <tspan fill="{}">&#9632;</tspan> to <tspan fill="{}">&#9632;</tspan> {}</text>"#,
                LEFT,
                base + 62.0,
                fmt_number(Some(lo)),
                colour(0.0),
                colour(1.0),
                fmt_number(Some(hi))
            );
        }
        s.push_str("</svg>\n");
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours_run_from_the_low_stop_to_the_high_stop() {
        assert_eq!(colour(0.0), "#440154");
        assert_eq!(colour(1.0), "#fde725");
        assert_eq!(colour(0.5), "#21918c");
    }

    #[test]
    fn a_long_title_and_notes_fit_the_canvas() {
        let h = Heatmap {
            title: "metrics.Fy.max_abs_error_after_transient_pct over a and b".into(),
            notes: vec![
                "each cell: the worst case over wall.tilt_axis, wall.motion.frequency_hz".into(),
            ],
            x_ticks: vec!["a".into()],
            y_ticks: vec!["b".into()],
            values: vec![vec![Some(1.0)]],
            marked: vec![vec![false]],
            ..Heatmap::default()
        };
        let svg = h.to_svg();
        let width: f64 = svg
            .split("width=\"")
            .nth(1)
            .and_then(|w| w.split('"').next())
            .and_then(|w| w.parse().ok())
            .unwrap();
        // Centred texts: each half-width must fit on either side.
        for (text, size) in [(&h.title, TITLE_PX), (&h.notes[0], NOTE_PX)] {
            assert!(
                text_width(text, size) + 2.0 * TEXT_MARGIN <= width,
                "{text}: {width}"
            );
        }
        // One cell alone is far narrower than the title.
        assert!(width > LEFT + CELL_W + 30.0);
    }

    #[test]
    fn every_cell_and_mark_is_drawn() {
        let h = Heatmap {
            title: "t".into(),
            x_ticks: vec!["a".into(), "b".into()],
            y_ticks: vec!["c".into()],
            values: vec![vec![Some(1.0), None]],
            marked: vec![vec![false, true]],
            ..Heatmap::default()
        };
        let svg = h.to_svg();
        assert_eq!(svg.matches("<rect x=").count(), 2);
        assert_eq!(svg.matches("stroke=\"#d62728\"").count(), 1);
        assert!(svg.contains("#cccccc"));
    }
}
