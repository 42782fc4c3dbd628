//! Errors of the figure writer.

use std::path::PathBuf;

/// Why the figures could not be written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// [`crate::write_figures`] was called without any run.
    #[error("no runs given: nothing to plot into {}", dir.display())]
    NoRuns {
        /// The output directory that was asked for.
        dir: PathBuf,
    },
    /// A run has no samples.
    #[error("run \"{label}\" has no samples: nothing to plot into {}", dir.display())]
    EmptyRun {
        /// Label of the empty run.
        label: String,
        /// The output directory that was asked for.
        dir: PathBuf,
    },
    /// A run's columns do not fit together.
    #[error("run \"{label}\": {message}")]
    BadTrace {
        /// Label of the run.
        label: String,
        /// What is wrong (naming the column or row).
        message: String,
    },
    /// The output directory could not be created.
    #[error("cannot create the figure directory {}: {source}", path.display())]
    CreateDir {
        /// The directory.
        path: PathBuf,
        /// The underlying I/O error.
        source: std::io::Error,
    },
    /// Drawing or saving one figure file failed (I/O, encoding, font).
    #[error("cannot write the figure {}: {message}", path.display())]
    Draw {
        /// The file being written.
        path: PathBuf,
        /// What the drawing back end reported.
        message: String,
    },
    /// The embedded font was rejected by the font rasteriser.
    #[error("cannot register the embedded font {name} for the figures in {}", dir.display())]
    Font {
        /// Name of the embedded font face.
        name: &'static str,
        /// The output directory that was asked for.
        dir: PathBuf,
    },
}
