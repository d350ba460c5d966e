//! `sweep.csv`: one row per finished point — its name, the swept values, then
//! [`RESULT_COLUMNS`]. While a sweep runs, rows are appended as points finish, each line
//! written whole and flushed, so that a killed sweep leaves every finished point on record; at
//! the end the file is rewritten in point order, so that the same sweep gives the same file
//! however it was run.

use super::axes::Grid;
use super::point_result::{PointResult, RESULT_COLUMNS};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The file name in a sweep's folder.
pub const FILE_NAME: &str = "sweep.csv";

/// Why `sweep.csv` could not be resumed, extended or written.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    /// A row could not be written as CSV.
    #[error("cannot write a row of {FILE_NAME}: {0}")]
    Encode(#[from] csv::Error),
    /// The table's header is another sweep's.
    #[error(
        "{} has other columns than this sweep's; it belongs to another sweep (move it away to start again)",
        path.display()
    )]
    AnotherSweep {
        /// `sweep.csv`.
        path: PathBuf,
    },
    /// A row names no point of this sweep.
    #[error("{}: {name:?} is not a point of this sweep", path.display())]
    NotAPoint {
        /// `sweep.csv`.
        path: PathBuf,
        /// The row's first cell.
        name: String,
    },
    /// The table (or its temporary copy) could not be read, opened or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// A finished point's row could not be appended.
    #[error("{}: cannot append point {point}: {source}", path.display())]
    Append {
        /// `sweep.csv`.
        path: PathBuf,
        /// The point's name.
        point: String,
        /// The operating system's reason.
        source: std::io::Error,
    },
}

/// A written `sweep.csv` could not be read.
#[derive(Debug, thiserror::Error)]
#[error("{}: {source}", path.display())]
pub struct ReadTableError {
    /// The table.
    pub path: PathBuf,
    /// What the CSV reader said (a missing file, a ragged row, …).
    pub source: csv::Error,
}

/// The header of `grid`'s table.
pub fn header(grid: &Grid) -> Vec<String> {
    let mut h = vec!["point".to_owned()];
    h.extend(grid.axes.iter().map(|a| a.key.clone()));
    h.extend(RESULT_COLUMNS.iter().map(|c| (*c).to_owned()));
    h
}

/// One CSV line (with its newline) of `cells`.
fn line(cells: &[String]) -> Result<String, TableError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(cells)?;
    let bytes = w.into_inner().map_err(|e| csv::Error::from(e.into_error()))?;
    // The cells are text, so are their quoted bytes.
    Ok(String::from_utf8_lossy(&bytes).into_owned())
}

/// The line of point `i` of `grid` with `result`.
pub fn row_line(grid: &Grid, i: usize, result: &PointResult) -> Result<String, TableError> {
    let mut cells = vec![grid.point_name(i)];
    cells.extend(grid.values(i).iter().map(f64::to_string));
    cells.extend(result.cells());
    line(&cells)
}

/// The point index a name such as `p0007` stands for in `grid`.
pub fn index_of(grid: &Grid, name: &str) -> Option<usize> {
    let i = name.strip_prefix('p')?.parse::<usize>().ok()?.checked_sub(1)?;
    (i < grid.len() && grid.point_name(i) == name).then_some(i)
}

/// The table of a sweep being run or collected.
pub struct SweepTable {
    path: PathBuf,
    grid: Grid,
    rows: BTreeMap<usize, String>,
    file: Option<std::fs::File>,
}

impl SweepTable {
    /// Opens `dir`'s table for appending, keeping the rows of an earlier, interrupted run. A
    /// last line without its newline (the run was killed while writing it) is dropped, and its
    /// point runs again.
    pub fn resume(dir: &Path, grid: &Grid) -> Result<Self, TableError> {
        let path = dir.join(FILE_NAME);
        let mut table = Self { path: path.clone(), grid: grid.clone(), rows: BTreeMap::new(), file: None };
        let expected = line(&header(grid))?;
        match std::fs::read_to_string(&path) {
            Ok(text) if !text.is_empty() => {
                let complete = match text.rfind('\n') {
                    Some(end) => &text[..=end],
                    None => "",
                };
                let mut lines = complete.split_inclusive('\n');
                if lines.next() != Some(expected.as_str()) {
                    return Err(TableError::AnotherSweep { path });
                }
                for l in lines {
                    let name = l.split(',').next().unwrap_or("");
                    let i = index_of(grid, name)
                        .ok_or_else(|| TableError::NotAPoint { path: path.clone(), name: name.to_owned() })?;
                    table.rows.insert(i, l.to_owned());
                }
            }
            Ok(_) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(source) => return Err(TableError::Io { path, source }),
        }
        // Rewritten now: the header, and no half line left for the appends to follow.
        table.rewrite()?;
        let file = std::fs::OpenOptions::new().append(true).open(&path);
        table.file = Some(file.map_err(|source| TableError::Io { path, source })?);
        Ok(table)
    }

