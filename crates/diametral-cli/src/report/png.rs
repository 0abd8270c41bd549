//! Every figure also as PNG, rendered in Rust from its SVG with `resvg` (no browser, no
//! system tool): [`PNG_SCALE`] pixels per SVG unit, on white, with the system's fonts (the
//! figures ask for DejaVu Sans, then Liberation Sans, Helvetica, Arial or any sans-serif).
//!
//! The bytes depend only on the SVG, the `resvg` version and the installed fonts, so
//! `simulate` and `diametral report DIR` write the same PNG on one machine. (No PDF: the
//! renderers at hand either need a browser or embed creation dates, so a PDF would not be
//! byte-reproducible.)

use std::sync::{Arc, OnceLock};

use anyhow::{Context, Result};
use resvg::tiny_skia::{Pixmap, Transform};
use resvg::usvg;

/// Pixels per SVG unit: the PNG has the SVG's size (1 keeps the rendering fast; the SVG
/// is the scalable original).
pub const PNG_SCALE: u32 = 1;

/// The system fonts, loaded once per process.
fn fonts() -> Arc<usvg::fontdb::Database> {
    static DB: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    DB.get_or_init(|| {
        let mut db = usvg::fontdb::Database::new();
        db.load_system_fonts();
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
