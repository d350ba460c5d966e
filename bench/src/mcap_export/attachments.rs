//! The attachments: the scenario's URDF and every `*.hgrm` histogram of the run folder, as the
//! text files they are.

use super::ExportError;
use super::writer::Out;
use foxglove::McapAttachment as Attachment;
use std::borrow::Cow;
use std::path::{Path, PathBuf};

/// Attaches the URDF `text` of the file `path`, stamped `log_time`; returns its name.
pub(super) fn attach_urdf(out: &mut Out, path: &Path, text: &str, log_time: u64) -> Result<String, ExportError> {
    let name = path.file_name().map_or_else(|| "model.urdf".to_owned(), |n| n.to_string_lossy().into_owned());
    let attachment = Attachment {
        log_time,
        create_time: modified_ns(path),
        name: name.clone(),
        media_type: "application/xml".to_owned(),
        data: Cow::Borrowed(text.as_bytes()),
    };
    out.attach(&attachment)?;
    Ok(name)
}

/// When `path` was last modified, ns since the epoch (0 if unknown).
fn modified_ns(path: &Path) -> u64 {
    std::fs::metadata(path)
        .and_then(|m| m.modified())
        .ok()
        .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
        .map_or(0, |d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX))
}

/// Attaches the run folder's histograms, stamped `log_time` (the last message's); returns their
/// names. A file that cannot be read is noted and left out.
pub(super) fn attach_histograms(
    out: &mut Out,
    dir: &Path,
    log_time: u64,
    notes: &mut Vec<String>,
) -> Result<Vec<String>, ExportError> {
    let mut attachments = Vec::new();
    for hgrm in hgrm_files(dir) {
        let name = hgrm.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let data = match std::fs::read(&hgrm) {
            Ok(data) => data,
            Err(e) => {
                notes.push(format!("{name}: cannot read ({e}); not attached"));
                continue;
            }
        };
        let create_time = modified_ns(&hgrm);
        let attachment = Attachment {
            log_time,
            create_time,
            name: name.clone(),
            media_type: "text/plain".to_owned(),
            data: Cow::Owned(data),
        };
        out.attach(&attachment)?;
        attachments.push(name);
    }
    Ok(attachments)
}

/// The run folder's `*.hgrm` files, by name.
fn hgrm_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .flatten()
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|x| x == "hgrm") && p.is_file())
                .collect()
        })
        .unwrap_or_default();
    files.sort();
    files
}
