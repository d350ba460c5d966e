//! Reading a record file row by row, only the current row in memory; a missing file or column,
//! or a cut or unreadable row, ends the file with a note instead of an error. A file is CSV, or
//! binary rows (`controller.f64`, or a binary twin: the CSV header line, then each row's numbers
//! as little-endian `f64`, or `u64` in a file named `*.u64`).

use super::follow::{Follow, WriterExited};
use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::Path;
use std::str::FromStr;

/// A cell of a record file: CSV text parsed, or a binary row's `f64` taken as it is.
pub(super) trait Cell: FromStr + Copy + Default {
    /// The value of a binary row's `f64`; `None` if this type cannot hold it.
    fn from_f64(v: f64) -> Option<Self>;
    /// The value of a binary row's `u64`; `None` if this type cannot hold it exactly.
    fn from_u64(v: u64) -> Option<Self>;
}

impl Cell for f64 {
    fn from_f64(v: f64) -> Option<Self> {
        Some(v)
    }

    fn from_u64(v: u64) -> Option<Self> {
        (v < 1 << f64::MANTISSA_DIGITS).then_some(v as f64)
    }
}

impl Cell for u64 {
    fn from_f64(v: f64) -> Option<Self> {
        (v >= 0.0 && v.fract() == 0.0 && v < 2f64.powi(64)).then_some(v as u64)
    }

    fn from_u64(v: u64) -> Option<Self> {
        Some(v)
    }
}

/// How a binary file's numbers are stored.
#[derive(Clone, Copy)]
enum Numbers {
    F64,
    U64,
}

/// One record file, read a row at a time: only the current row is in memory.
pub(super) struct Rows<T> {
    file: &'static str,
    /// `None` once the file ended, or could not be read further.
    reader: Option<BufReader<Box<dyn Read + Send>>>,
    line: String,
    /// Line number of the current row (the header is line 1) of a CSV file; a binary file's
    /// rows are counted by `count` ([`Rows::position`]).
    line_no: u64,
    /// Cells per row (the header's).
    width: usize,
    /// Index in the row of each wanted column; `None` for a missing optional one (read as 0).
    picks: Vec<Option<usize>>,
    /// The wanted columns of the current row.
    values: Vec<T>,
    /// Byte ranges of the current row's cells in `line`.
    cells: Vec<(usize, usize)>,
    /// A binary file's current row (8 bytes a number) and its numbers' kind; `None` for CSV.
    binary_row: Option<(Vec<u8>, Numbers)>,
    current: bool,
    /// Rows read so far, the current one included.
    pub(super) count: u64,
    /// Whether the file was left at a row that was cut or did not parse (rather than at its end).
    pub(super) left_rows_out: bool,
}

