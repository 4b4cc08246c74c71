//! `DIR/maps/`: for each headline metric, a line plot over each numeric
//! swept key and a heatmap over each pair of swept keys with few values,
//! the other keys aggregated by their worst case (said in the figure), and
//! every value or cell where a run failed or is unhealthy marked.

use std::path::Path;

use toml::Value;

use super::heatmap::Heatmap;
use super::plan::Plan;
use super::results::{HEADLINE, Row, Worse, value_text};
use crate::report::plot::{Figure, Panel, Series, Style};

/// Most distinct values of a key drawn as a heatmap axis (a random key has
/// a value per sample and gets a line plot only).
pub const MAX_HEATMAP_VALUES: usize = 30;
/// A numeric key whose values span at least this ratio is plotted against
/// log10 of its value.
const LOG_AXIS_RATIO: f64 = 100.0;

/// One swept dimension: the bases (when there are several) or a key, with
/// each row's value.
pub struct Dimension {
    /// `base`, or the dotted key.
    pub name: String,
    /// The value of each row.
    pub values: Vec<Value>,
    /// Drawn from `[random]`: a value per sample, so plotted as points, not
    /// as a line through them.
    pub sampled: bool,
}

impl Dimension {
    /// The distinct values, in first-seen order (canonical order).
    pub fn distinct(&self) -> Vec<&Value> {
        let mut out: Vec<&Value> = Vec::new();
        for v in &self.values {
            if !out.contains(&v) {
                out.push(v);
            }
        }
        out
    }
}

/// The sweep's dimensions: `base` when there are several bases, then every key.
pub fn dimensions(plan: &Plan, rows: &[Row]) -> Vec<Dimension> {
    let mut dims = Vec::new();
    if plan.bases.len() > 1 {
        dims.push(Dimension {
            name: "base".into(),
            values: rows.iter().map(|r| Value::String(r.base.clone())).collect(),
            sampled: false,
        });
    }
    for (i, key) in plan.keys.iter().enumerate() {
        dims.push(Dimension {
            name: key.clone(),
            values: rows.iter().map(|r| r.values[i].clone()).collect(),
            sampled: i >= plan.grid_keys,
        });
    }
    dims
}

