//! PNG from the figures' SVG, with a font shipped inside a crate.
//!
//! The SVG written by [`super::plot`] is rasterised by `resvg` (pure Rust,
//! single-threaded, so the bytes are the same on every run). Its text is
//! laid out with DejaVu Sans from the `dejavu` crate, loaded from bytes: no
//! system font is looked up, nothing needs installing, and the PNG shows
//! exactly the layout the SVG describes.

use std::sync::{Arc, LazyLock};

use resvg::tiny_skia::{Pixmap, Transform};
use resvg::usvg::{self, fontdb};

/// The smallest PNG written (width, height; px): a figure whose SVG is
/// smaller is scaled up to reach both.
pub const MIN_PNG_SIZE_PX: (u32, u32) = (800, 600);

/// Pixels per SVG px of the PNG (before the scale-up to [`MIN_PNG_SIZE_PX`]):
/// 1.5 makes the 10 px tick labels 15 px tall, readable on any screen.
const PNG_SCALE: f32 = 1.5;

/// The only fonts the rasteriser knows: DejaVu Sans regular and bold, also
/// the SVG's first `font-family` and the generic `sans-serif`.
static FONTS: LazyLock<Arc<fontdb::Database>> = LazyLock::new(|| {
    let mut db = fontdb::Database::new();
    db.load_font_data(dejavu::sans::regular().to_vec());
    db.load_font_data(dejavu::sans::bold().to_vec());
    db.set_sans_serif_family("DejaVu Sans");
    Arc::new(db)
});

/// Why a figure could not be rasterised.
#[derive(Debug, thiserror::Error)]
pub enum RasterError {
    /// The SVG does not parse.
    #[error("figure SVG: {0}")]
    Svg(#[from] usvg::Error),
    /// The pixel buffer cannot be allocated (size in px).
    #[error("figure PNG: cannot allocate {0} x {1} px")]
    Allocate(u32, u32),
    /// The PNG cannot be encoded.
    #[error("figure PNG: {0}")]
    Encode(String),
}

/// Renders an SVG document to PNG bytes, at least [`MIN_PNG_SIZE_PX`].
pub fn svg_to_png(svg: &str) -> Result<Vec<u8>, RasterError> {
    let options = usvg::Options {
        font_family: "DejaVu Sans".into(),
        fontdb: FONTS.clone(),
        ..usvg::Options::default()
    };
    let tree = usvg::Tree::from_str(svg, &options)?;
    let size = tree.size();
    let scale = PNG_SCALE
        .max(MIN_PNG_SIZE_PX.0 as f32 / size.width())
        .max(MIN_PNG_SIZE_PX.1 as f32 / size.height());
    let (w, h) = (
        (size.width() * scale).ceil() as u32,
        (size.height() * scale).ceil() as u32,
    );
    let mut pixmap = Pixmap::new(w, h).ok_or(RasterError::Allocate(w, h))?;
    resvg::render(
        &tree,
        Transform::from_scale(scale, scale),
        &mut pixmap.as_mut(),
    );
    pixmap
        .encode_png()
        .map_err(|e| RasterError::Encode(e.to_string()))
}

/// Writes `svg` as `dir/NAME.svg` and its rendering as `dir/NAME.png`
/// ([`svg_to_png`]): the one place a figure's two files are written.
pub fn write_svg_and_png(dir: &std::path::Path, name: &str, svg: &str) -> std::io::Result<()> {
    let png = svg_to_png(svg).map_err(std::io::Error::other)?;
    std::fs::write(dir.join(format!("{name}.svg")), svg)?;
    std::fs::write(dir.join(format!("{name}.png")), png)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pixels darker than this (of 255, red channel) count as ink.
    const INK_BELOW: u8 = 128;

    fn ink(svg: &str) -> (u32, u32, usize) {
        let pixmap = Pixmap::decode_png(&svg_to_png(svg).unwrap()).unwrap();
        let dark = pixmap
            .pixels()
            .iter()
            .filter(|p| p.red() < INK_BELOW)
            .count();
        (pixmap.width(), pixmap.height(), dark)
    }

    #[test]
    fn text_is_drawn_with_the_shipped_font_at_the_minimum_size() {
        let page = |body: &str| {
            format!(
                r#"<svg xmlns="http://www.w3.org/2000/svg" width="100" height="40" font-family="DejaVu Sans, Arial, sans-serif"><rect width="100" height="40" fill="white"/>{body}</svg>"#
            )
        };
        // No system font is ever loaded: the ink comes from DejaVu's bytes.
        let (w, h, dark) = ink(&page(r#"<text x="5" y="25" font-size="16">Fy (N)</text>"#));
        assert!(
            w >= MIN_PNG_SIZE_PX.0 && h >= MIN_PNG_SIZE_PX.1,
            "{w} x {h}"
        );
        assert!(dark > 0, "the text left no ink");
        let (_, _, blank) = ink(&page(""));
        assert_eq!(blank, 0);
    }

    #[test]
    fn rendering_is_deterministic() {
        let svg = r#"<svg xmlns="http://www.w3.org/2000/svg" width="900" height="700"><path d="M0,0 L900,700" stroke="black"/><text x="50" y="50" font-size="12">t (s)</text></svg>"#;
        assert_eq!(svg_to_png(svg).unwrap(), svg_to_png(svg).unwrap());
    }
}