impl<T: Cell> Rows<T> {
    /// Opens `dir/file` and reads its first row. A missing file or column is noted, and the file
    /// then has no rows. With `writer`, the file is followed as it grows until that process has
    /// exited ([`Follow`]); without, it is read as it is. A file named `*.f64` or `*.u64` holds
    /// binary rows.
    pub(super) fn open(
        dir: &Path,
        file: &'static str,
        wanted: &[&str],
        optional: &[&str],
        writer: Option<&WriterExited>,
        notes: &mut Vec<String>,
    ) -> Self {
        let mut rows = Self {
            file,
            reader: None,
            line: String::new(),
            line_no: 1,
            width: 0,
            picks: Vec::new(),
            values: vec![T::default(); wanted.len()],
            cells: Vec::new(),
            binary_row: None,
            current: false,
            count: 0,
            left_rows_out: false,
        };
        let opened: std::io::Result<Box<dyn Read + Send>> = match writer {
            None => File::open(dir.join(file)).map(|f| Box::new(f) as Box<dyn Read + Send>),
            Some(exited) => Ok(Box::new(Follow::new(dir.join(file), exited.clone()))),
        };
        let mut reader = match opened {
            Ok(f) => BufReader::with_capacity(1 << 16, f),
            Err(e) => {
                notes.push(format!("{file}: cannot open ({e}); its channel has no messages"));
                return rows;
            }
        };
        let mut header = String::new();
        match reader.read_line(&mut header) {
            Ok(_) if header.ends_with('\n') => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                notes.push(format!("{file}: cannot open ({e}); its channel has no messages"));
                return rows;
            }
            Ok(_) => {
                notes.push(format!("{file}: no header line; its channel has no messages"));
                return rows;
            }
            Err(e) => {
                notes.push(format!("{file}: cannot read ({e}); its channel has no messages"));
                return rows;
            }
        }
        let names: Vec<&str> = header.trim_end_matches(['\n', '\r']).split(',').collect();
        for name in wanted {
            let at = names.iter().position(|n| n == name);
            if at.is_none() && !optional.contains(name) {
                notes.push(format!("{file}: no column {name:?}; its channel has no messages"));
                return rows;
            }
            rows.picks.push(at);
        }
        rows.width = names.len();
        let numbers = [(".f64", Numbers::F64), (".u64", Numbers::U64)].into_iter().find(|(end, _)| file.ends_with(end));
        rows.binary_row = numbers.map(|(_, numbers)| (vec![0; rows.width * 8], numbers));
        rows.reader = Some(reader);
        rows.advance(notes);
        rows
    }

    /// Where the current row is, for a note: "controller.csv line 12", "controller.f64 row 11".
    pub(super) fn position(&self) -> String {
        match self.binary_row {
            Some(_) => format!("{} row {}", self.file, self.count),
            None => format!("{} line {}", self.file, self.line_no),
        }
    }

    /// The current row's wanted values, in the order asked for.
    pub(super) fn row(&self) -> Option<&[T]> {
        self.current.then_some(self.values.as_slice())
    }

    /// Stops reading: there are no more rows.
    pub(super) fn stop(&mut self) {
        self.reader = None;
        self.current = false;
    }

    /// Stops reading at a row that cannot be trusted, saying why in `note`.
    pub(super) fn leave_out_rest(&mut self, note: String, notes: &mut Vec<String>) {
        notes.push(note);
        self.left_rows_out = true;
        self.stop();
    }

    /// Reads the next row; `false` at the end of the file or at its first row that is cut or does
    /// not parse (noted: the file holds no more rows that can be trusted).
    pub(super) fn advance(&mut self, notes: &mut Vec<String>) -> bool {
        self.current = false;
        if self.binary_row.is_some() {
            return self.advance_binary(notes);
        }
        let Some(reader) = &mut self.reader else { return false };
        self.line.clear();
        let file = self.file;
        match reader.read_line(&mut self.line) {
            Ok(0) => {
                self.stop();
                return false;
            }
            Ok(_) => self.line_no += 1,
            Err(e) => {
                let note = format!("{file}: cannot read after line {} ({e}); the rest is left out", self.line_no);
                self.leave_out_rest(note, notes);
                return false;
            }
        }
        let n = self.line_no;
        // A record file ends at a row boundary; a line without its end was cut while written.
        if !self.line.ends_with('\n') {
            self.leave_out_rest(format!("{file} line {n}: cut (no line end); left out"), notes);
            return false;
        }
        // The cells' byte ranges, in a buffer kept from row to row (no allocation per row).
        let line = self.line.trim_end_matches(['\n', '\r']);
        self.cells.clear();
        // A plain byte loop: cells are short, so a searcher's set-up per comma costs more than it
        // saves.
        let mut start = 0;
        for (at, &byte) in line.as_bytes().iter().enumerate() {
            if byte == b',' {
                self.cells.push((start, at));
                start = at + 1;
            }
        }
        self.cells.push((start, line.len()));
        if self.cells.len() != self.width {
            let note = format!(
                "{file} line {n}: {} cells, the header has {}; the rows from there on are left out",
                self.cells.len(),
                self.width
            );
            self.leave_out_rest(note, notes);
            return false;
        }
        for (value, pick) in self.values.iter_mut().zip(&self.picks) {
            *value = match pick {
                None => T::default(),
                Some(i) => {
                    let (a, b) = self.cells[*i];
                    match line[a..b].parse() {
                        Ok(v) => v,
                        Err(_) => {
                            let note = format!(
                                "{file} line {n}: {:?} is not a number; the rows from there on are left out",
                                &line[a..b]
                            );
                            self.leave_out_rest(note, notes);
                            return false;
                        }
                    }
                }
            };
        }
        self.current = true;
        self.count += 1;
        true
    }

    /// [`advance`](Self::advance) in a binary file: the next whole row of `width` numbers.
    fn advance_binary(&mut self, notes: &mut Vec<String>) -> bool {
        let (Some(reader), Some((row, numbers))) = (&mut self.reader, &mut self.binary_row) else { return false };
        let numbers = *numbers;
        let file = self.file;
        let n = self.count + 1;
        let got = match read_whole(reader, row) {
            Ok(0) => {
                self.stop();
                return false;
            }
            Ok(got) => got,
            Err(e) => {
                self.leave_out_rest(
                    format!("{file}: cannot read after row {} ({e}); the rest is left out", n - 1),
                    notes,
                );
                return false;
            }
        };
        // A record file ends at a row boundary; a shorter row was cut while written.
        if got < row.len() {
            let note = format!("{file} row {n}: cut ({got} of its {} bytes); left out", row.len());
            self.leave_out_rest(note, notes);
            return false;
        }
        for (value, pick) in self.values.iter_mut().zip(&self.picks) {
            *value = match pick {
                None => T::default(),
                Some(i) => {
                    let bytes: [u8; 8] = row[i * 8..i * 8 + 8].try_into().expect("8 bytes");
                    let value = match numbers {
                        Numbers::F64 => T::from_f64(f64::from_le_bytes(bytes)),
                        Numbers::U64 => T::from_u64(u64::from_le_bytes(bytes)),
                    };
                    match value {
                        Some(v) => v,
                        None => {
                            let v = match numbers {
                                Numbers::F64 => f64::from_le_bytes(bytes).to_string(),
                                Numbers::U64 => u64::from_le_bytes(bytes).to_string(),
                            };
                            let note = format!(
                                "{file} row {n}: {v} does not fit the column's numbers; the rows from there on are left out"
                            );
                            self.leave_out_rest(note, notes);
                            return false;
                        }
                    }
                }
            };
        }
        self.current = true;
        self.count += 1;
        true
    }
}