/// A number as f64.
pub fn as_number(v: &Value) -> Option<f64> {
    match v {
        Value::Float(f) => Some(*f),
        Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// The worst of `values` for a metric that gets worse `worse`.
fn worst(values: impl Iterator<Item = f64>, worse: Worse) -> Option<f64> {
    values.filter(|v| v.is_finite()).reduce(|a, b| match worse {
        Worse::Higher => a.max(b),
        Worse::Lower => a.min(b),
    })
}

/// The worst value of metric `m` over the rows `members`, and whether any
/// of them failed or is unhealthy.
fn aggregate(rows: &[Row], members: &[usize], m: usize) -> (Option<f64>, bool) {
    let value = worst(
        members.iter().filter_map(|&i| rows[i].metrics[m]),
        HEADLINE[m].2,
    );
    (value, members.iter().any(|&i| !rows[i].is_good()))
}

/// `worst case over KEYS` for a map over `shown`, or nothing when no other
/// dimension varies.
fn aggregation_note(dims: &[Dimension], shown: &[usize], each: &str) -> Option<String> {
    let others: Vec<&str> = dims
        .iter()
        .enumerate()
        .filter(|(i, d)| !shown.contains(i) && d.distinct().len() > 1)
        .map(|(_, d)| d.name.as_str())
        .collect();
    (!others.is_empty()).then(|| format!("each {each}: the worst case over {}", others.join(", ")))
}

const LINE: Style = Style {
    color: "#1f77b4",
    dash: "",
    width: 1.6,
};
const BAD: Style = Style {
    color: "#d62728",
    dash: "",
    width: 5.0,
};

/// The line plot of metric `m` over dimension `d` (numeric), if it has two
/// values or more.
fn line_plot(dims: &[Dimension], d: usize, rows: &[Row], m: usize) -> Option<Figure> {
    let dim = &dims[d];
    let mut xs: Vec<f64> = dim.values.iter().filter_map(as_number).collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    if xs.len() < 2 || xs.len() != dim.distinct().len() {
        return None;
    }
    let log = xs[0] > 0.0 && xs[xs.len() - 1] / xs[0] >= LOG_AXIS_RATIO;
    let axis = |x: f64| if log { x.log10() } else { x };
    let (mut line, mut bad) = (
        Series {
            label: if dim.sampled {
                "worst case at a sample".into()
            } else {
                "worst case".into()
            },
            style: LINE,
            x: Vec::new(),
            y: Vec::new(),
            markers: dim.sampled,
        },
        Series {
            label: "a run here failed or is unhealthy".into(),
            style: BAD,
            x: Vec::new(),
            y: Vec::new(),
            markers: false,
        },
    );
    let half_bar = (axis(xs[xs.len() - 1]) - axis(xs[0])) / 100.0;
    for &x in &xs {
        let members: Vec<usize> = (0..rows.len())
            .filter(|&i| as_number(&dim.values[i]) == Some(x))
            .collect();
        let (y, unhealthy) = aggregate(rows, &members, m);
        let (ax, ay) = (axis(x), y.unwrap_or(f64::NAN));
        line.x.push(ax);
        line.y.push(ay);
        if unhealthy {
            bad.x.extend([ax - half_bar, ax + half_bar, f64::NAN]);
            bad.y.extend([ay, ay, f64::NAN]);
        }
    }
    let metric = HEADLINE[m].0;
    let mut notes: Vec<String> = aggregation_note(dims, &[d], "point").into_iter().collect();
    if bad.x.is_empty() {
        notes.push("every run healthy".into());
    }
    let mut series = vec![line];
    if !bad.x.is_empty() {
        series.push(bad);
    }
    Some(Figure {
        title: format!("{metric} over {}", dim.name),
        shade: None,
        panels: vec![Panel {
            title: String::new(),
            x_label: if log {
                format!("log10 {}", dim.name)
            } else {
                dim.name.clone()
            },
            y_label: metric.to_string(),
            series,
            y_range: None,
            notes,
            y_floor: 0.0,
        }],
        columns: 1,
    })
}

/// The heatmap of metric `m` over dimensions `dy` (rows) and `dx` (columns).
fn heatmap(dims: &[Dimension], dy: usize, dx: usize, rows: &[Row], m: usize) -> Heatmap {
    let (ys, xs) = (dims[dy].distinct(), dims[dx].distinct());
    let mut values = Vec::new();
    let mut marked = Vec::new();
    for y in &ys {
        let (mut vrow, mut mrow) = (Vec::new(), Vec::new());
        for x in &xs {
            let members: Vec<usize> = (0..rows.len())
                .filter(|&i| dims[dy].values[i] == **y && dims[dx].values[i] == **x)
                .collect();
            let (v, bad) = aggregate(rows, &members, m);
            vrow.push(v);
            mrow.push(bad);
        }
        values.push(vrow);
        marked.push(mrow);
    }
    let mut notes: Vec<String> = aggregation_note(dims, &[dy, dx], "cell")
        .into_iter()
        .collect();
    notes.push(
        "a red-framed cell (a cross in its corner) holds a failed or unhealthy run; grey: no value"
            .into(),
    );
    Heatmap {
        title: format!(
            "{} over {} and {}",
            HEADLINE[m].0, dims[dy].name, dims[dx].name
        ),
        x_label: dims[dx].name.clone(),
        y_label: dims[dy].name.clone(),
        x_ticks: xs.iter().map(|v| tick_text(v)).collect(),
        y_ticks: ys.iter().map(|v| tick_text(v)).collect(),
        values,
        marked,
        notes,
    }
}

/// A swept value as a short tick label, so neighbouring labels fit their
/// cells: a one-key table as its value (`{ mode = "none" }` is `none`), a
/// larger table as its `key=value` pairs without quotes or spaces; anything
/// else as the results table writes it.
fn tick_text(v: &toml::Value) -> String {
    match v {
        toml::Value::Table(t) if t.len() == 1 => t.values().map(value_text).collect(),
        toml::Value::Table(t) => t
            .iter()
            .map(|(k, v)| format!("{k}={}", value_text(v)))
            .collect::<Vec<_>>()
            .join(","),
        v => value_text(v),
    }
}

/// Writes a map's files `dir/STEM.svg` and `dir/STEM.png` (the figures'
/// renderer, [`crate::report::raster`]). The one place a map is written.
pub fn write_figure_files(dir: &Path, stem: &str, svg: &str) -> std::io::Result<()> {
    crate::report::raster::write_svg_and_png(dir, stem, svg)
}

/// Writes every map of the study into `dir`.
pub fn write_maps(dir: &Path, plan: &Plan, rows: &[Row]) -> std::io::Result<()> {
    let dims = dimensions(plan, rows);
    for (m, (metric, _, _)) in HEADLINE.iter().enumerate() {
        for d in 0..dims.len() {
            if let Some(figure) = line_plot(&dims, d, rows, m) {
                write_figure_files(
                    dir,
                    &format!("{metric}__{}", dims[d].name),
                    &figure.to_svg(),
                )?;
            }
        }
        let small: Vec<usize> = (0..dims.len())
            .filter(|&d| (2..=MAX_HEATMAP_VALUES).contains(&dims[d].distinct().len()))
            .collect();
        for (a, &dy) in small.iter().enumerate() {
            for &dx in &small[a + 1..] {
                let map = heatmap(&dims, dy, dx, rows, m);
                let stem = format!("{metric}__{}__{}", dims[dy].name, dims[dx].name);
                write_figure_files(dir, &stem, &map.to_svg())?;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(x: f64, metric: f64) -> Row {
        Row {
            run_id: String::new(),
            base: "b".into(),
            values: vec![Value::Float(x)],
            status: crate::report::RunStatus::Ok,
            healthy: Some(true),
            problems: Vec::new(),
            metrics: vec![Some(metric); HEADLINE.len()],
        }
    }

    /// The line plot's SVG of one dimension (`sampled` or a grid key).
    fn plot(sampled: bool) -> String {
        let rows: Vec<Row> = [(0.3, 1.0), (0.1, 2.0), (0.7, 1.5), (0.5, 3.0)]
            .iter()
            .map(|&(x, m)| row(x, m))
            .collect();
        let dims = vec![Dimension {
            name: "wall.motion.frequency_hz".into(),
            values: rows.iter().map(|r| r.values[0].clone()).collect(),
            sampled,
        }];
        line_plot(&dims, 0, &rows, 0).unwrap().to_svg()
    }

    #[test]
    fn a_sampled_key_is_drawn_as_points_and_a_grid_key_as_a_line() {
        let sampled = plot(true);
        // One marker per sample, plus the legend's; no line joins them.
        assert_eq!(sampled.matches("<circle ").count(), 4 + 1, "{sampled}");
        assert!(!sampled.contains(r##"stroke="#1f77b4""##), "{sampled}");
        let grid = plot(false);
        assert_eq!(grid.matches("<circle ").count(), 0);
        assert!(grid.contains(r##"stroke="#1f77b4""##));
    }
}
