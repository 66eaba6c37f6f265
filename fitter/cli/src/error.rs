//! How a command fails.

use std::fmt;

/// Why a command stopped.
#[derive(Debug)]
pub enum CliError {
    /// A failure the user can act on, naming the file, line, column or flag: printed as
    /// one line on stderr, exit code 2.
    Fail(String),
    /// Standard output was closed by its reader (`flexfit ik … | head`): stop quietly,
    /// exit code 0, as other command-line tools do.
    Closed,
}

impl CliError {
    /// A [`CliError::Fail`] with `message`.
    pub fn fail(message: impl Into<String>) -> CliError {
        CliError::Fail(message.into())
    }

    /// A failure to write the command's output (standard output or a file named in
    /// `what`); a closed pipe is [`CliError::Closed`].
    pub fn output(what: &str, e: &std::io::Error) -> CliError {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            CliError::Closed
        } else {
            CliError::Fail(format!("cannot write {what}: {e}"))
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Fail(m) => f.write_str(m),
            CliError::Closed => f.write_str("standard output was closed"),
        }
    }
}

impl std::error::Error for CliError {}
