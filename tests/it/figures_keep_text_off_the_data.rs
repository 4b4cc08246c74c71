//! No text of any figure covers plotted data: every `<text>` element's box,
//! estimated from its font size and string length, lies outside every plot
//! area (the `<clipPath>` rectangle the data is drawn in), for every figure
//! that `dynimp run`, `compare` and `reproduce` write. A run writes at least
//! five figures, each as SVG and as a PNG of at least 800 x 600 px.

use std::path::{Path, PathBuf};

use dynimp::report::reproduce;
use dynimp::study::ReproduceOptions;
use quick_xml::Reader;
use quick_xml::events::{BytesStart, Event};

use crate::support::{self, temp_path as temp};

/// Width of one character (em) assumed for every text: wider than DejaVu
/// Sans's advances of digits (0.636 em), lower-case letters (at most 0.67 em
/// but for `m` and `w`) and the mean of mixed labels (about 0.6 em), so the
/// estimated box holds the rendered string.
const CHAR_WIDTH_EM: f64 = 0.7;
/// Height above the baseline (em): DejaVu Sans's ascender is 0.93 em.
const ASCENT_EM: f64 = 1.0;
/// Depth below the baseline (em): DejaVu Sans's descender is 0.24 em.
const DESCENT_EM: f64 = 0.3;

/// An axis-aligned box (px): x0 < x1, y0 < y1 (SVG y points down).
#[derive(Debug, Clone, Copy)]
struct Rect {
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
}

impl Rect {
    /// Whether the interiors of the boxes meet (touching edges do not).
    fn overlaps(&self, o: &Rect) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }
}

/// A `<text>` element: its content and estimated box.
#[derive(Debug)]
struct TextBox {
    text: String,
    rect: Rect,
}

fn attr(e: &BytesStart, key: &str) -> Option<String> {
    e.attributes()
        .map(|a| a.unwrap())
        .find(|a| a.key.as_ref() == key.as_bytes())
        .map(|a| a.unescape_value().unwrap().into_owned())
}

fn num(e: &BytesStart, key: &str) -> f64 {
    attr(e, key)
        .unwrap_or_else(|| panic!("<text> without {key}"))
        .parse()
        .unwrap()
}

/// The box of a text of `chars` characters at (x, y), rotated as its
/// `transform="rotate(a cx cy)"` says.
fn text_rect(e: &BytesStart, chars: usize) -> Rect {
    let (x, y, size) = (num(e, "x"), num(e, "y"), num(e, "font-size"));
    let w = chars as f64 * CHAR_WIDTH_EM * size;
    let x0 = match attr(e, "text-anchor").as_deref() {
        Some("middle") => x - w / 2.0,
        Some("end") => x - w,
        _ => x,
    };
    let r = Rect {
        x0,
        y0: y - ASCENT_EM * size,
        x1: x0 + w,
        y1: y + DESCENT_EM * size,
    };
    let Some(t) = attr(e, "transform") else {
        return r;
    };
    let args: Vec<f64> = t
        .trim_start_matches("rotate(")
        .trim_end_matches(')')
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect();
    let (a, cx, cy) = (args[0].to_radians(), args[1], args[2]);
    let corners = [(r.x0, r.y0), (r.x1, r.y0), (r.x0, r.y1), (r.x1, r.y1)].map(|(px, py)| {
        let (dx, dy) = (px - cx, py - cy);
        (
            cx + dx * a.cos() - dy * a.sin(),
            cy + dx * a.sin() + dy * a.cos(),
        )
    });
    Rect {
        x0: corners.iter().map(|c| c.0).fold(f64::INFINITY, f64::min),
        y0: corners.iter().map(|c| c.1).fold(f64::INFINITY, f64::min),
        x1: corners
            .iter()
            .map(|c| c.0)
            .fold(f64::NEG_INFINITY, f64::max),
        y1: corners
            .iter()
            .map(|c| c.1)
            .fold(f64::NEG_INFINITY, f64::max),
    }
}

