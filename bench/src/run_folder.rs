//! Reading the files a plant/controller pair writes into its run folder.

use std::collections::HashMap;
use std::path::Path;

/// A CSV file as columns of numbers, looked up by header name.
#[derive(Debug, Clone, Default)]
pub struct Columns {
    index: HashMap<String, usize>,
    rows: Vec<Vec<f64>>,
}

impl Columns {
    /// Reads `path`; every cell must parse as a number (`inf` and `NaN` included).
    pub fn read(path: &Path) -> Result<Self, String> {
        let mut reader = csv::Reader::from_path(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let headers = reader.headers().map_err(|e| format!("{}: {e}", path.display()))?.clone();
        let index = headers.iter().enumerate().map(|(i, h)| (h.to_owned(), i)).collect();
        let mut rows = Vec::new();
        for (n, record) in reader.records().enumerate() {
            let record = record.map_err(|e| format!("{} line {}: {e}", path.display(), n + 2))?;
            let row = record
                .iter()
                .map(|c| {
                    c.parse::<f64>().map_err(|_| format!("{} line {}: {c:?} is not a number", path.display(), n + 2))
                })
                .collect::<Result<Vec<f64>, String>>()?;
            rows.push(row);
        }
        Ok(Self { index, rows })
    }

    /// Number of data rows.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether there are no data rows.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// Column `name`, or an error naming it.
    pub fn column(&self, name: &str) -> Result<Vec<f64>, String> {
        let i = *self.index.get(name).ok_or_else(|| format!("no column {name:?}"))?;
        Ok(self.rows.iter().map(|r| r[i]).collect())
    }

    /// The header names in file order.
    pub fn names(&self) -> Vec<String> {
        let mut names: Vec<(usize, String)> = self.index.iter().map(|(k, v)| (*v, k.clone())).collect();
        names.sort();
        names.into_iter().map(|(_, n)| n).collect()
    }
}
