//! A small SVG line-plot writer for the run figures.
//!
//! Hand-written SVG: every label is an SVG `<text>` element that a viewer
//! renders with its own fonts, and [`write_figure`] rasterises the same
//! document to PNG with a font shipped inside a crate
//! ([`super::raster`]), so both read the same on a machine with no system
//! fonts.
//!
//! A [`Figure`] is a title, a legend and a grid of [`Panel`]s sharing an
//! optional shaded x window (the transient). Each panel draws its
//! [`Series`] as polylines, min/max-decimated to one bucket per horizontal
//! pixel so that spikes survive and files stay small. Nothing is written
//! inside a plot area but the data: titles, legend, tick labels, axis labels
//! and notes all lie outside it.

use std::fmt::Write;
use std::path::Path;

/// How a series is drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct Style {
    /// SVG colour, e.g. `#1f77b4`.
    pub color: &'static str,
    /// SVG `stroke-dasharray` (px), empty for a solid line.
    pub dash: &'static str,
    /// Stroke width (px).
    pub width: f64,
}

/// One line of a panel: points `(x[k], y[k])`; non-finite points break the line.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label (series with the same label and style share one entry).
    pub label: String,
    /// How it is drawn.
    pub style: Style,
    /// Abscissae (the panel's x unit).
    pub x: Vec<f64>,
    /// Ordinates (the panel's y unit).
    pub y: Vec<f64>,
    /// Draw each point as a marker (a circle of [`MARKER_RADIUS_PX`]) and
    /// join none: for points that are samples, not a function of x (a
    /// randomly sampled key).
    pub markers: bool,
}

/// Radius (px) of a [`Series::markers`] point.
pub const MARKER_RADIUS_PX: f64 = 3.0;

/// One plot of a figure.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Title above the plot area.
    pub title: String,
    /// x-axis label with its unit, e.g. `t (s)`.
    pub x_label: String,
    /// y-axis label with its unit, e.g. `Fy (N)`.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
    /// The y range shown; `None` fits all data. Data outside is clipped.
    pub y_range: Option<[f64; 2]>,
    /// Short notes written below the panel's x-axis label, outside the plot area.
    pub notes: Vec<String>,
    /// The smallest y span drawn (the y unit; 0: none): data spanning less
    /// (rounding noise about a constant) are drawn on a span of this size
    /// about their middle, and the panel says "constant".
    pub y_floor: f64,
}

/// Relative part of every panel's y floor: data spanning less than 1e-9 of
/// their largest magnitude are constant (f64 rounding leaves about 1e-16 of
/// it per operation, so 1e-9 is millions of roundings away; no quantity
/// the figures show varies that little on purpose).
pub const RELATIVE_Y_FLOOR: f64 = 1e-9;

/// The span `[y0, y1]` to draw `data` (its finite range) on with the
/// panel's absolute floor `floor`, and whether the data are constant (span
/// below `max(floor, RELATIVE_Y_FLOOR * max |y|)`).
fn floored_range(data: Option<[f64; 2]>, range: [f64; 2], floor: f64) -> ([f64; 2], bool) {
    let Some([a, b]) = data else {
        return (range, false);
    };
    let floor = floor.max(RELATIVE_Y_FLOOR * a.abs().max(b.abs()));
    if floor > 0.0 && b - a < floor {
        let mid = 0.5 * (a + b);
        ([mid - floor, mid + floor], true)
    } else {
        (range, false)
    }
}

/// A shaded x window common to every panel, with its legend label.
#[derive(Debug, Clone, PartialEq)]
pub struct Shade {
    /// Window start and end (the panels' x unit).
    pub x: [f64; 2],
    /// Legend label.
    pub label: String,
}

/// A figure: title, legend, panels on a grid of `columns` columns.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Figure {
    /// Title at the top.
    pub title: String,
    /// The shaded window, if any.
    pub shade: Option<Shade>,
    /// Panels, row-major.
    pub panels: Vec<Panel>,
    /// Grid columns (at least 1).
    pub columns: usize,
}

