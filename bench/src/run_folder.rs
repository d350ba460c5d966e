//! Reading the files a plant/controller pair writes into its run folder.

use pair_runtime::records::binary_twin;
use std::collections::HashMap;
use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::os::unix::fs::FileExt;
use std::path::{Path, PathBuf};

/// A CSV file as columns of numbers, looked up by header name.
#[derive(Debug, Clone, Default)]
pub struct Columns {
    /// The file read, for the errors.
    path: PathBuf,
    index: HashMap<String, usize>,
    /// The cells column by column, in file order: a summary reads whole columns, and one vector
    /// per column is a few allocations where one per row was 40 000.
    columns: Vec<Vec<f64>>,
}

/// Why a CSV file could not be read as [`Columns`].
#[derive(Debug, thiserror::Error)]
pub enum ReadColumnsError {
    /// The file could not be opened.
    #[error("cannot read {}: {source}", path.display())]
    Open {
        /// The file.
        path: PathBuf,
        /// What the CSV reader said.
        #[source]
        source: csv::Error,
    },
    /// A line could not be read as CSV (the header included).
    #[error("{} line {line}: {source}", path.display())]
    Line {
        /// The file.
        path: PathBuf,
        /// 1-based line number (the header is line 1).
        line: u64,
        /// What the CSV reader said.
        #[source]
        source: csv::Error,
    },
    /// A row has another number of cells than the header.
    #[error("{} line {line}: {cells} cells, the header has {expected}", path.display())]
    Width {
        /// The file.
        path: PathBuf,
        /// 1-based line number (the header is line 1).
        line: u64,
        /// Cells in the row.
        cells: usize,
        /// Cells in the header.
        expected: usize,
    },
    /// A cell is not a number.
    #[error("{} line {line}: {cell:?} is not a number (every cell must be one; inf and NaN are allowed)", path.display())]
    NotANumber {
        /// The file.
        path: PathBuf,
        /// 1-based line number (the header is line 1).
        line: u64,
        /// The cell.
        cell: String,
    },
    /// A file of binary rows whose body is not a whole number of rows (a writer stopped
    /// mid-row, or another file under that name).
    #[error("{} is cut short: the {bytes} bytes after its header line are not whole rows of {width} numbers ({} bytes each)", path.display(), width * 8)]
    PartialRow {
        /// The file.
        path: PathBuf,
        /// Bytes after the header line.
        bytes: u64,
        /// Numbers in a row (the header's cells).
        width: usize,
    },
}

/// A column asked of [`Columns`] is not in its file.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{} has no column {name:?} (its columns: {})", path.display(), columns.join(", "))]
pub struct NoColumnError {
    /// The column asked for.
    pub name: String,
    /// The file.
    pub path: PathBuf,
    /// The columns it has, in file order.
    pub columns: Vec<String>,
}

