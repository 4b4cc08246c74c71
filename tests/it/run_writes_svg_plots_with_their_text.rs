//! `dynimp run` writes its five figures as well-formed SVG whose titles,
//! axis labels and legend are `<text>` elements (rendered by the viewer, so
//! no font is needed on the machine), and `--no-plots` skips them.

use std::path::Path;

use quick_xml::Reader;
use quick_xml::events::Event;

use crate::support::{self, temp_path as temp};

const FIGURES: [&str; 5] = ["position", "posture", "force", "moment", "impedance"];

/// The texts a figure must show: its axis labels with units.
fn expected_labels(figure: &str) -> &'static [&'static str] {
    match figure {
        "position" => &["x (m)", "y (m)", "z (m)"],
        "posture" => &["roll (deg)", "pitch (deg)", "yaw (deg)"],
        "force" => &["Fx (N)", "Fy (N)", "Fz (N)"],
        "moment" => &["Mx (N m)", "My (N m)", "Mz (N m)"],
        // wipe_dynamic: force control on y, moment control about x and z.
        _ => &[
            "K_y (N/m)",
            "K_roll (N m/rad)",
            "K_yaw (N m/rad)",
            "C_y (N s/m)",
            "C_roll (N m s/rad)",
            "M_y (kg)",
            "M_yaw (kg m^2)",
        ],
    }
}

/// Parses a whole SVG document (failing on any malformed XML) and returns
/// the root element's name, its `xmlns`, and the content of every `<text>`.
fn parse_svg(path: &Path) -> (String, String, Vec<String>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut reader = Reader::from_str(&text);
    let (mut root, mut xmlns) = (String::new(), String::new());
    let mut texts = Vec::new();
    let mut in_text = false;
    loop {
        match reader.read_event() {
            Err(e) => panic!("{}: not well-formed XML: {e}", path.display()),
            Ok(Event::Eof) => break,
            Ok(Event::Start(e)) => {
                let name = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
                if root.is_empty() {
                    root = name.clone();
                    for a in e.attributes() {
                        let a = a.unwrap();
                        if a.key.as_ref() == b"xmlns" {
                            xmlns = a.unescape_value().unwrap().into_owned();
                        }
                    }
                }
                if name == "text" {
                    in_text = true;
                    texts.push(String::new());
                }
            }
            Ok(Event::End(e)) => {
                if e.name().as_ref() == b"text" {
                    in_text = false;
                }
            }
            Ok(Event::Text(t)) if in_text => {
                texts.last_mut().unwrap().push_str(&t.decode().unwrap());
            }
            Ok(Event::GeneralRef(r)) if in_text => {
                let entity = format!("&{};", String::from_utf8(r.to_vec()).unwrap());
                texts
                    .last_mut()
                    .unwrap()
                    .push_str(&quick_xml::escape::unescape(&entity).unwrap());
            }
            Ok(_) => {}
        }
    }
    (root, xmlns, texts)
}

fn run(out: &Path, extra: &[&str]) {
    let status = support::dynimp()
        .args(["run", "scenarios/wipe_dynamic.toml", "--quiet", "--out"])
        .arg(out)
        .args(extra)
        .status()
        .unwrap();
    assert!(status.success());
}

#[test]
fn every_figure_is_valid_svg_with_title_labels_and_legend() {
    let out = temp("plots");
    run(&out, &[]);
    for figure in FIGURES {
        let path = out.join(format!("{figure}.svg"));
        let raw = std::fs::read_to_string(&path).unwrap();
        let (root, xmlns, texts) = parse_svg(&path);
        assert_eq!(root, "svg", "{figure}: root element");
        assert_eq!(xmlns, "http://www.w3.org/2000/svg", "{figure}: namespace");
        // Nothing that needs a font file or an embedded raster.
        assert!(!raw.contains("@font-face") && !raw.contains("<image"));
        assert!(
            texts.contains(&format!("wipe_dynamic: {figure}")),
            "{figure}: the title names the scenario: {texts:?}"
        );
        assert!(texts.iter().any(|t| t == "t (s)"), "{figure}: time axis");
        for label in expected_labels(figure) {
            assert!(
                texts.iter().any(|t| t == label),
                "{figure}: axis label {label} missing from {texts:?}"
            );
        }
        assert!(
            texts.iter().any(|t| t == "wipe_dynamic"),
            "{figure}: legend entry of the run"
        );
        assert!(
            texts.iter().any(|t| t.starts_with("transient")),
            "{figure}: legend entry of the shaded transient"
        );
        if figure != "impedance" {
            assert!(
                texts.iter().any(|t| t == "reference"),
                "{figure}: reference"
            );
        }
        // The shaded window is drawn.
        assert!(
            raw.contains(r##"fill="#d9d9d9""##),
            "{figure}: shaded transient"
        );
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn no_plots_writes_the_run_files_only() {
    let out = temp("no-plots");
    run(&out, &["--no-plots", "--no-replay", "--trace-every", "100"]);
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            dynimp::report::OUTPUT_MARKER,
            "robot.urdf",
            "scenario.resolved.toml",
            "summary.json",
            "trace.columns.json",
            "trace.csv"
        ]
    );
    let _ = std::fs::remove_dir_all(&out);
}
