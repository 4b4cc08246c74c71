//! Its own test binary, not a module of `tests/it/`: an external harness.
//! It drives headless Chromium (WebGL rendered on the CPU by SwiftShader),
//! the heaviest child process of the suite, and is run alone by
//! `DYNIMP_UPDATE_DOCS=1 cargo test --release --test replay_opens_in_browser`
//! to regenerate docs/replay.md's picture (`docs/replay_tilted_wall_30.png`).
//!
//! replay.html opens in a real browser: headless Chromium (Debian's
//! package, WebGL through SwiftShader) loads the replays of the nominal run
//! and of the tilted wall from `file://`, offline, and screenshots them at
//! `#t=0.1` and `#t=0.7`. Checks: no console errors, the picture is not
//! blank, the two moments differ, and the wall shows its colour where it is.
//!
//! Console errors: Chromium's `--enable-logging=stderr` prints every console
//! message as an `INFO:CONSOLE` line. The page routes `console.error`,
//! uncaught exceptions and rejected promises to one marker, `REPLAY ERROR`,
//! and logs `REPLAY READY` once it has drawn; the test fails on any
//! `REPLAY ERROR` or `Uncaught` line and on a missing `REPLAY READY`.
//!
//! Without a browser the test is skipped with a message, except under
//! `CI=true`, where it fails. `DYNIMP_UPDATE_DOCS=1` also writes
//! `docs/replay_tilted_wall_30.png`, the tilted wall's replay at its first
//! frame in contact (the README's picture).

use std::path::{Path, PathBuf};
use std::process::Command;

/// Screenshot size (px).
const WIDTH: u32 = 1024;
const HEIGHT: u32 = 768;

/// The wall's colour in the page (`WALL_COLOR`, drawn unlit).
const WALL_RGB: [u8; 3] = [0x3d, 0x7f, 0xc9];

/// Per-channel tolerance on the wall's colour (antialiasing, dithering).
const COLOUR_TOLERANCE: i32 = 12;

/// A region (x0, y0, x1, y1 in px) of the default 3D view where the wall,
/// and neither the arm nor a panel, is in every screenshot: right of the
/// arm, above the pad, for both the nominal and the tilted wall.
const WALL_REGION: (u32, u32, u32, u32) = (600, 230, 640, 270);

/// Fraction of the wall region's pixels that must have the wall's colour.
const WALL_FRACTION: f64 = 0.9;

/// The browser, or why there is none.
fn chromium() -> Result<PathBuf, String> {
    if let Ok(p) = std::env::var("DYNIMP_CHROMIUM") {
        return Ok(PathBuf::from(p));
    }
    for p in ["/usr/bin/chromium", "/usr/bin/chromium-browser"] {
        if Path::new(p).is_file() {
            return Ok(PathBuf::from(p));
        }
    }
    Err(
        "no Chromium at /usr/bin/chromium (apt-get install chromium) and DYNIMP_CHROMIUM unset"
            .into(),
    )
}

struct Shot {
    pixels: Vec<u8>,
    /// The page's console lines.
    console: Vec<String>,
}

impl Shot {
    fn rgb(&self, x: u32, y: u32) -> [u8; 3] {
        let i = ((y * WIDTH + x) * 4) as usize;
        [self.pixels[i], self.pixels[i + 1], self.pixels[i + 2]]
    }
}