    /// An empty table for `dir`, to be filled by [`insert`](Self::insert) and written by
    /// [`finish`](Self::finish) (collecting).
    pub fn new(dir: &Path, grid: &Grid) -> Self {
        Self { path: dir.join(FILE_NAME), grid: grid.clone(), rows: BTreeMap::new(), file: None }
    }

    /// Whether point `i` has its row.
    pub fn has(&self, i: usize) -> bool {
        self.rows.contains_key(&i)
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether no point has its row.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// Adds point `i`'s row, appended to the file at once when the table is being run.
    pub fn insert(&mut self, i: usize, result: &PointResult) -> Result<(), TableError> {
        let l = row_line(&self.grid, i, result)?;
        self.insert_line(i, l)
    }

    /// Adds point `i`'s row as [`row_line`] made it (a finished planned point's `row.csv`).
    pub fn insert_line(&mut self, i: usize, l: String) -> Result<(), TableError> {
        if let Some(file) = &mut self.file {
            file.write_all(l.as_bytes()).and_then(|()| file.flush()).map_err(|source| TableError::Append {
                path: self.path.clone(),
                point: self.grid.point_name(i),
                source,
            })?;
        }
        self.rows.insert(i, l);
        Ok(())
    }

    /// Writes the file in point order (through a temporary file, so that a reader never sees
    /// half of it).
    fn rewrite(&self) -> Result<(), TableError> {
        let mut text = line(&header(&self.grid))?;
        self.rows.values().for_each(|l| text.push_str(l));
        let tmp = self.path.with_extension("csv.tmp");
        std::fs::write(&tmp, text).map_err(|source| TableError::Io { path: tmp.clone(), source })?;
        std::fs::rename(&tmp, &self.path).map_err(|source| TableError::Io { path: self.path.clone(), source })
    }

    /// Writes the table in point order and returns its path.
    pub fn finish(mut self) -> Result<PathBuf, TableError> {
        self.file = None;
        self.rewrite()?;
        Ok(self.path)
    }
}

/// The columns of a written `sweep.csv` as numbers (`yes` 1, `no` 0, other words NaN), by name.
pub fn read_columns(path: &Path) -> Result<BTreeMap<String, Vec<f64>>, ReadTableError> {
    let error = |source| ReadTableError { path: path.to_path_buf(), source };
    let mut reader = csv::Reader::from_path(path).map_err(error)?;
    let names: Vec<String> = reader.headers().map_err(error)?.iter().map(str::to_owned).collect();
    let mut columns: BTreeMap<String, Vec<f64>> = names.iter().map(|n| (n.clone(), Vec::new())).collect();
    for record in reader.records() {
        let record = record.map_err(error)?;
        for (name, cell) in names.iter().zip(record.iter()) {
            let v = match cell {
                "yes" => 1.0,
                "no" => 0.0,
                c => c.parse().unwrap_or(f64::NAN),
            };
            columns.get_mut(name).expect("named").push(v);
        }
    }
    Ok(columns)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::axes::Axis;

    fn grid() -> Grid {
        Grid::new(vec![Axis::parse("a.b=1,2,3").unwrap()]).unwrap()
    }

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("sweep-table-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_half_written_last_line_is_dropped_and_its_point_runs_again() {
        let dir = scratch("half");
        let g = grid();
        let head = line(&header(&g)).unwrap();
        std::fs::write(dir.join(FILE_NAME), format!("{head}p0002,2,yes\np0001,1,n")).unwrap();
        let table = SweepTable::resume(&dir, &g).unwrap();
        assert!(table.has(1) && !table.has(0) && !table.has(2));
        let text = std::fs::read_to_string(dir.join(FILE_NAME)).unwrap();
        assert_eq!(text, format!("{head}p0002,2,yes\n"));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_table_of_another_sweep_is_refused() {
        let dir = scratch("other");
        std::fs::write(dir.join(FILE_NAME), "point,x.y,holds\np0001,1,yes\n").unwrap();
        let e = SweepTable::resume(&dir, &grid()).err().unwrap().to_string();
        assert!(e.contains("another sweep"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
