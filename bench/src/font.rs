//! The font every picture's text is drawn with: DejaVu Sans, loaded from the system (Debian
//! package `fonts-dejavu-core`) once per process.

use plotters::style::FontStyle;
use std::path::Path;
use std::sync::OnceLock;

/// Where the font is looked for.
pub const FONT_PATHS: [&str; 2] =
    ["/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", "/usr/share/fonts/TTF/DejaVuSans.ttf"];

/// Why the font could not be loaded.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FontError {
    /// None of [`FONT_PATHS`] exists.
    #[error("no DejaVu Sans font at {}; install it (apt-get install fonts-dejavu-core)", FONT_PATHS.join(" or "))]
    Missing,
    /// The file exists but could not be read.
    #[error("cannot read {path}: {message}")]
    Read {
        /// The font file.
        path: String,
        /// The operating system's reason.
        message: String,
    },
    /// Plotters refused the file.
    #[error("{path} is not a usable font")]
    Unusable {
        /// The font file.
        path: String,
    },
}

/// Registers DejaVu Sans as plotters' "sans-serif"; later calls return the first call's result.
pub fn load_font() -> Result<(), FontError> {
    static FONT: OnceLock<Result<(), FontError>> = OnceLock::new();
    FONT.get_or_init(register).clone()
}

fn register() -> Result<(), FontError> {
    let path = *FONT_PATHS.iter().find(|p| Path::new(p).exists()).ok_or(FontError::Missing)?;
    let bytes = std::fs::read(path).map_err(|e| FontError::Read { path: path.to_owned(), message: e.to_string() })?;
    // The font must live as long as plotters may draw; one leak per process.
    let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
    plotters::style::register_font("sans-serif", FontStyle::Normal, bytes)
        .map_err(|_| FontError::Unusable { path: path.to_owned() })
}
