//! Why a geometry could not be loaded, and where in the file.

#[cfg(doc)]
use super::Geometry;

pub use crate::input::Location;

/// Why a geometry could not be loaded. Every message starts with the file
/// name, then `line:column` when known, then the key path (e.g. `arms[3].x`,
/// `hinge.tfch.gap`; 0-based indices), then what is wrong.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GeometryError {
    /// The file could not be read.
    #[error("{file}: cannot read the geometry file: {source}")]
    Io {
        /// File name.
        file: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The file is longer than any geometry file: it is not one.
    #[error(
        "{file}: the file is longer than {limit} bytes, the most a geometry file may have (MAX_FILE_BYTES); is it the geometry file?"
    )]
    TooLarge {
        /// File name.
        file: String,
        /// The limit, bytes.
        limit: u64,
    },
    /// The text is not valid TOML.
    #[error("{file}{}: malformed TOML{}: {message}", at(.location), near(.path))]
    Syntax {
        /// File name.
        file: String,
        /// Where the parser stopped.
        location: Option<Location>,
        /// Key path of the statement being parsed, when it could be found.
        path: Option<String>,
        /// The parser's message.
        message: String,
    },
    /// Valid TOML that does not fit the schema: unknown or missing key, wrong
    /// type, wrong array length, unknown enum value.
    #[error("{file}{}: {path}: {message}", at(.location))]
    Schema {
        /// File name.
        file: String,
        /// Key path of the offending key.
        path: String,
        /// Where in the file, when known.
        location: Option<Location>,
        /// What is wrong.
        message: String,
    },
    /// The schema fits but a value is out of range or inconsistent.
    #[error("{file}{}: {path}: {message}", at(.location))]
    Invalid {
        /// File name (`<in-memory geometry>` for [`Geometry::new`]).
        file: String,
        /// Key path of the offending key.
        path: String,
        /// Where in the file, when known.
        location: Option<Location>,
        /// What is wrong.
        message: String,
    },
}

fn at(location: &Option<Location>) -> String {
    location.map_or_else(String::new, |l| format!(":{l}"))
}

fn near(path: &Option<String>) -> String {
    path.as_ref()
        .map_or_else(String::new, |p| format!(" (in `{p}`)"))
}

impl GeometryError {
    /// The key path the error is about, if any.
    pub fn path(&self) -> Option<&str> {
        match self {
            GeometryError::Io { .. } | GeometryError::TooLarge { .. } => None,
            GeometryError::Syntax { path, .. } => path.as_deref(),
            GeometryError::Schema { path, .. } | GeometryError::Invalid { path, .. } => Some(path),
        }
    }

    /// The line and column the error is about, if known.
    pub fn location(&self) -> Option<Location> {
        match self {
            GeometryError::Io { .. } | GeometryError::TooLarge { .. } => None,
            GeometryError::Syntax { location, .. }
            | GeometryError::Schema { location, .. }
            | GeometryError::Invalid { location, .. } => *location,
        }
    }
}