// Layout (px).
const MARGIN_LEFT: f64 = 84.0;
const MARGIN_RIGHT: f64 = 18.0;
const PANEL_TITLE_H: f64 = 22.0;
const AXIS_H: f64 = 42.0;
const FIGURE_TITLE_H: f64 = 34.0;
const LEGEND_ROW_H: f64 = 20.0;
const NOTE_ROW_H: f64 = 14.0;
/// Legend text width per character (em): DejaVu Sans averages about 0.6.
const LEGEND_CHAR_EM: f64 = 0.65;
const TARGET_TICKS: f64 = 5.0;
/// The font family of every figure (the one the PNG renderer ships).
pub(crate) const FONT: &str = "DejaVu Sans, Helvetica, Arial, sans-serif";

impl Figure {
    /// Plot-area size (px) of one panel for this figure's column count.
    fn plot_size(&self) -> (f64, f64) {
        if self.columns <= 1 {
            (720.0, 170.0)
        } else {
            (300.0, 150.0)
        }
    }

    /// Unique legend entries in first-seen order, with whether they are
    /// markers.
    fn legend(&self) -> Vec<(&str, &Style, bool)> {
        let mut entries: Vec<(&str, &Style, bool)> = Vec::new();
        for s in self.panels.iter().flat_map(|p| &p.series) {
            if !entries
                .iter()
                .any(|(l, st, m)| *l == s.label && **st == s.style && *m == s.markers)
            {
                entries.push((&s.label, &s.style, s.markers));
            }
        }
        entries
    }

