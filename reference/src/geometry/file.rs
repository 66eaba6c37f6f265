//! A geometry file read once: its bytes hashed and validated together, so what a
//! generated crate records as `GEOMETRY_HASH` is the hash of the file it was built from.

use std::path::{Path, PathBuf};

use super::{Geometry, GeometryError, fnv1a64};
use crate::input::{MAX_FILE_BYTES, ReadError, read_bounded, utf8};

/// A validated geometry with the file it came from and the FNV-1a 64 hash of that
/// file's bytes (comments and layout included).
#[derive(Debug, Clone, PartialEq)]
pub struct GeometryFile {
    /// The path as given to [`GeometryFile::read`].
    pub path: PathBuf,
    /// [`fnv1a64`] of the file's bytes.
    pub hash: u64,
    /// The validated contents.
    pub geometry: Geometry,
}

impl GeometryFile {
    /// Reads the file at `path` once (at most [`MAX_FILE_BYTES`]), hashes its bytes and
    /// validates them as [`Geometry::from_str`] does; messages name the file as given.
    ///
    /// # Errors
    /// [`GeometryError::Io`] if the file cannot be read or is not UTF-8 text,
    /// [`GeometryError::TooLarge`] if it is longer than [`MAX_FILE_BYTES`], otherwise as
    /// [`Geometry::from_str`].
    pub fn read(path: impl AsRef<Path>) -> Result<GeometryFile, GeometryError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let bytes = read_bounded(path).map_err(|e| match e {
            ReadError::Io(source) => GeometryError::Io {
                file: file.clone(),
                source,
            },
            ReadError::TooLarge => GeometryError::TooLarge {
                file: file.clone(),
                limit: MAX_FILE_BYTES,
            },
        })?;
        let hash = fnv1a64(&bytes);
        let text = utf8(bytes).map_err(|at| GeometryError::Io {
            file: file.clone(),
            source: std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!("not UTF-8 text: the first invalid byte is at {at}"),
            ),
        })?;
        Ok(GeometryFile {
            path: path.to_path_buf(),
            hash,
            geometry: Geometry::from_str(&text, &file)?,
        })
    }
}