impl Columns {
    /// Reads `path`; every cell must parse as a number (`inf` and `NaN` included).
    ///
    /// The rows are parsed in up to four parts side by side, split at line ends: after a lockstep
    /// run, reading `controller.csv` (28 MB) on one thread was the longest part of the summary
    /// (docs/performance.md, "Lockstep end to end").
    pub fn read(path: &Path) -> Result<Self, ReadColumnsError> {
        let open_error = |e: std::io::Error| ReadColumnsError::Open { path: path.to_owned(), source: e.into() };
        let file = File::open(path).map_err(open_error)?;
        let len = file.metadata().map_err(open_error)?.len();
        let mut header_line = Vec::new();
        BufReader::new(FilePart::new(&file, 0, len)).read_until(b'\n', &mut header_line).map_err(open_error)?;
        let (index, width) = read_header(path, &header_line)?;
        let body_at = header_line.len() as u64;
        let ranges =
            split_at_line_ends(&file, body_at, len, parts_for((len - body_at) as usize)).map_err(open_error)?;
        let file = &file;
        let read = std::thread::scope(|scope| {
            let handles: Vec<_> = ranges[1..]
                .iter()
                .map(|&(a, b)| scope.spawn(move || read_rows(FilePart::new(file, a, b), width)))
                .collect();
            let (a, b) = ranges[0];
            let mut read = vec![read_rows(FilePart::new(file, a, b), width)];
            read.extend(handles.into_iter().map(|h| h.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic))));
            read
        });
        if let Some(k) = read.iter().position(|r| r.bad.is_some()) {
            // Line numbers are counted only for the error: the header's line, and the lines of
            // the parts before.
            let before = count_line_ends(FilePart::new(file, body_at, ranges[k].0)).map_err(open_error)?;
            let (at, bad) = read.into_iter().nth(k).and_then(|r| r.bad).expect("part k has a bad line");
            return Err(bad.into_error(path, 2 + before + at));
        }
        let mut columns: Vec<Vec<f64>> = vec![Vec::with_capacity(read.iter().map(|r| r.rows).sum()); width];
        for rows in read {
            for (column, part_column) in columns.iter_mut().zip(rows.columns) {
                column.extend(part_column);
            }
        }
        Ok(Self { path: path.to_owned(), index, columns })
    }

    /// Reads a file of binary rows, as `controller run --f64-log` writes `controller.f64`: a CSV
    /// header line, then each row's numbers as little-endian `f64`s. The same columns as the CSV
    /// of the same rows, without parsing a number.
    pub fn read_f64_rows(path: &Path) -> Result<Self, ReadColumnsError> {
        let open_error = |e: std::io::Error| ReadColumnsError::Open { path: path.to_owned(), source: e.into() };
        let bytes = std::fs::read(path).map_err(open_error)?;
        let body_at = bytes.iter().position(|b| *b == b'\n').map_or(bytes.len(), |i| i + 1);
        let (index, width) = read_header(path, &bytes[..body_at])?;
        let body = &bytes[body_at..];
        let row_bytes = width * binary_twin::NUMBER_BYTES;
        if width == 0 || !body.len().is_multiple_of(row_bytes) {
            return Err(ReadColumnsError::PartialRow { path: path.to_owned(), bytes: body.len() as u64, width });
        }
        let mut columns = vec![Vec::with_capacity(body.len() / row_bytes); width];
        body.chunks_exact(row_bytes).for_each(|row| push_row(&mut columns, row, f64::from_le_bytes));
        Ok(Self { path: path.to_owned(), index, columns })
    }

    /// Reads the binary twin at `twin` of the record file `csv` (`binary_twin`), if it holds
    /// exactly `rows` whole rows (the rows the process's stats say the CSV holds), as the columns
    /// the CSV gives: an `f64` twin's numbers as they are, a `u64` twin's as the `f64` that
    /// parsing their text gives (both round to nearest). `None` for a twin that is missing, cut,
    /// of another length or of unknown numbers: the caller then reads the CSV.
    fn read_twin(twin: &Path, csv: &Path, rows: u64) -> Option<Self> {
        let decode: fn([u8; 8]) -> f64 = match twin.extension().and_then(|e| e.to_str()) {
            Some("f64") => f64::from_le_bytes,
            Some("u64") => |b| u64::from_le_bytes(b) as f64,
            _ => return None,
        };
        let file = File::open(twin).ok()?;
        let len = file.metadata().ok()?.len();
        let mut reader = BufReader::with_capacity(1 << 16, file);
        let mut header = Vec::new();
        reader.read_until(b'\n', &mut header).ok()?;
        let (index, width) = read_header(twin, &header).ok()?;
        let row_bytes = width * binary_twin::NUMBER_BYTES;
        let body = len.checked_sub(header.len() as u64);
        if width == 0 || body.is_none() || body != rows.checked_mul(row_bytes as u64) {
            return None;
        }
        // Row by row through a small buffer: the file is not held whole beside its columns (on
        // this VM, first touching a page of memory costs more than reading it).
        let mut columns = vec![Vec::with_capacity(rows as usize); width];
        let mut row = vec![0; row_bytes];
        for _ in 0..rows {
            reader.read_exact(&mut row).ok()?;
            push_row(&mut columns, &row, decode);
        }
        // Errors name the file the user has: the twin is removed after the run.
        Some(Self { path: csv.to_owned(), index, columns })
    }

    /// Number of data rows.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// Whether there are no data rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Column `name`, or an error naming it, the file and the columns there are.
    pub fn column(&self, name: &str) -> Result<Vec<f64>, NoColumnError> {
        let i = *self.index.get(name).ok_or_else(|| NoColumnError {
            name: name.to_owned(),
            path: self.path.clone(),
            columns: self.names(),
        })?;
        Ok(self.columns[i].clone())
    }

    /// The header names in file order.
    pub fn names(&self) -> Vec<String> {
        let mut names: Vec<(usize, String)> = self.index.iter().map(|(k, v)| (*v, k.clone())).collect();
        names.sort();
        names.into_iter().map(|(_, n)| n).collect()
    }
}