/// Opens `page#t=T` and screenshots it to `png`.
fn screenshot(browser: &Path, page: &Path, t: f64, png: &Path) -> Shot {
    let profile = png.with_extension("profile");
    let url = format!("file://{}#t={t}", page.canonicalize().unwrap().display());
    let started = std::time::Instant::now();
    let out = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--disable-gpu-sandbox",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            "--hide-scrollbars",
            "--enable-logging=stderr",
            "--v=0",
            "--virtual-time-budget=2000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--window-size={WIDTH},{HEIGHT}"))
        .arg(format!("--screenshot={}", png.display()))
        .arg(&url)
        .output()
        .expect("Chromium starts");
    let _ = std::fs::remove_dir_all(&profile);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let console: Vec<String> = stderr
        .lines()
        .filter(|l| l.contains(":CONSOLE"))
        .map(String::from)
        .collect();
    eprintln!(
        "{url}: {:.1} s; console:\n  {}",
        started.elapsed().as_secs_f64(),
        console.join("\n  ")
    );
    assert!(out.status.success(), "Chromium failed on {url}:\n{stderr}");
    let errors: Vec<&String> = console
        .iter()
        .filter(|l| l.contains("REPLAY ERROR") || l.contains("Uncaught"))
        .collect();
    assert!(errors.is_empty(), "console errors on {url}: {errors:#?}");
    assert!(
        console.iter().any(|l| l.contains("REPLAY READY")),
        "the page never said it was ready on {url}; console: {console:#?}"
    );
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(png).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(
        (info.width, info.height),
        (WIDTH, HEIGHT),
        "screenshot size"
    );
    let pixels = match info.color_type {
        png::ColorType::Rgba => buf[..info.buffer_size()].to_vec(),
        png::ColorType::Rgb => buf[..info.buffer_size()]
            .chunks(3)
            .flat_map(|c| [c[0], c[1], c[2], 255])
            .collect(),
        other => panic!("unexpected screenshot colour type {other:?}"),
    };
    Shot { pixels, console }
}

