//! Reading input files: regular files only, with a size cap, and an error that tells a
//! missing file from an unreadable one.
//!
//! Every reader of the workspace (URDF, D-H TOML, meshes, scenes, scenarios, scans, camera
//! files) goes through here, so a FIFO or a device such as `/dev/zero` is refused before
//! anything is read, and a file larger than its reader's limit is refused without reading it.

use std::io::Read;
use std::path::Path;

use thiserror::Error;

use crate::error::CoreError;

/// The size limit of text inputs (robot descriptions, scenes, scenarios, CSV): 256 MiB.
pub const MAX_TEXT_FILE_BYTES: u64 = 256 << 20;

/// Why an input file could not be read.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum ReadError {
    /// Nothing exists at the path.
    #[error("no such file")]
    NotFound,
    /// The path is a folder, a FIFO, a device or another non-regular file.
    #[error("not a regular file")]
    NotARegularFile,
    /// The file is larger than the reader accepts.
    #[error("{bytes} bytes, over the {limit}-byte limit")]
    TooLarge {
        /// The file's size.
        bytes: u64,
        /// The reader's limit.
        limit: u64,
    },
    /// A text file is not valid UTF-8.
    #[error("not UTF-8 text (first bad byte at offset {offset})")]
    NotUtf8 {
        /// Offset of the first invalid byte.
        offset: usize,
    },
    /// Any other I/O failure (permissions, ...), with the system's message.
    #[error("{0}")]
    Io(String),
}

/// The bytes of the regular file at `path`, of at most `max_bytes`.
pub fn read_regular_file(path: &Path, max_bytes: u64) -> Result<Vec<u8>, ReadError> {
    let file = std::fs::File::open(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => ReadError::NotFound,
        _ => ReadError::Io(e.to_string()),
    })?;
    let meta = file.metadata().map_err(|e| ReadError::Io(e.to_string()))?;
    if !meta.is_file() {
        return Err(ReadError::NotARegularFile);
    }
    let too_large = |bytes| ReadError::TooLarge {
        bytes,
        limit: max_bytes,
    };
    if meta.len() > max_bytes {
        return Err(too_large(meta.len()));
    }
    let mut bytes = Vec::new();
    // One byte more than the limit, so a file that grew after the size check is still caught.
    file.take(max_bytes.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|e| ReadError::Io(e.to_string()))?;
    if bytes.len() as u64 > max_bytes {
        return Err(too_large(bytes.len() as u64));
    }
    Ok(bytes)
}

/// The UTF-8 text of the regular file at `path`, of at most `max_bytes`; a leading UTF-8
/// byte-order mark is dropped.
pub fn read_text_file(path: &Path, max_bytes: u64) -> Result<String, ReadError> {
    let bytes = read_regular_file(path, max_bytes)?;
    let text = String::from_utf8(bytes).map_err(|e| ReadError::NotUtf8 {
        offset: e.utf8_error().valid_up_to(),
    })?;
    Ok(match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_owned(),
        None => text,
    })
}

impl CoreError {
    /// The error of a failed read of `path`: [`CoreError::FileNotFound`] when nothing is
    /// there, [`CoreError::File`] otherwise.
    pub fn from_read(path: &Path, e: ReadError) -> Self {
        let path = path.display().to_string();
        match e {
            ReadError::NotFound => CoreError::FileNotFound { path },
            other => CoreError::File {
                path,
                message: format!("cannot read: {other}"),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missing_folder_device_and_oversized_files_are_told_apart() {
        let dir = std::env::temp_dir().join(format!("rotcal-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        assert_eq!(
            read_regular_file(&dir.join("absent.txt"), 10),
            Err(ReadError::NotFound)
        );
        assert_eq!(read_regular_file(&dir, 10), Err(ReadError::NotARegularFile));
        if Path::new("/dev/zero").exists() {
            assert_eq!(
                read_regular_file(Path::new("/dev/zero"), 10),
                Err(ReadError::NotARegularFile)
            );
        }
        let file = dir.join("eleven.txt");
        std::fs::write(&file, b"hello world").unwrap();
        assert_eq!(
            read_regular_file(&file, 10),
            Err(ReadError::TooLarge {
                bytes: 11,
                limit: 10
            })
        );
        assert_eq!(read_regular_file(&file, 11).unwrap(), b"hello world");
        std::fs::write(&file, b"\xef\xbb\xbfbom").unwrap();
        assert_eq!(read_text_file(&file, 100).unwrap(), "bom");
        std::fs::write(&file, b"ok\xff").unwrap();
        assert_eq!(
            read_text_file(&file, 100),
            Err(ReadError::NotUtf8 { offset: 2 })
        );
        let missing = CoreError::from_read(&dir.join("absent.txt"), ReadError::NotFound);
        assert!(matches!(missing, CoreError::FileNotFound { .. }));
        assert!(missing
            .to_string()
            .ends_with("absent.txt: cannot read: no such file"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
