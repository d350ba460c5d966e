//! Reading the files a plant/controller pair writes into its run folder.

use std::collections::HashMap;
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
    /// A line could not be read as CSV (the header included): unreadable, or another number of
    /// cells than the header has.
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
    pub fn read(path: &Path) -> Result<Self, ReadColumnsError> {
        let mut reader =
            csv::Reader::from_path(path).map_err(|source| ReadColumnsError::Open { path: path.to_owned(), source })?;
        let headers = reader
            .headers()
            .map_err(|source| ReadColumnsError::Line { path: path.to_owned(), line: 1, source })?
            .clone();
        let index = headers.iter().enumerate().map(|(i, h)| (h.to_owned(), i)).collect();
        let mut columns: Vec<Vec<f64>> = vec![Vec::new(); headers.len()];
        // One record reused for every line, its bytes parsed in place: reading a run's 28 MB
        // `controller.csv` was most of the time `launch` takes after the run.
        let mut record = csv::ByteRecord::new();
        for n in 2.. {
            let more = reader.read_byte_record(&mut record).map_err(|source| ReadColumnsError::Line {
                path: path.to_owned(),
                line: n,
                source,
            })?;
            if !more {
                break;
            }
            for (column, cell) in columns.iter_mut().zip(record.iter()) {
                let value = std::str::from_utf8(cell).ok().and_then(|c| c.parse::<f64>().ok());
                column.push(value.ok_or_else(|| ReadColumnsError::NotANumber {
                    path: path.to_owned(),
                    line: n,
                    cell: String::from_utf8_lossy(cell).into_owned(),
                })?);
            }
        }
        Ok(Self { path: path.to_owned(), index, columns })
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
        std::fs::remove_file(&path).unwrap();
    }
}
