//! The embedded DejaVu Sans faces, registered once with plotters' `ab_glyph`
//! text renderer under the generic family name `sans-serif`, which is also
//! the `font-family` the SVG files name (so SVG viewers fall back to their
//! own sans-serif font).

use std::path::Path;
use std::sync::OnceLock;

use plotters::style::{FontStyle, register_font};

use crate::PlotError;

/// The family name every text element of the figures uses.
pub(crate) const FAMILY: &str = "sans-serif";

/// Register the faces (once per process). Returns the name of a face the
/// rasteriser rejected, which cannot happen with the bundled files.
pub(crate) fn register(dir: &Path) -> Result<(), PlotError> {
    static REGISTERED: OnceLock<Result<(), &'static str>> = OnceLock::new();
    let faces: [(&'static str, FontStyle, &'static [u8]); 4] = [
        ("DejaVu Sans", FontStyle::Normal, dejavu::sans::regular()),
        ("DejaVu Sans Bold", FontStyle::Bold, dejavu::sans::bold()),
        (
            "DejaVu Sans Oblique",
            FontStyle::Oblique,
            dejavu::sans::oblique(),
        ),
        (
            "DejaVu Sans Oblique",
            FontStyle::Italic,
            dejavu::sans::oblique(),
        ),
    ];
    let outcome = REGISTERED.get_or_init(|| {
        faces.into_iter().try_for_each(|(name, style, bytes)| {
            register_font(FAMILY, style, bytes).map_err(|_| name)
        })
    });
    outcome.map_err(|name| PlotError::Font {
        name,
        dir: dir.to_path_buf(),
    })
}