    /// The figure as a standalone SVG document.
    pub fn to_svg(&self) -> String {
        let columns = self.columns.max(1);
        let rows = self.panels.len().div_ceil(columns).max(1);
        let (pw, ph) = self.plot_size();
        let cell_w = MARGIN_LEFT + pw + MARGIN_RIGHT;
        let note_rows = self.panels.iter().map(|p| p.notes.len()).max().unwrap_or(0);
        let cell_h = PANEL_TITLE_H + ph + AXIS_H + NOTE_ROW_H * note_rows as f64;
        let width = cell_w * columns as f64;

        // Legend entries laid out left to right, wrapping.
        let mut legend_items: Vec<(String, LegendMark)> = self
            .legend()
            .into_iter()
            .map(|(l, s, markers)| {
                let mark = if markers {
                    LegendMark::Marker(s.clone())
                } else {
                    LegendMark::Line(s.clone())
                };
                (l.to_string(), mark)
            })
            .collect();
        if let Some(shade) = &self.shade {
            legend_items.push((shade.label.clone(), LegendMark::Shade));
        }
        let mut legend_pos = Vec::new();
        let (mut lx, mut ly) = (MARGIN_LEFT, FIGURE_TITLE_H);
        for (label, _) in &legend_items {
            let w = 34.0 + LEGEND_CHAR_EM * 12.0 * label.chars().count() as f64 + 18.0;
            if lx + w > width - MARGIN_RIGHT && lx > MARGIN_LEFT {
                lx = MARGIN_LEFT;
                ly += LEGEND_ROW_H;
            }
            legend_pos.push((lx, ly));
            lx += w;
        }
        let legend_h = if legend_items.is_empty() {
            0.0
        } else {
            ly - FIGURE_TITLE_H + LEGEND_ROW_H + 4.0
        };
        let top = FIGURE_TITLE_H + legend_h;
        let height = top + cell_h * rows as f64;

        let mut s = String::new();
        let _ = writeln!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="{FONT}">"#
        );
        let _ = writeln!(
            s,
            r#"<rect x="0" y="0" width="{width:.0}" height="{height:.0}" fill="white"/>"#
        );
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="22" font-size="16" font-weight="bold" text-anchor="middle">{}</text>"#,
            width / 2.0,
            escape(&self.title)
        );
        for ((label, mark), (x, y)) in legend_items.iter().zip(&legend_pos) {
            let yc = y + LEGEND_ROW_H / 2.0;
            match mark {
                LegendMark::Line(st) => {
                    let _ = writeln!(
                        s,
                        r#"<line x1="{x:.1}" y1="{yc:.1}" x2="{:.1}" y2="{yc:.1}" {}/>"#,
                        x + 28.0,
                        stroke_attrs(st)
                    );
                }
                LegendMark::Marker(st) => {
                    let _ = writeln!(
                        s,
                        r#"<circle cx="{:.1}" cy="{yc:.1}" r="{MARKER_RADIUS_PX}" fill="{}"/>"#,
                        x + 14.0,
                        st.color
                    );
                }
                LegendMark::Shade => {
                    let _ = writeln!(
                        s,
                        r##"<rect x="{x:.1}" y="{:.1}" width="28" height="12" fill="#d9d9d9"/>"##,
                        yc - 6.0
                    );
                }
            }
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{:.1}" font-size="12">{}</text>"#,
                x + 34.0,
                yc + 4.0,
                escape(label)
            );
        }
        for (i, panel) in self.panels.iter().enumerate() {
            let (r, c) = (i / columns, i % columns);
            let ox = c as f64 * cell_w + MARGIN_LEFT;
            let oy = top + r as f64 * cell_h + PANEL_TITLE_H;
            self.write_panel(&mut s, i, panel, ox, oy, pw, ph);
        }
        s.push_str("</svg>\n");
        s
    }

    /// Draws one panel with its plot area at `(ox, oy)`, size `pw x ph` (px).
    #[allow(clippy::too_many_arguments)]
    fn write_panel(
        &self,
        s: &mut String,
        id: usize,
        panel: &Panel,
        ox: f64,
        oy: f64,
        pw: f64,
        ph: f64,
    ) {
        let [x0, x1] = nice_range(
            data_range(panel.series.iter().map(|se| se.x.as_slice())),
            false,
        );
        let y_data = data_range(panel.series.iter().map(|se| se.y.as_slice()));
        let range = match panel.y_range {
            Some(r) if r[0].is_finite() && r[1].is_finite() && r[1] > r[0] => r,
            _ => nice_range(y_data, true),
        };
        let ([y0, y1], constant) = floored_range(y_data, range, panel.y_floor);
        let px = |x: f64| ox + (x - x0) / (x1 - x0) * pw;
        let py = |y: f64| oy + ph - (y - y0) / (y1 - y0) * ph;

        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" font-size="13" font-weight="bold" text-anchor="middle">{}</text>"#,
            ox + pw / 2.0,
            oy - 7.0,
            if constant {
                escape(&format!("{} (constant)", panel.title))
            } else {
                escape(&panel.title)
            }
        );
        let _ = writeln!(
            s,
            r#"<clipPath id="clip{id}"><rect x="{ox:.1}" y="{oy:.1}" width="{pw:.1}" height="{ph:.1}"/></clipPath>"#
        );
        if let Some(shade) = &self.shade {
            let (a, b) = (px(shade.x[0].max(x0)), px(shade.x[1].min(x1)));
            if b > a {
                let _ = writeln!(
                    s,
                    r##"<rect x="{a:.1}" y="{oy:.1}" width="{:.1}" height="{ph:.1}" fill="#d9d9d9"/>"##,
                    b - a
                );
            }
        }
        // Grid, ticks and tick labels.
        for (v, label) in ticks(x0, x1) {
            let x = px(v);
            let _ = writeln!(
                s,
                r##"<line x1="{x:.1}" y1="{oy:.1}" x2="{x:.1}" y2="{:.1}" stroke="#eeeeee"/>"##,
                oy + ph
            );
            let _ = writeln!(
                s,
                r#"<text x="{x:.1}" y="{:.1}" font-size="10" text-anchor="middle">{}</text>"#,
                oy + ph + 14.0,
                escape(&label)
            );
        }
        for (v, label) in ticks(y0, y1) {
            let y = py(v);
            let _ = writeln!(
                s,
                r##"<line x1="{ox:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#eeeeee"/>"##,
                ox + pw
            );
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{:.1}" font-size="10" text-anchor="end">{}</text>"#,
                ox - 4.0,
                y + 3.5,
                escape(&label)
            );
        }
        let _ = writeln!(
            s,
            r#"<rect x="{ox:.1}" y="{oy:.1}" width="{pw:.1}" height="{ph:.1}" fill="none" stroke="black"/>"#
        );
        // Axis labels.
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" font-size="12" text-anchor="middle">{}</text>"#,
            ox + pw / 2.0,
            oy + ph + 32.0,
            escape(&panel.x_label)
        );
        let (lx, ly) = (ox - MARGIN_LEFT + 14.0, oy + ph / 2.0);
        let _ = writeln!(
            s,
            r#"<text x="{lx:.1}" y="{ly:.1}" font-size="12" text-anchor="middle" transform="rotate(-90 {lx:.1} {ly:.1})">{}</text>"#,
            escape(&panel.y_label)
        );
        // The lines.
        let _ = writeln!(s, r#"<g clip-path="url(#clip{id})" fill="none">"#);
        for se in &panel.series {
            if se.markers {
                for (&x, &y) in se.x.iter().zip(&se.y) {
                    if x.is_finite() && y.is_finite() {
                        let _ = writeln!(
                            s,
                            r#"<circle cx="{:.1}" cy="{:.1}" r="{MARKER_RADIUS_PX}" fill="{}"/>"#,
                            px(x),
                            py(y),
                            se.style.color
                        );
                    }
                }
                continue;
            }
            let d = path_data(se, pw, &px, &py);
            if !d.is_empty() {
                let _ = writeln!(s, r#"<path d="{d}" {}/>"#, stroke_attrs(&se.style));
            }
        }
        s.push_str("</g>\n");
        for (k, note) in panel.notes.iter().enumerate() {
            let _ = writeln!(
                s,
                r##"<text x="{ox:.1}" y="{:.1}" font-size="10" fill="#444444">{}</text>"##,
                oy + ph + AXIS_H + NOTE_ROW_H * k as f64 + 8.0,
                escape(note)
            );
        }
    }
}