/// The plot areas (the rectangles of the `<clipPath>`s) and the text boxes
/// of an SVG document.
fn boxes(svg: &str) -> (Vec<Rect>, Vec<TextBox>) {
    let mut reader = Reader::from_str(svg);
    let (mut areas, mut texts) = (Vec::new(), Vec::new());
    let mut in_clip = false;
    let mut open: Option<(BytesStart<'static>, String)> = None;
    loop {
        match reader.read_event().unwrap() {
            Event::Eof => break,
            Event::Start(e) if e.name().as_ref() == b"clipPath" => in_clip = true,
            Event::End(e) if e.name().as_ref() == b"clipPath" => in_clip = false,
            Event::Empty(e) if in_clip && e.name().as_ref() == b"rect" => {
                let (x, y) = (num(&e, "x"), num(&e, "y"));
                areas.push(Rect {
                    x0: x,
                    y0: y,
                    x1: x + num(&e, "width"),
                    y1: y + num(&e, "height"),
                });
            }
            Event::Start(e) if e.name().as_ref() == b"text" => {
                open = Some((e.into_owned(), String::new()));
            }
            Event::Text(t) => {
                if let Some((_, s)) = &mut open {
                    s.push_str(&t.decode().unwrap());
                }
            }
            Event::GeneralRef(r) => {
                if let Some((_, s)) = &mut open {
                    let entity = format!("&{};", String::from_utf8(r.to_vec()).unwrap());
                    s.push_str(&quick_xml::escape::unescape(&entity).unwrap());
                }
            }
            Event::End(e) if e.name().as_ref() == b"text" => {
                let (start, text) = open.take().unwrap();
                let rect = text_rect(&start, text.chars().count());
                texts.push(TextBox { text, rect });
            }
            _ => {}
        }
    }
    (areas, texts)
}

/// Every text that covers a plot area, as messages.
fn overlaps(svg: &str) -> Vec<String> {
    let (areas, texts) = boxes(svg);
    let mut found = Vec::new();
    for t in &texts {
        for a in &areas {
            if t.rect.overlaps(a) {
                found.push(format!(
                    "'{}' {:?} covers plot area {:?}",
                    t.text, t.rect, a
                ));
            }
        }
    }
    found
}

/// Checks every SVG under `dir` (recursively) and returns their paths.
fn check_folder(dir: &Path) -> Vec<PathBuf> {
    let mut svgs = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "svg") {
                svgs.push(p);
            }
        }
    }
    svgs.sort();
    for p in &svgs {
        let svg = std::fs::read_to_string(p).unwrap();
        let (areas, texts) = boxes(&svg);
        assert!(!areas.is_empty(), "{}: no plot area", p.display());
        assert!(!texts.is_empty(), "{}: no text", p.display());
        let bad = overlaps(&svg);
        assert!(bad.is_empty(), "{}:\n{}", p.display(), bad.join("\n"));
    }
    svgs
}

/// (width, height) of a PNG file, px.
fn png_size(path: &Path) -> (u32, u32) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let info = decoder.read_info().unwrap();
    (info.info().width, info.info().height)
}

fn dynimp(args: &[&str]) {
    let out = support::dynimp().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "dynimp {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn the_check_finds_a_label_inside_a_plot_area() {
    let svg = r#"<svg xmlns="http://www.w3.org/2000/svg">
<clipPath id="c"><rect x="100" y="100" width="200" height="100"/></clipPath>
<text x="60" y="150" font-size="10" text-anchor="end">left of it</text>
<text x="200" y="95" font-size="10" text-anchor="middle">above it</text>
<text x="-40" y="150" font-size="12" transform="rotate(-90 -40 150)">rotated, left</text>
<text x="290" y="104" font-size="10" text-anchor="end">clipped; whole run</text>
<text x="96" y="150" font-size="10">starts just left</text>
</svg>"#;
    let bad = overlaps(svg);
    assert_eq!(bad.len(), 2, "{bad:?}");
    assert!(bad[0].starts_with("'clipped; whole run'"), "{bad:?}");
    assert!(bad[1].starts_with("'starts just left'"), "{bad:?}");
}

