use crate::ExportWarning;

#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// `strict` was set and the target cannot express everything.
    #[error("--strict: the target cannot express {} thing(s) of this scene: {}", warnings.len(), join(warnings))]
    Strict { warnings: Vec<ExportWarning> },
    /// An image could not be encoded.
    #[error("cannot encode {what}: {message}")]
    Encode { what: String, message: String },
    /// The output name cannot be used in the target's files.
    #[error("{0:?} cannot be used as an export name (no path separators, quotes, <, >, & or control characters)")]
    BadName(String),
}

fn join(warnings: &[ExportWarning]) -> String {
    warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>().join("; ")
}