/// Writes `figure` into `dir` as `NAME.svg` and `NAME.png` (the same
/// document rasterised, at least [`super::raster::MIN_PNG_SIZE_PX`]).
pub fn write_figure(figure: &Figure, dir: &Path, name: &str) -> std::io::Result<()> {
    super::raster::write_svg_and_png(dir, name, &figure.to_svg())
}

enum LegendMark {
    Line(Style),
    Marker(Style),
    Shade,
}

fn stroke_attrs(st: &Style) -> String {
    let mut a = format!(r#"stroke="{}" stroke-width="{}""#, st.color, st.width);
    if !st.dash.is_empty() {
        let _ = write!(a, r#" stroke-dasharray="{}""#, st.dash);
    }
    a
}

/// Escapes text for an SVG text node or attribute.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Smallest and largest finite value of the slices, if any.
pub fn data_range<'a>(slices: impl Iterator<Item = &'a [f64]>) -> Option<[f64; 2]> {
    let mut r: Option<[f64; 2]> = None;
    for &v in slices.flatten() {
        if v.is_finite() {
            r = Some(match r {
                None => [v, v],
                Some([a, b]) => [a.min(v), b.max(v)],
            });
        }
    }
    r
}

/// A drawable range from a data range: a degenerate or missing range is
/// widened; `pad` adds 5 % on both sides.
fn nice_range(r: Option<[f64; 2]>, pad: bool) -> [f64; 2] {
    let [a, b] = r.unwrap_or([0.0, 1.0]);
    let span = b - a;
    if span <= f64::EPSILON * a.abs().max(b.abs()).max(f64::MIN_POSITIVE) * 16.0 {
        let half = if a == 0.0 { 1.0 } else { a.abs() * 0.05 };
        return [a - half, b + half];
    }
    if pad {
        [a - 0.05 * span, b + 0.05 * span]
    } else {
        [a, b]
    }
}

/// Tick positions (1, 2 or 5 times a power of ten apart) and their labels.
fn ticks(lo: f64, hi: f64) -> Vec<(f64, String)> {
    let raw = (hi - lo) / TARGET_TICKS;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last)
        .map(|k| {
            let v = k as f64 * step;
            (v, format_tick(v, step))
        })
        .collect()
}