#[test]
fn a_run_writes_five_svg_and_png_figures_with_text_off_the_data() {
    let out = temp("figures-run");
    let out_s = out.to_str().unwrap();
    // A noisy sensor: the force and moment figures show its reading too.
    dynimp(&[
        "run",
        "wipe_dynamic",
        "--quiet",
        "--no-replay",
        "--out",
        out_s,
        "--set",
        "contact.sensor.noise_force_std_n=0.2",
    ]);
    let svgs = check_folder(&out);
    assert!(svgs.len() >= 5, "{svgs:?}");
    for svg in &svgs {
        let png = svg.with_extension("png");
        let (w, h) = png_size(&png);
        assert!(w >= 800 && h >= 600, "{}: {w} x {h} px", png.display());
    }
    let force = std::fs::read_to_string(out.join("force.svg")).unwrap();
    assert!(force.contains(">wipe_dynamic, sensor reading<"));
    for name in ["joints", "torques", "contact"] {
        assert!(out.join(format!("{name}.svg")).exists(), "{name}.svg");
    }
    let torques = std::fs::read_to_string(out.join("torques.svg")).unwrap();
    for label in [
        ">wipe_dynamic, commanded<",
        ">wipe_dynamic, applied<",
        ">effort limit<",
    ] {
        assert!(torques.contains(label), "torques: {label}");
    }
    // Words in the legends, never a scenario key.
    for svg in &svgs {
        let text = std::fs::read_to_string(svg).unwrap();
        assert!(!text.contains("metrics."), "{}", svg.display());
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn compare_figures_keep_text_off_the_data() {
    let out = temp("figures-compare");
    dynimp(&[
        "compare",
        "wipe_dynamic",
        "tuned/wipe_dynamic",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
        "--set",
        "task.duration_s=1.5",
    ]);
    assert!(check_folder(&out).len() >= 5);
    let _ = std::fs::remove_dir_all(&out);
}

/// Horizon of the shortened reproduction (s): past the cases' 0.05 s
/// transient, within every case's duration.
const REPRODUCE_HORIZON_S: f64 = 0.25;

#[test]
fn reproduce_figures_keep_text_off_the_data_and_runs_write_none() {
    let dir = temp("figures-reproduce");
    let cases = reproduce::load_cases(&support::repo().join("scenarios")).unwrap();
    let options = ReproduceOptions {
        horizon_s: Some(REPRODUCE_HORIZON_S),
        ..ReproduceOptions::default()
    };
    let result = dynimp::study::reproduce(&cases, &options).unwrap();
    reproduce::write_reproduction(&dir, &result).unwrap();
    let svgs = check_folder(&dir);
    // The kinds the paper shows for each case (the nominal five, two for
    // every other case), in both configurations.
    let expected: usize = cases
        .iter()
        .map(|c| {
            let mut kinds: Vec<_> = c.spec.figures.iter().map(|f| f.kind).collect();
            kinds.dedup();
            kinds.len()
        })
        .sum();
    assert_eq!(svgs.len(), expected, "{svgs:?}");
    // The figures are the cases' (`<case>/<figure>.svg`, the tuned
    // configuration's under `tuned/`), none per run.
    for svg in &svgs {
        let rel = svg.strip_prefix(&dir).unwrap();
        let depth = rel.components().count();
        let case_depth = if rel.starts_with("tuned") { 3 } else { 2 };
        assert_eq!(depth, case_depth, "{}", svg.display());
        assert!(svg.with_extension("png").exists(), "{}", svg.display());
    }
    let _ = std::fs::remove_dir_all(&dir);
}