/// Appends a binary row's 8-byte numbers, each decoded by `decode`, to their columns.
fn push_row(columns: &mut [Vec<f64>], row: &[u8], decode: fn([u8; 8]) -> f64) {
    for (column, cell) in columns.iter_mut().zip(row.chunks_exact(binary_twin::NUMBER_BYTES)) {
        column.push(decode(cell.try_into().expect("chunks of 8 bytes")));
    }
}

/// The columns of the record file `csv` (`"timing.csv"`, `"controller.csv"`) of the run folder
/// `dir`: from its binary twin where the twin holds the `rows_written` rows the process's stats
/// say the CSV holds, else from the CSV. The same numbers either way; the twin saves parsing
/// them (`pair_runtime::records::binary_twin`).
pub fn read_record(dir: &Path, csv: &str, rows_written: Option<u64>) -> Result<Columns, ReadColumnsError> {
    let twin = binary_twin::of_csv(csv).zip(rows_written);
    match twin.and_then(|(twin, rows)| Columns::read_twin(&binary_twin::path(dir, twin), &dir.join(csv), rows)) {
        Some(columns) => Ok(columns),
        None => Columns::read(&dir.join(csv)),
    }
}

/// The column index and the width given by the header line `line` of the file `path`.
fn read_header(path: &Path, line: &[u8]) -> Result<(HashMap<String, usize>, usize), ReadColumnsError> {
    let mut names = csv::StringRecord::new();
    csv::ReaderBuilder::new()
        .has_headers(false)
        .from_reader(line)
        .read_record(&mut names)
        .map_err(|source| ReadColumnsError::Line { path: path.to_owned(), line: 1, source })?;
    Ok((names.iter().enumerate().map(|(i, h)| (h.to_owned(), i)).collect(), names.len()))
}

/// The controller's per-step log of the run folder `dir`: `controller.f64` where the run wrote
/// its log in binary rows (`launch --f64-log`), else `controller.csv`.
///
/// `csv_rows` is the rows the controller's stats say `controller.csv` holds, if known: where its
/// binary twin holds as many, the twin is read instead ([`read_record`]).
pub fn read_controller_log(dir: &Path, csv_rows: Option<u64>) -> Result<Columns, ReadColumnsError> {
    use controller::diagnostics_log::{CSV_NAME, F64_ROWS_NAME};
    let binary = dir.join(F64_ROWS_NAME);
    if binary.exists() { Columns::read_f64_rows(&binary) } else { read_record(dir, CSV_NAME, csv_rows) }
}

/// Parts of at least 1 MiB, one per CPU, at most four.
fn parts_for(bytes: usize) -> usize {
    let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
    cpus.min(4).min(bytes / (1 << 20) + 1)
}

/// Bytes `start..end` of a file, read by position, so that threads share one open file.
struct FilePart<'a> {
    file: &'a File,
    at: u64,
    end: u64,
}

impl<'a> FilePart<'a> {
    fn new(file: &'a File, start: u64, end: u64) -> Self {
        Self { file, at: start, end }
    }
}

