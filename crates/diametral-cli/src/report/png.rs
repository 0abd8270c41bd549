//! Every figure also as PNG, rendered in Rust from its SVG with `resvg` (no browser, no
//! system tool): [`PNG_SCALE`] pixels per SVG unit, on white.
//!
//! The text is set in DejaVu Sans (regular and bold), embedded in the binary
//! (`assets/fonts`, the Bitstream Vera licence in `LICENSE-DejaVu`); no system font is
//! loaded, so the bytes depend only on the SVG and the `resvg` version: the same on every
//! machine, with or without fonts installed. (No PDF: the renderers at hand either need a
//! browser or embed creation dates, so a PDF would not be byte-reproducible.)

use std::sync::{Arc, OnceLock};

use anyhow::{Context, Result};
use resvg::tiny_skia::{Pixmap, Transform};
use resvg::usvg;

/// Pixels per SVG unit: the PNG has the SVG's size (1 keeps the rendering fast; the SVG
/// is the scalable original).
pub const PNG_SCALE: u32 = 1;

/// The embedded faces: DejaVu Sans regular and bold.
const FACES: [&[u8]; 2] = [
    include_bytes!("../../assets/fonts/DejaVuSans.ttf"),
    include_bytes!("../../assets/fonts/DejaVuSans-Bold.ttf"),
];

/// The embedded fonts, loaded once per process: the figures' font list (DejaVu Sans first,
/// see `style::FONT`) and the generic sans-serif resolve to DejaVu Sans.
fn fonts() -> Arc<usvg::fontdb::Database> {
    static DB: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    DB.get_or_init(|| {
        let mut db = usvg::fontdb::Database::new();
        for face in FACES {
            db.load_font_data(face.to_vec());
        }
        db.set_sans_serif_family("DejaVu Sans");
        Arc::new(db)
    })
    .clone()
}

/// The PNG of `svg` at [`PNG_SCALE`] pixels per unit, white background.
pub fn svg_to_png(svg: &str) -> Result<Vec<u8>> {
    let opt = usvg::Options {
        fontdb: fonts(),
        ..usvg::Options::default()
    };
    let tree = usvg::Tree::from_str(svg, &opt).context("cannot parse the figure's SVG")?;
    let size = tree.size().to_int_size();
    let (w, h) = (size.width() * PNG_SCALE, size.height() * PNG_SCALE);
    let mut pixmap = Pixmap::new(w, h).context("figure too large for a PNG")?;
    pixmap.fill(resvg::tiny_skia::Color::WHITE);
    let s = PNG_SCALE as f32;
    resvg::render(&tree, Transform::from_scale(s, s), &mut pixmap.as_mut());
    pixmap.encode_png().context("cannot encode the PNG")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Only the embedded faces are loaded (no system font can change the bytes), and text
    /// in the figures' font list, regular and bold, is drawn with them.
    #[test]
    fn text_is_set_in_the_embedded_fonts_only() {
        let db = fonts();
        let families: Vec<String> = db
            .faces()
            .flat_map(|f| f.families.iter().map(|(name, _)| name.clone()))
            .collect();
        assert_eq!(db.len(), 2, "{families:?}");
        assert!(families.iter().all(|f| f == "DejaVu Sans"), "{families:?}");
        let ink = |family: &str, weight: &str| {
            let svg = format!(
                "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"120\" height=\"40\">\
                 <text x=\"5\" y=\"30\" font-family=\"{family}\" font-weight=\"{weight}\" \
                 font-size=\"24\">Fig 7</text></svg>"
            );
            let png = svg_to_png(&svg).unwrap();
            let img = Pixmap::decode_png(&png).unwrap();
            img.pixels().iter().filter(|p| p.red() < 128).count()
        };
        // The figures' font list, and the generic family alone.
        for family in [super::super::style::FONT, "sans-serif"] {
            let (regular, bold) = (ink(family, "normal"), ink(family, "bold"));
            assert!(regular > 50, "{family}: {regular} dark pixels");
            // The bold face is found and used: its strokes are heavier.
            assert!(
                bold > regular + regular / 5,
                "{family}: bold {bold}, regular {regular}"
            );
        }
        // Without any font the same text leaves the image blank (the check can fail).
        let empty = usvg::Options {
            fontdb: Arc::new(usvg::fontdb::Database::new()),
            ..usvg::Options::default()
        };
        let svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"120\" height=\"40\">\
                   <text x=\"5\" y=\"30\" font-size=\"24\">Fig 7</text></svg>";
        let tree = usvg::Tree::from_str(svg, &empty).unwrap();
        let mut pixmap = Pixmap::new(120, 40).unwrap();
        pixmap.fill(resvg::tiny_skia::Color::WHITE);
        resvg::render(&tree, Transform::identity(), &mut pixmap.as_mut());
        assert!(pixmap.pixels().iter().all(|p| p.red() == 255));
    }
}
