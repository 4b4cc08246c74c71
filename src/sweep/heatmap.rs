//! A heatmap as a standalone SVG: a grid of cells coloured by value over
//! two categorical axes, with the value written in each cell, marked cells
//! framed in red with a corner cross that leaves the number readable, and a
//! continuous colour bar. The canvas is as wide as the grid (long notes
//! wrap onto more lines instead of widening it). Hand-written SVG like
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

/// Least text width (px) of a canvas: a one-cell map still has room for a
/// title line of about 45 characters before it wraps.
const MIN_TEXT_W: f64 = 480.0;

/// Height (px) of the colour bar and the gap above it.
const BAR_H: f64 = 12.0;

/// `text` broken at spaces into lines of at most `max_px` at `size_px` (a
/// word longer than a line stands alone).
fn wrap(text: &str, size_px: f64, max_px: f64) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in text.split(' ') {
        match lines.last_mut() {
            Some(line) if text_width(&format!("{line} {word}"), size_px) <= max_px => {
                line.push(' ');
                line.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
}
const BOTTOM: f64 = 84.0;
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
        // As wide as the grid (or MIN_TEXT_W); the title and the notes,
        // centred on the canvas, wrap to fit it.
        let width = (LEFT + CELL_W * cols.max(1) as f64 + 30.0).max(MIN_TEXT_W + 2.0 * TEXT_MARGIN);
        let text_w = width - 2.0 * TEXT_MARGIN;
        let titles = wrap(&self.title, TITLE_PX, text_w);
        let notes: Vec<String> = self
            .notes
            .iter()
            .flat_map(|n| wrap(n, NOTE_PX, text_w))
            .collect();
        let title_h = TITLE_PX * 1.3 * (titles.len() - 1) as f64;
        let top = TOP + title_h + NOTE_H * notes.len() as f64;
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
        s.push_str(r#"<rect width="100%" height="100%" fill="white"/>"#);
        for (i, line) in titles.iter().enumerate() {
            let _ = write!(
                s,
                r#"<text x="{}" y="{}" font-size="{TITLE_PX}" text-anchor="middle">{}</text>"#,
                width / 2.0,
                22.0 + TITLE_PX * 1.3 * i as f64,
                escape(line)
            );
        }
        for (i, note) in notes.iter().enumerate() {
            let _ = write!(
                s,
                r##"<text x="{}" y="{}" text-anchor="middle" fill="#444">{}</text>"##,
                width / 2.0,
                TOP + title_h + NOTE_H * i as f64,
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
                    // A red frame and a small cross in the top-right corner,
                    // clear of the number in the middle.
                    let (cx, cy, k) = (x + CELL_W - 9.0, y + 7.0, 4.0);
                    let _ = write!(
                        s,
                        r##"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#d62728" stroke-width="2.5"/><path d="M{} {} L{} {} M{} {} L{} {}" stroke="#d62728" stroke-width="2"/>"##,
                        x + 1.5,
                        y + 1.5,
                        CELL_W - 3.0,
                        CELL_H - 3.0,
                        cx - k,
                        cy - k,
                        cx + k,
                        cy + k,
                        cx + k,
                        cy - k,
                        cx - k,
                        cy + k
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
            // The colour bar: the scale's stops as one continuous gradient
            // under the grid, its ends and middle labelled.
            let bar_w = CELL_W * cols.max(1) as f64;
            let y = base + 50.0;
            let stops: String = (0..STOPS.len())
                .map(|i| {
                    let f = i as f64 / (STOPS.len() - 1) as f64;
                    format!(r#"<stop offset="{f}" stop-color="{}"/>"#, colour(f))
                })
                .collect();
            let _ = write!(
                s,
                r#"<defs><linearGradient id="scale">{stops}</linearGradient></defs><rect class="colour-bar" x="{LEFT}" y="{y}" width="{bar_w}" height="{BAR_H}" fill="url(#scale)"/>"#
            );
            for (f, anchor) in [(0.0, "start"), (0.5, "middle"), (1.0, "end")] {
                let _ = write!(
                    s,
                    r#"<text x="{}" y="{}" text-anchor="{anchor}" font-size="11">{}</text>"#,
                    LEFT + f * bar_w,
                    y + BAR_H + 13.0,
                    fmt_number(Some(lo + f * (hi - lo)))
                );
            }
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

    /// The canvas width of an SVG.
    fn width(svg: &str) -> f64 {
        svg.split("width=\"")
            .nth(1)
            .and_then(|w| w.split('"').next())
            .and_then(|w| w.parse().ok())
            .unwrap()
    }

    #[test]
    fn long_titles_and_notes_wrap_within_a_canvas_the_size_of_the_grid() {
        let long = "each cell: the worst case over wall.tilt_axis, wall.motion.frequency_hz, \
                    wall.motion.amplitude_m, wall.stiffness_n_per_m, task.force_n and base";
        let h = Heatmap {
            title: "metrics.Fy.max_abs_error_after_transient_pct over a and b".into(),
            notes: vec![long.into(), long.into()],
            x_ticks: vec!["a".into(), "b".into()],
            y_ticks: vec!["b".into()],
            values: vec![vec![Some(1.0), Some(2.0)]],
            marked: vec![vec![false, false]],
            ..Heatmap::default()
        };
        let svg = h.to_svg();
        let w = width(&svg);
        // Before, the canvas took the width of its longest note (2543 px on
        // the envelope sweep's maps).
        assert_eq!(w, MIN_TEXT_W + 2.0 * TEXT_MARGIN);
        assert!(w < text_width(long, NOTE_PX));
        // Every text line fits the canvas, and no word is lost.
        let texts: Vec<(f64, &str)> = svg
            .split("<text ")
            .skip(1)
            .map(|t| {
                let size = if t.starts_with(&format!("x=\"{}\" y=\"22\"", w / 2.0)) {
                    TITLE_PX
                } else {
                    NOTE_PX
                };
                (
                    size,
                    t.split('>').nth(1).unwrap().split('<').next().unwrap(),
                )
            })
            .collect();
        for (size, t) in &texts {
            assert!(text_width(t, *size) <= w - 2.0 * TEXT_MARGIN, "{t}");
        }
        let texts: Vec<&str> = texts.into_iter().map(|(_, t)| t).collect();
        let words: usize = texts.iter().map(|t| t.split(' ').count()).sum();
        assert!(words >= 2 * long.split(' ').count());
    }

    #[test]
    fn a_marked_cell_keeps_its_number_readable() {
        let h = Heatmap {
            title: "t".into(),
            x_ticks: vec!["a".into(), "b".into()],
            y_ticks: vec!["c".into()],
            values: vec![vec![Some(1.0), None]],
            marked: vec![vec![true, true]],
            ..Heatmap::default()
        };
        let svg = h.to_svg();
        // The mark's cross stays in the top-right quarter of the cell, off
        // the number at the cell's centre (x = LEFT + CELL_W / 2).
        for path in svg.split("<path d=\"").skip(1) {
            let d = path.split('"').next().unwrap();
            let xs: Vec<f64> = d
                .split(['M', 'L'])
                .filter(|p| !p.trim().is_empty())
                .map(|p| p.split_whitespace().next().unwrap().parse().unwrap())
                .collect();
            let cell = ((xs[0] - LEFT) / CELL_W).floor();
            let centre = LEFT + CELL_W * (cell + 0.5);
            assert!(xs.iter().all(|&x| x > centre + CELL_W / 4.0), "{d}");
        }
        assert!(svg.contains(">1<"), "the number is written");
    }

    #[test]
    fn the_colour_scale_is_a_continuous_bar_with_its_ends() {
        let h = Heatmap {
            title: "t".into(),
            x_ticks: vec!["a".into(), "b".into()],
            y_ticks: vec!["c".into()],
            values: vec![vec![Some(1.0), Some(3.0)]],
            marked: vec![vec![false, false]],
            ..Heatmap::default()
        };
        let svg = h.to_svg();
        assert!(svg.contains("<linearGradient id=\"scale\">"));
        assert_eq!(svg.matches("<stop ").count(), STOPS.len());
        assert!(svg.contains("class=\"colour-bar\""));
        for label in [">1<", ">2<", ">3<"] {
            assert!(svg.contains(label), "{label}");
        }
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
        assert_eq!(
            svg.matches("<rect x=").count(),
            3,
            "two cells and one frame"
        );
        assert_eq!(svg.matches("<path d=").count(), 1);
        assert!(svg.contains("#cccccc"));
    }
}