impl Read for FilePart<'_> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let room = (self.end.saturating_sub(self.at)).min(buf.len() as u64) as usize;
        if room == 0 {
            return Ok(0);
        }
        let n = self.file.read_at(&mut buf[..room], self.at)?;
        self.at += n as u64;
        Ok(n)
    }
}

/// The body `start..end` of `file` cut into up to `parts` ranges of about equal size, each
/// ending at a line end (the last at `end`).
fn split_at_line_ends(file: &File, start: u64, end: u64, parts: usize) -> std::io::Result<Vec<(u64, u64)>> {
    let mut ranges = Vec::with_capacity(parts);
    let mut from = start;
    for k in 1..parts as u64 {
        let target = (start + (end - start) * k / parts as u64).max(from);
        // The first line end at or after the target: read forward a window at a time.
        let mut window = BufReader::with_capacity(1 << 16, FilePart::new(file, target, end));
        let mut skipped = Vec::new();
        if window.read_until(b'\n', &mut skipped)? == 0 || !skipped.ends_with(b"\n") {
            break;
        }
        let cut = target + skipped.len() as u64;
        ranges.push((from, cut));
        from = cut;
    }
    ranges.push((from, end));
    Ok(ranges)
}

/// The line ends in `part`.
fn count_line_ends(mut part: FilePart<'_>) -> std::io::Result<u64> {
    let mut buf = vec![0; 1 << 16];
    let mut count = 0;
    loop {
        let n = part.read(&mut buf)?;
        if n == 0 {
            return Ok(count);
        }
        count += buf[..n].iter().filter(|&&b| b == b'\n').count() as u64;
    }
}

/// The first bad line of a part, before its line number is known.
enum BadLine {
    /// Another number of cells than the header has.
    Width { cells: usize, expected: usize },
    /// A cell that is not a number.
    NotANumber(String),
    /// What the CSV reader could not read.
    Csv(csv::Error),
}

impl BadLine {
    fn into_error(self, path: &Path, line: u64) -> ReadColumnsError {
        let path = path.to_owned();
        match self {
            Self::Width { cells, expected } => ReadColumnsError::Width { path, line, cells, expected },
            Self::NotANumber(cell) => ReadColumnsError::NotANumber { path, line, cell },
            Self::Csv(source) => ReadColumnsError::Line { path, line, source },
        }
    }
}

/// One part's rows, column by column, up to its first bad line.
struct PartRows {
    columns: Vec<Vec<f64>>,
    rows: usize,
    /// The first bad line: its index among the part's lines (0-based), and what was wrong.
    bad: Option<(u64, BadLine)>,
}

