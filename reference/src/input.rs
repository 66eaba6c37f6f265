//! Reading an input file with a bound on its size, so that a wrong path (a device, a
//! log, a disk image) gives an error instead of exhausting memory.

use std::fmt;
use std::io::Read;
use std::path::Path;

/// Largest geometry or problem file read, bytes (16 MiB). The reference geometry is
/// about 8 KiB and a problem file with thousands of members stays well below 1 MiB,
/// so a longer file is not an input file.
pub const MAX_FILE_BYTES: u64 = 16 * 1024 * 1024;

/// Why [`read_bounded`] returned no bytes.
#[derive(Debug)]
pub enum ReadError {
    /// Opening or reading failed.
    Io(std::io::Error),
    /// The file has more than [`MAX_FILE_BYTES`] bytes.
    TooLarge,
}

/// The bytes of the file at `path`, reading at most [`MAX_FILE_BYTES`] + 1 of them.
pub fn read_bounded(path: &Path) -> Result<Vec<u8>, ReadError> {
    let file = std::fs::File::open(path).map_err(ReadError::Io)?;
    let mut bytes = Vec::new();
    // one byte past the limit tells a file of exactly the limit from a longer one
    file.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(ReadError::Io)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(ReadError::TooLarge);
    }
    Ok(bytes)
}

/// `bytes` as text, or where the first byte that is not UTF-8 is.
pub fn utf8(bytes: Vec<u8>) -> Result<String, Location> {
    String::from_utf8(bytes).map_err(|e| {
        let valid = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        // the prefix up to valid_up_to is UTF-8 by definition
        let before = std::str::from_utf8(valid).unwrap_or_default();
        Location::of_offset(before, before.len())
    })
}

/// A 1-based line and column (in characters) in a text file: the one way every reader
/// of the project names a place in its input.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Location {
    /// Line, 1-based.
    pub line: usize,
    /// Column in characters, 1-based.
    pub column: usize,
}

impl Location {
    /// The location of byte `offset` in `text` (clamped to the text's end).
    pub fn of_offset(text: &str, offset: usize) -> Location {
        let mut offset = offset.min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let before = &text[..offset];
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        Location {
            line: before.matches('\n').count() + 1,
            column: before[line_start..].chars().count() + 1,
        }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line, self.column)
    }
}
