//! The figure toolkit: PNG figures drawn with `plotters` on its bitmap backend into memory
//! ([`Figure`]) and written through the one atomic writer, [`crate::AtomicFile`]
//! ([`write_png`]). It knows no experiment: each experiment's result draws itself by
//! implementing [`Draw`], with the toolkit's panels, markers, legends, titles and colour bars.
//!
//! Text is rendered by plotters' pure-Rust `ab_glyph` path with the DejaVu Sans font embedded
//! from the `dejavu` crate (crates.io, the DejaVu fonts' own free licence), registered once
//! from bytes: no system fonts and no fontconfig are needed, so figures draw the same on a
//! fresh machine or CI.

pub(crate) mod plot;

use crate::output::{AtomicFile, OutputError};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::Path;
use std::sync::Once;

/// A result that draws its figure (the hook every experiment's result implements in its own
/// folder; the command line and the library's writers require it).
pub trait Draw {
    /// The figure.
    fn figure(&self) -> Result<Figure, FigureError>;
}

/// A figure drawn in memory: 8-bit RGB pixels, row by row from the top.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `3 · width · height` bytes.
    pub rgb: Vec<u8>,
}

/// A figure that could not be drawn or written.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// Plotting failed.
    #[error("drawing the figure failed")]
    Draw(#[source] Box<dyn std::error::Error + Send + Sync>),
    /// The output path cannot hold a PNG.
    #[error("cannot write a figure to {}: figures are PNG files, so the name must end in .png", .0.display())]
    NotPng(std::path::PathBuf),
    /// Encoding the PNG failed.
    #[error("encoding the PNG failed")]
    Encode(#[from] png::EncodingError),
    /// Writing the file failed.
    #[error(transparent)]
    Write(#[from] OutputError),
}

/// Checks that `path` names a PNG file (`.png`, any case): the only format figures are
/// written in.
pub fn check_png_path(path: &Path) -> Result<(), FigureError> {
    let is_png = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if is_png {
        Ok(())
    } else {
        Err(FigureError::NotPng(path.to_owned()))
    }
}

/// Writes a figure as a PNG file, atomically.
pub fn write_png(figure: &Figure, path: &Path) -> Result<(), FigureError> {
    check_png_path(path)?;
    let mut file = AtomicFile::create(path)?;
    {
        let mut encoder = png::Encoder::new(&mut file, figure.width, figure.height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header()?;
        writer.write_image_data(&figure.rgb)?;
        writer.finish()?;
    }
    Ok(file.commit()?)
}

/// Draws a `width × height` figure with `draw`.
pub(crate) fn render(
    width: u32,
    height: u32,
    draw: impl FnOnce(&Area) -> DrawResult,
) -> Result<Figure, FigureError> {
    register_fonts();
    let mut rgb = vec![255u8; 3 * width as usize * height as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        draw(&root).map_err(FigureError::Draw)?;
        root.present().map_err(|e| FigureError::Draw(Box::new(e)))?;
    }
    Ok(Figure { width, height, rgb })
}

/// What drawing on an area gives.
pub(crate) type DrawResult = Result<(), Box<dyn std::error::Error + Send + Sync>>;
/// A drawing area of a figure.
pub(crate) type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// The font family the text is drawn in (DejaVu Sans, registered under this name).
pub(crate) const FONT: &str = "sans-serif";
/// The width of most figures, in pixels.
pub(crate) const WIDTH: u32 = 1200;

fn register_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are valid TrueType fonts; a failure would leave text undrawn, not crash.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
        let _ = plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold());
        let _ = plotters::style::register_font(FONT, FontStyle::Italic, dejavu::sans::oblique());
    });
}
