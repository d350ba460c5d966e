//! Reading callgrind's output file when every dump went into it (`--combine-dumps=yes`): the
//! instruction count of each part that a client request's dump wrote, in order.

use std::path::{Path, PathBuf};

/// Why the parts could not be read.
#[derive(Debug, thiserror::Error)]
pub enum PartsError {
    /// The file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// callgrind's output file.
        path: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// A part's total is not a number.
    #[error("{}: part {part} has a total that is not a number: {line:?}", path.display())]
    Total {
        /// callgrind's output file.
        path: PathBuf,
        /// Which part (from 1).
        part: usize,
        /// The line.
        line: String,
    },
}

/// The instruction count (`Ir`, the only event collected) of every part of `path` that a
/// client request dumped, in the order they were dumped; the part callgrind writes at the
/// program's end is left out.
pub fn dumped_counts(path: &Path) -> Result<Vec<u64>, PartsError> {
    let text = std::fs::read_to_string(path).map_err(|source| PartsError::Read { path: path.to_owned(), source })?;
    parse(&text).map_err(|(part, line)| PartsError::Total { path: path.to_owned(), part, line })
}

/// [`dumped_counts`] of a file's text; the error is the part and its line.
fn parse(text: &str) -> Result<Vec<u64>, (usize, String)> {
    let mut counts = Vec::new();
    // Each part starts with its `part:` line (or the file's first header), says what triggered
    // it in a `desc: Trigger:` line and ends with its `totals:` line.
    let (mut part, mut by_request) = (0, false);
    for line in text.lines() {
        if let Some(rest) = line.strip_prefix("desc: Trigger:") {
            by_request = rest.trim_start().starts_with("Client Request");
            part += 1;
        } else if let Some(rest) = line.strip_prefix("totals:") {
            let total = rest.split_whitespace().next().unwrap_or("0");
            let total: u64 = total.parse().map_err(|_| (part, line.to_owned()))?;
            if by_request {
                counts.push(total);
            }
        }
    }
    Ok(counts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_parts_dumped_by_requests_are_read_in_order_and_the_final_one_is_left_out() {
        let text = "# callgrind format\nversion: 1\ncreator: callgrind-3.19.0\npid: 7\ncmd: x\npart: 1\n\
            desc: I1 cache: \ndesc: Trigger: Client Request: (no name)\n\npositions: line\nevents: Ir\n\
            fn=(1) step\n0 3250\n\ntotals: 3250\n\
            part: 2\ndesc: Trigger: Client Request: (no name)\nevents: Ir\ntotals: 17\n\
            part: 3\ndesc: Trigger: Program termination\nevents: Ir\ntotals: 0\n";
        assert_eq!(parse(text), Ok(vec![3250, 17]));
        assert_eq!(parse("desc: Trigger: Client Request\ntotals: many\n"), Err((1, "totals: many".into())));
    }
}