/// Parses the rows of `part`, each of `width` numbers.
fn read_rows(part: FilePart<'_>, width: usize) -> PartRows {
    let capacity = ((part.end - part.at) / 16) as usize / width.max(1);
    // Flexible: a row of another width is reported as such, with its line in the whole file.
    let mut reader =
        csv::ReaderBuilder::new().has_headers(false).flexible(true).buffer_capacity(1 << 16).from_reader(part);
    let mut rows = PartRows { columns: vec![Vec::with_capacity(capacity); width], rows: 0, bad: None };
    // One record reused for every line, its bytes parsed in place.
    let mut record = csv::ByteRecord::new();
    loop {
        let at = reader.position().line().saturating_sub(1);
        match reader.read_byte_record(&mut record) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => {
                rows.bad = Some((at, BadLine::Csv(e)));
                break;
            }
        }
        // The line the record started on (the reader skips empty lines).
        let at = record.position().map_or(at, |p| p.line().saturating_sub(1));
        if record.len() != width {
            rows.bad = Some((at, BadLine::Width { cells: record.len(), expected: width }));
            break;
        }
        for (column, cell) in rows.columns.iter_mut().zip(record.iter()) {
            match std::str::from_utf8(cell).ok().and_then(|c| c.parse::<f64>().ok()) {
                Some(value) => column.push(value),
                None => {
                    rows.bad = Some((at, BadLine::NotANumber(String::from_utf8_lossy(cell).into_owned())));
                    return rows;
                }
            }
        }
        rows.rows += 1;
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_column_and_a_cell_that_is_not_a_number_are_named_with_their_file() {
        let path = std::env::temp_dir().join(format!("run-folder-columns-{}.csv", std::process::id()));
        std::fs::write(&path, "a,b\n1,2\n3,inf\n").unwrap();
        let columns = Columns::read(&path).unwrap();
        assert_eq!(columns.column("b").unwrap()[1], f64::INFINITY);
        let err = columns.column("c").unwrap_err();
        assert!(err.to_string().ends_with("has no column \"c\" (its columns: a, b)"), "{err}");
        std::fs::write(&path, "a,b\n1,2\n3,x\n").unwrap();
        let err = Columns::read(&path).unwrap_err();
        assert!(matches!(&err, ReadColumnsError::NotANumber { line: 3, cell, .. } if cell == "x"), "{err}");
        assert!(err.to_string().contains("line 3: \"x\" is not a number"), "{err}");
        std::fs::write(&path, "a,b\n1,2\n3\n").unwrap();
        let err = Columns::read(&path).unwrap_err();
        assert!(err.to_string().ends_with("line 3: 1 cells, the header has 2"), "{err}");
        std::fs::remove_file(&path).unwrap();
    }

    /// The binary rows of a log give the columns its CSV gives, bit for bit, and a file cut
    /// mid-row is refused with what a row should be.
    #[test]
    fn binary_rows_give_the_columns_of_the_same_rows_as_csv() {
        use controller::diagnostics_log::{LogRecord, csv_header};
        let dir = std::env::temp_dir().join(format!("run-folder-f64-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (mut text, mut binary) = (format!("{}\n", csv_header(6)).into_bytes(), Vec::new());
        binary.extend_from_slice(&text);
        let mut record = LogRecord::default();
        for k in 0..500u64 {
            record.cycle = k;
            record.diagnostics.time_s = k as f64 * 1e-3;
            record.output.status.0 = (k % 3) as u32;
            let v = (k as f64 + 0.5).sqrt() / 7.0;
            record.diagnostics.q_err_rad = [v, -v, v * 1e-9, -0.0, 1.0 / (k as f64 + 1.0), 3.0];
            record.diagnostics.alpha_q = [f64::INFINITY; 6];
            record.output.tau_nm = [v * 1e12, -v, 0.0, 1e-310, v, -v * 3.0];
            record.write_csv_row(&mut text).unwrap();
            record.write_f64_row(&mut binary);
        }
        std::fs::write(dir.join("controller.csv"), &text).unwrap();
        let from_text = read_controller_log(&dir, None).unwrap();
        std::fs::write(dir.join(controller::diagnostics_log::F64_ROWS_NAME), &binary).unwrap();
        let from_binary = read_controller_log(&dir, None).unwrap();
        assert_eq!(from_binary.path, dir.join("controller.f64"), "the binary log is preferred");
        assert_eq!((from_binary.len(), from_binary.names()), (500, from_text.names()));
        for name in from_text.names() {
            let bits = |c: &Columns| c.column(&name).unwrap().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&from_binary), bits(&from_text), "column {name}");
        }
        binary.truncate(binary.len() - 8);
        std::fs::write(dir.join("controller.f64"), &binary).unwrap();
        let err = read_controller_log(&dir, None).unwrap_err();
        assert!(err.to_string().contains("not whole rows of 39 numbers (312 bytes each)"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_twin_is_read_in_place_of_its_csv_only_when_it_holds_every_row_the_csv_holds() {
        let dir = std::env::temp_dir().join(format!("run-folder-twin-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join(binary_twin::DIR)).unwrap();
        let header = "cycle,wake_ns\n";
        let (mut text, mut twin, mut other) =
            (header.to_owned(), header.as_bytes().to_vec(), header.as_bytes().to_vec());
        // Stamps beyond f64's exact integers: the twin's u64 gives the f64 the text parses to.
        let rows: Vec<[u64; 2]> = (0..300u64).map(|k| [k, 1_766_637_000_123_456_789 + k * 999_983]).collect();
        for row in &rows {
            text.push_str(&format!("{},{}\n", row[0], row[1]));
            row.iter().for_each(|v| twin.extend_from_slice(&v.to_le_bytes()));
            row.iter().for_each(|v| other.extend_from_slice(&(v + 1).to_le_bytes()));
        }
        std::fs::write(dir.join("timing.csv"), &text).unwrap();
        let twin_path = binary_twin::path(&dir, binary_twin::TIMING);
        let bits = |c: &Columns| c.columns.iter().flatten().map(|v| v.to_bits()).collect::<Vec<_>>();
        let from_text = Columns::read(&dir.join("timing.csv")).unwrap();
        std::fs::write(&twin_path, &twin).unwrap();
        let from_twin = read_record(&dir, "timing.csv", Some(300)).unwrap();
        assert_eq!(bits(&from_twin), bits(&from_text));
        assert_eq!((from_twin.path.clone(), from_twin.names()), (dir.join("timing.csv"), from_text.names()));
        // A twin of other numbers shows which file was read.
        std::fs::write(&twin_path, &other).unwrap();
        assert_ne!(bits(&read_record(&dir, "timing.csv", Some(300)).unwrap()), bits(&from_text), "the twin is read");
        for (rows, why) in [(Some(301), "a twin short of the CSV's rows"), (None, "rows unknown")] {
            assert_eq!(
                bits(&read_record(&dir, "timing.csv", rows).unwrap()),
                bits(&from_text),
                "{why}: the CSV is read"
            );
        }
        other.pop();
        std::fs::write(&twin_path, &other).unwrap();
        assert_eq!(
            bits(&read_record(&dir, "timing.csv", Some(300)).unwrap()),
            bits(&from_text),
            "a cut twin is not read"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// A file large enough to be read in parts (several MiB) reads as one, and its first bad
    /// line is named by its line in the whole file, whichever part it falls in.
    #[test]
    fn a_file_read_in_parts_gives_every_row_in_order_and_the_first_bad_line_of_the_file() {
        let path = std::env::temp_dir().join(format!("run-folder-parts-{}.csv", std::process::id()));
        let rows = 300_000;
        let mut text = String::from("k,v,w\n");
        for k in 0..rows {
            text.push_str(&format!("{k},{},{}\n", k as f64 * 0.25, -(k as f64)));
        }
        assert!(text.len() > 4 << 20, "{} bytes: large enough for four parts", text.len());
        std::fs::write(&path, &text).unwrap();
        let file = File::open(&path).unwrap();
        let ranges = split_at_line_ends(&file, 6, text.len() as u64, 4).unwrap();
        assert_eq!(ranges.len(), 4);
        assert!(ranges.windows(2).all(|w| w[0].1 == w[1].0 && text.as_bytes()[w[0].1 as usize - 1] == b'\n'));
        let columns = Columns::read(&path).unwrap();
        assert_eq!(columns.len(), rows);
        let (k, v) = (columns.column("k").unwrap(), columns.column("v").unwrap());
        assert!(k.iter().enumerate().all(|(i, x)| *x == i as f64), "every row once, in file order");
        assert!(v.iter().enumerate().all(|(i, x)| *x == i as f64 * 0.25));
        // Bad lines late in the file (in the last part) and early (in the first): the first is
        // named, with its line in the file (row k is line k + 2).
        for (bad_row, also_bad) in [(rows - 5, None), (290_000, Some(12)), (7, Some(299_000))] {
            let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
            lines[bad_row + 1] = format!("{bad_row},oops,0");
            if let Some(other) = also_bad {
                lines[other + 1] = format!("{other},1");
            }
            std::fs::write(&path, lines.join("\n") + "\n").unwrap();
            let err = Columns::read(&path).unwrap_err();
            let first = also_bad.map_or(bad_row, |o| o.min(bad_row));
            assert!(err.to_string().contains(&format!("line {}: ", first + 2)), "{err} (row {first})");
        }
        std::fs::remove_file(&path).unwrap();
    }
}