/// A tick label with as many digits as the step needs.
fn format_tick(v: f64, step: f64) -> String {
    if v == 0.0 || v.abs() < step * 1e-6 {
        return "0".into();
    }
    let big = v.abs().max(step);
    if !(1e-3..1e5).contains(&big) {
        // Mantissa digits enough to tell ticks apart.
        let digits = ((v.abs().log10().floor() - step.log10().floor()).max(0.0) as usize).min(6);
        format!("{v:.digits$e}")
    } else {
        let decimals = (-step.log10().floor()).max(0.0) as usize;
        format!("{v:.decimals$}")
    }
}

/// The SVG path of a series: min/max per horizontal pixel, horizontal runs
/// collapsed, breaks at non-finite values.
fn path_data(se: &Series, pw: f64, px: &dyn Fn(f64) -> f64, py: &dyn Fn(f64) -> f64) -> String {
    let buckets = pw.max(1.0);
    let mut pts: Vec<Option<(f64, f64)>> = Vec::new();
    let mut bucket: Option<(i64, usize, usize, usize, usize)> = None; // (id, first, min, max, last)
    let flush = |b: (i64, usize, usize, usize, usize), pts: &mut Vec<Option<(f64, f64)>>| {
        let (_, first, imin, imax, last) = b;
        let mut idx = vec![first, imin, imax, last];
        idx.sort_unstable();
        idx.dedup();
        pts.extend(idx.into_iter().map(|i| Some((px(se.x[i]), py(se.y[i])))));
    };
    let x_lo = px(se.x.first().copied().unwrap_or(0.0));
    for i in 0..se.x.len().min(se.y.len()) {
        let (x, y) = (se.x[i], se.y[i]);
        if !(x.is_finite() && y.is_finite()) {
            if let Some(b) = bucket.take() {
                flush(b, &mut pts);
            }
            pts.push(None);
            continue;
        }
        let id = ((px(x) - x_lo) / pw * buckets).floor() as i64;
        match &mut bucket {
            Some(b) if b.0 == id => {
                if y < se.y[b.2] {
                    b.2 = i;
                }
                if y > se.y[b.3] {
                    b.3 = i;
                }
                b.4 = i;
            }
            _ => {
                if let Some(b) = bucket.take() {
                    flush(b, &mut pts);
                }
                bucket = Some((id, i, i, i, i));
            }
        }
    }
    if let Some(b) = bucket.take() {
        flush(b, &mut pts);
    }

    // Rounded to 0.1 px; a point between two of the same height is dropped.
    let round = |v: f64| (v * 10.0).round() / 10.0;
    let pts: Vec<Option<(f64, f64)>> = pts
        .into_iter()
        .map(|p| p.map(|(x, y)| (round(x), round(y.clamp(-1e6, 1e6)))))
        .collect();
    let mut d = String::new();
    let mut pen_down = false;
    for k in 0..pts.len() {
        let Some((x, y)) = pts[k] else {
            pen_down = false;
            continue;
        };
        let prev = k.checked_sub(1).and_then(|j| pts[j]);
        let next = pts.get(k + 1).copied().flatten();
        if pen_down
            && let (Some(p), Some(n)) = (prev, next)
            && p.1 == y
            && n.1 == y
        {
            continue;
        }
        let _ = write!(d, "{}{x:.1},{y:.1}", if pen_down { " L" } else { " M" });
        pen_down = true;
    }
    d.trim_start().to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A one-panel figure of `y` against its index, with floor `floor`.
    fn one_panel(y: Vec<f64>, floor: f64) -> String {
        let x = (0..y.len()).map(|i| i as f64).collect();
        Figure {
            title: "t".into(),
            columns: 1,
            panels: vec![Panel {
                title: "Fz".into(),
                series: vec![Series {
                    label: "run".into(),
                    style: Style {
                        color: "black",
                        dash: "",
                        width: 1.0,
                    },
                    x,
                    y,
                    markers: false,
                }],
                y_floor: floor,
                ..Panel::default()
            }],
            ..Figure::default()
        }
        .to_svg()
    }

    #[test]
    fn rounding_noise_is_drawn_as_a_constant_on_the_floor() {
        let noise: Vec<f64> = (0..50).map(|i| 1e-12 * ((i * 7) % 5) as f64).collect();
        let svg = one_panel(noise.clone(), 1e-6);
        assert!(svg.contains("Fz (constant)"), "{svg}");
        // The ticks span the floor, not the noise.
        assert!(!svg.contains("e-12") && !svg.contains("e-13"), "{svg}");
        // Without a floor the noise fills the axis (as before).
        assert!(!one_panel(noise, 0.0).contains("(constant)"));
        // Real variation above the floor is drawn as data.
        let signal: Vec<f64> = (0..50).map(|i| 1e-3 * i as f64).collect();
        assert!(!one_panel(signal, 1e-6).contains("(constant)"));
        // The relative floor: 10 N with 1e-12 N of noise is constant too.
        let offset: Vec<f64> = (0..50).map(|i| 10.0 + 1e-12 * (i % 2) as f64).collect();
        assert!(one_panel(offset, 0.0).contains("(constant)"));
    }

    #[test]
    fn ticks_are_round_numbers_inside_the_range() {
        let t = ticks(-0.14, 0.1);
        let labels: Vec<&str> = t.iter().map(|(_, l)| l.as_str()).collect();
        assert_eq!(labels, ["-0.10", "-0.05", "0", "0.05", "0.10"]);
        assert!(t.iter().all(|(v, _)| (-0.14..=0.1).contains(v)));
    }

    #[test]
    fn tiny_and_huge_ticks_use_exponents() {
        assert_eq!(format_tick(2e-4, 1e-4), "2e-4");
        assert_eq!(format_tick(1.5e6, 5e5), "1.5e6");
        assert_eq!(format_tick(0.370002, 1e-6), "0.370002");
    }

    #[test]
    fn decimation_keeps_the_spike_and_collapses_flat_runs() {
        let n = 10_000;
        let x: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let mut y = vec![0.0; n];
        y[5000] = 1.0;
        let se = Series {
            label: "s".into(),
            style: Style {
                color: "black",
                dash: "",
                width: 1.0,
            },
            x,
            y,
            markers: false,
        };
        let px = |x: f64| x / (n - 1) as f64 * 100.0;
        let py = |y: f64| 100.0 - y * 100.0;
        let d = path_data(&se, 100.0, &px, &py);
        assert!(
            d.contains(",0.0"),
            "the spike's top (y = 1 -> 0 px) is drawn: {d}"
        );
        assert!(d.split(' ').count() < 20, "flat runs collapse: {d}");
    }

    #[test]
    fn text_is_escaped() {
        assert_eq!(escape("a < b & \"c\""), "a &lt; b &amp; &quot;c&quot;");
    }
}
