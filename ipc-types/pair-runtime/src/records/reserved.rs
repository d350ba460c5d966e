//! A file whose room is taken when a run starts, so that it can still be written when the run
//! ends on a full disk: a process's stats file, which says how complete its other records are.
//!
//! The room is filled with a placeholder that is valid JSON (`{"finished": false}` and spaces),
//! so a reader of a run whose process was killed learns that, rather than failing to parse.
//! The final contents overwrite the placeholder in place (no new blocks on tmpfs, ext4 or xfs;
//! a copy-on-write file system such as btrfs may still need room) and the file is cut to size.

use std::fs::File;
use std::os::unix::fs::FileExt;
use std::path::{Path, PathBuf};

/// Room taken for a stats file, bytes (they are a few KiB).
pub const STATS_FILE_ROOM: usize = 64 * 1024;

/// The placeholder's JSON, before its padding.
pub const PLACEHOLDER: &str = r#"{"finished": false}"#;

/// A file with its room taken.
#[derive(Debug)]
pub struct ReservedFile {
    path: PathBuf,
    handle: File,
}

impl ReservedFile {
    /// Creates (or truncates) `path` and fills `room` bytes with the placeholder.
    pub fn create(path: &Path, room: usize) -> std::io::Result<Self> {
        let handle = File::create(path)?;
        let mut text = PLACEHOLDER.as_bytes().to_vec();
        text.resize(room.max(PLACEHOLDER.len() + 1) - 1, b' ');
        text.push(b'\n');
        handle.write_all_at(&text, 0)?;
        Ok(Self { path: path.to_owned(), handle })
    }

    /// Where it is.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Replaces the placeholder with `contents`.
    pub fn write(self, contents: &[u8]) -> std::io::Result<()> {
        // Within the room this needs no new blocks; a longer text's tail does (and may fail on
        // a full disk, reported as the error it is).
        self.handle.write_all_at(contents, 0)?;
        self.handle.set_len(contents.len() as u64)
    }

    /// Replaces the placeholder with `value` as pretty JSON.
    pub fn write_json<T: serde::Serialize>(self, value: &T) -> std::io::Result<()> {
        let text = serde_json::to_string_pretty(value).map_err(std::io::Error::other)? + "\n";
        self.write(text.as_bytes())
    }
}

/// Whether `text` is a placeholder no one replaced (the process did not finish).
pub fn is_placeholder(text: &str) -> bool {
    text.trim() == PLACEHOLDER
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_placeholder_parses_as_json_and_the_final_contents_replace_it_exactly() {
        let dir = std::env::temp_dir().join(format!("reserved-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("stats.json");
        let file = ReservedFile::create(&path, 4096).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text.len(), 4096);
        assert!(is_placeholder(&text));
        let value: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(value["finished"], false);
        file.write(b"{\"a\": 1}\n").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "{\"a\": 1}\n");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