fn run(scenario: &str, out: &Path) {
    let status = Command::new(env!("CARGO_BIN_EXE_dynimp"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["run", scenario, "--quiet", "--no-plots", "--out"])
        .arg(out)
        .status()
        .unwrap();
    assert!(status.success(), "dynimp run {scenario} failed");
}

/// Pixels (of all) that differ from the background in any channel by more than 8.
fn non_background_fraction(shot: &Shot) -> f64 {
    let bg = shot.rgb(2, HEIGHT / 2);
    let n = shot
        .pixels
        .chunks(4)
        .filter(|p| (0..3).any(|c| (p[c] as i32 - bg[c] as i32).abs() > 8))
        .count();
    n as f64 / (WIDTH * HEIGHT) as f64
}

fn wall_fraction(shot: &Shot) -> f64 {
    let (x0, y0, x1, y1) = WALL_REGION;
    let mut hits = 0;
    for y in y0..y1 {
        for x in x0..x1 {
            let p = shot.rgb(x, y);
            if (0..3).all(|c| (p[c] as i32 - WALL_RGB[c] as i32).abs() <= COLOUR_TOLERANCE) {
                hits += 1;
            }
        }
    }
    hits as f64 / ((x1 - x0) * (y1 - y0)) as f64
}

#[test]
fn replays_open_in_headless_chromium() {
    let browser = match chromium() {
        Ok(b) => b,
        Err(why) if std::env::var("CI").as_deref() == Ok("true") => {
            panic!("CI=true and no browser: {why}")
        }
        Err(why) => {
            eprintln!("SKIPPED replays_open_in_headless_chromium: {why}");
            return;
        }
    };
    let base = std::env::temp_dir().join(format!("dynimp-replay-browser-{}", std::process::id()));
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for scenario in ["wipe_dynamic", "tilted_wall_30"] {
        let dir = base.join(scenario);
        run(&format!("scenarios/{scenario}.toml"), &dir);
        let page = dir.join("replay.html");
        let shots: Vec<Shot> = [0.1, 0.7]
            .iter()
            .map(|&t| screenshot(&browser, &page, t, &dir.join(format!("t{t}.png"))))
            .collect();
        for (shot, t) in shots.iter().zip([0.1, 0.7]) {
            let drawn = non_background_fraction(shot);
            assert!(
                drawn > 0.05,
                "{scenario} at t = {t}: blank ({drawn:.3} drawn)"
            );
            let wall = wall_fraction(shot);
            assert!(
                wall >= WALL_FRACTION,
                "{scenario} at t = {t}: only {wall:.2} of {WALL_REGION:?} has the wall's colour"
            );
            assert!(
                shot.console
                    .iter()
                    .any(|l| l.contains(&format!("t={t:.4}")))
            );
        }
        let changed = shots[0]
            .pixels
            .chunks(4)
            .zip(shots[1].pixels.chunks(4))
            .filter(|(a, b)| a != b)
            .count();
        assert!(
            changed > 500,
            "{scenario}: t = 0.1 and t = 0.7 look alike ({changed} pixels differ)"
        );
        if scenario == "tilted_wall_30" && std::env::var("DYNIMP_UPDATE_DOCS").as_deref() == Ok("1")
        {
            // The first frame in contact (the page shows the nearer frame's contact).
            let data =
                dynimp::report::replay::read_html_data(&std::fs::read_to_string(&page).unwrap())
                    .unwrap();
            let contact = data
                .frames
                .iter()
                .find(|f| f.n_contact > 0)
                .map_or(0.0, |f| f.t);
            let docs = root.join("docs/replay_tilted_wall_30.png");
            screenshot(&browser, &page, contact, &docs);
            eprintln!("wrote {} (t = {contact} s)", docs.display());
        }
    }
    // Curved and mesh surfaces are drawn as their own shapes, not as the
    // plane's square: the page builds each from the scene's `shape`, and the
    // surface's colour covers part of the picture.
    for (scenario, kind) in [
        ("surfaces/sphere", "sphere"),
        ("surfaces/cylinder_concave", "cylinder"),
        ("surfaces/mesh_panel", "mesh"),
        ("surfaces/obstacle_in_the_way", "box"),
    ] {
        let dir = base.join(scenario);
        run(&format!("scenarios/{scenario}.toml"), &dir);
        let page = dir.join("replay.html");
        let data = dynimp::report::replay::read_html_data(&std::fs::read_to_string(&page).unwrap())
            .unwrap();
        let shot = screenshot(&browser, &page, 0.4, &dir.join("t0.4.png"));
        let built = shot
            .console
            .iter()
            .find_map(|l| l.split("REPLAY SURFACES ").nth(1))
            .unwrap_or_else(|| panic!("{scenario}: no REPLAY SURFACES line"));
        // Chromium ends a console line with `", source: URL (LINE)`.
        let json = built.rsplit_once("\", source:").map_or(built, |(j, _)| j);
        let built: Vec<serde_json::Value> = serde_json::from_str(json)
            .unwrap_or_else(|e| panic!("{scenario}: REPLAY SURFACES {json}: {e}"));
        assert_eq!(built.len(), data.scene.surfaces.len(), "{scenario}");
        let drawn = built
            .iter()
            .find(|b| b["kind"] == kind)
            .unwrap_or_else(|| panic!("{scenario}: no {kind} drawn: {built:?}"));
        let vertices = drawn["vertices"].as_u64().unwrap();
        assert!(
            vertices > PLANE_VERTICES,
            "{scenario}: the {kind} has {vertices} vertices, no more than a square's"
        );
        if kind == "mesh" {
            let Some(dynimp::shape::Shape::Mesh(mesh)) = data
                .scene
                .surfaces
                .iter()
                .filter_map(|s| s.shape.as_ref())
                .find(|s| matches!(s, dynimp::shape::Shape::Mesh(_)))
            else {
                panic!("{scenario}: no mesh in the data");
            };
            assert!(vertices > 0 && !mesh.triangles.is_empty());
        }
        let colour = colour_fraction(&shot);
        assert!(
            colour >= MIN_SURFACE_FRACTION,
            "{scenario}: only {colour:.3} of the picture has the surfaces' colour"
        );
    }
    let _ = std::fs::remove_dir_all(&base);
}

/// A plane is drawn as a square: three.js's `PlaneGeometry` has 4 vertices.
const PLANE_VERTICES: u64 = 4;

/// Least fraction of the whole picture in the surfaces' colour for a
/// curved or mesh surface in the default view (a surface seen at all covers
/// several percent of the 1024 x 768 window; a blank or missing one none).
const MIN_SURFACE_FRACTION: f64 = 0.01;

/// Fraction of the whole picture within [`COLOUR_TOLERANCE`] of the
/// surfaces' colour.
fn colour_fraction(shot: &Shot) -> f64 {
    let hits = shot
        .pixels
        .chunks(4)
        .filter(|p| (0..3).all(|c| (p[c] as i32 - WALL_RGB[c] as i32).abs() <= COLOUR_TOLERANCE))
        .count();
    hits as f64 / (WIDTH * HEIGHT) as f64
}