/// Fills `buf` from `reader`, short only at the end of the file; the bytes read.
fn read_whole(reader: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut got = 0;
    while got < buf.len() {
        match reader.read(&mut buf[got..]) {
            Ok(0) => break,
            Ok(k) => got += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(got)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cut_last_row_and_a_bad_row_end_a_file_with_a_note() {
        let dir = std::env::temp_dir().join(format!("mcap-rows-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("a.csv"), "n,m\n1,2\n3,4\n5,").unwrap();
        std::fs::write(dir.join("b.csv"), "n,m\n1,2\n3,x\n5,6\n").unwrap();
        std::fs::write(dir.join("c.csv"), "n,m\n1,2\n3,4\n").unwrap();
        let mut notes = Vec::new();
        for (file, rows, left_out) in [("a.csv", 2, true), ("b.csv", 1, true), ("c.csv", 2, false)] {
            let mut r = Rows::<f64>::open(&dir, file, &["m"], &[], None, &mut notes);
            let mut n = 0;
            while r.row().is_some() {
                n += 1;
                r.advance(&mut notes);
            }
            assert_eq!(n, rows, "{file}");
            assert_eq!(r.left_rows_out, left_out, "{file}: rows left out");
        }
        assert!(notes[0].contains("a.csv line 4: cut"), "{notes:?}");
        assert!(notes[1].contains("b.csv line 3: \"x\" is not a number"), "{notes:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn binary_rows_give_their_numbers_as_they_are_and_a_cut_last_row_is_noted() {
        let dir = std::env::temp_dir().join(format!("mcap-binary-rows-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut bytes = b"n,m,k\n".to_vec();
        let numbers = [0.0, -0.0, 1.5e-300, 2.0, f64::INFINITY, 0.1];
        for v in numbers {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        bytes.extend_from_slice(&7.0f64.to_le_bytes()); // a third row, cut after one number
        std::fs::write(dir.join("log.f64"), &bytes).unwrap();
        let mut notes = Vec::new();
        let mut r = Rows::<f64>::open(&dir, "log.f64", &["k", "n"], &[], None, &mut notes);
        let mut seen = Vec::new();
        while let Some(row) = r.row() {
            seen.extend(row.iter().map(|v| v.to_bits()));
            r.advance(&mut notes);
        }
        let expected = [numbers[2], numbers[0], numbers[5], numbers[3]].map(f64::to_bits);
        assert_eq!(seen, expected, "the picked columns' bits, row by row");
        assert!(r.left_rows_out, "{notes:?}");
        assert_eq!(notes, ["log.f64 row 3: cut (8 of its 24 bytes); left out"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
