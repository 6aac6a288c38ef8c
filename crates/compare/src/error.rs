//! The one error type of this crate. Every variant that concerns a file names it.

use std::path::PathBuf;

/// What went wrong while reading, comparing or writing images.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    /// The file could not be opened, read or written. (The cause is the
    /// error's `source()`, not part of its message, so that an error chain
    /// printer such as anyhow's `{:#}` shows it once.)
    #[error("{}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    /// The EXR decoder rejected the file.
    #[error("{}: cannot read EXR", path.display())]
    Exr {
        path: PathBuf,
        #[source]
        source: exr::error::Error,
    },

    /// The PNG/JPEG decoder or encoder rejected the file.
    #[error("{}: cannot {action}", path.display())]
    Image {
        path: PathBuf,
        /// "decode the image" or "encode the PNG".
        action: &'static str,
        #[source]
        source: image::ImageError,
    },

    /// Neither EXR, PNG nor JPEG.
    #[error("{}: not an EXR, PNG or JPEG file", path.display())]
    UnknownFormat { path: PathBuf },

    /// The file has no usable colour channels (or only some of R, G, B).
    #[error("{}: {what}", path.display())]
    MissingChannels { path: PathBuf, what: String },

    /// Several layers could be the image and none is obviously the beauty pass.
    #[error("{}: several layers could be the image ({}); name one", path.display(), layers.join(", "))]
    AmbiguousLayers { path: PathBuf, layers: Vec<String> },

    /// A layer was asked for by name and the file has none of that name.
    #[error("{}: no layer named {layer:?}; layers: {}", path.display(), available.join(", "))]
    NoSuchLayer { path: PathBuf, layer: String, available: Vec<String> },

    /// Valid file, but a kind of content this crate does not handle.
    #[error("{}: {what}", path.display())]
    Unsupported { path: PathBuf, what: String },

    /// The two images cannot be compared pixel by pixel.
    #[error("sizes differ: {test} is {}x{}, {reference} is {}x{}", test_size.0, test_size.1, ref_size.0, ref_size.1)]
    SizeMismatch {
        /// The test image's path, or "test" where no path is known.
        test: String,
        /// The reference image's path, or "reference" where no path is known.
        reference: String,
        test_size: (usize, usize),
        ref_size: (usize, usize),
    },

    /// An image lacks the alpha channel a comparison needs as input.
    #[error("{what} has no alpha channel")]
    MissingAlpha { what: String },

    /// A malformed argument, e.g. an unknown metric in a bound.
    #[error("{0}")]
    InvalidArgument(String),
}

impl CompareError {
    pub(crate) fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        CompareError::Io { path: path.to_path_buf(), source }
    }
}
