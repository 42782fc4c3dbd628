//! What a command that cannot go on returns: its exit code and message.

/// A failure with its exit code (2 bad input, 130 interrupted; see the
/// binary's doc for the rule).
pub(crate) struct Failure {
    /// The process's exit code.
    pub code: u8,
    /// What went wrong, printed after `error: `.
    pub message: String,
}

impl Failure {
    /// Bad input (exit code 2) described by `e`.
    pub fn input(e: impl std::fmt::Display) -> Self {
        Self {
            code: 2,
            message: e.to_string(),
        }
    }
}
