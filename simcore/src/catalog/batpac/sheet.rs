//! A small CSV reader for the BatPaC tables: string cells kept as printed, typed reads whose errors
//! name the file, the 1-based line (the header is line 1) and the column.

use crate::error::{Error, Result};

/// A parsed CSV file.
#[derive(Debug, Clone)]
pub(crate) struct Sheet {
    file: String,
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Sheet {
    /// Parses CSV text with a header row.
    pub fn parse(file: &str, text: &str) -> Result<Self> {
        let mut rdr = csv::ReaderBuilder::new()
            .has_headers(true)
            .from_reader(text.as_bytes());
        let parse_error = |line: usize, e: csv::Error| Error::Parse {
            file: file.to_string(),
            line,
            reason: e.to_string(),
        };
        let header = rdr
            .headers()
            .map_err(|e| parse_error(1, e))?
            .iter()
            .map(str::to_string)
            .collect();
        let mut rows = Vec::new();
        for (i, rec) in rdr.records().enumerate() {
            let rec = rec.map_err(|e| parse_error(i + 2, e))?;
            rows.push(rec.iter().map(str::to_string).collect());
        }
        Ok(Self {
            file: file.to_string(),
            header,
            rows,
        })
    }

    /// Number of data rows.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Column index by name.
    pub fn col(&self, column: &str) -> Result<usize> {
        self.header
            .iter()
            .position(|h| h == column)
            .ok_or_else(|| self.error(1, format!("no column `{column}`")))
    }

    /// The cell as printed (the csv crate gives every row the header's length).
    pub fn cell(&self, row: usize, col: usize) -> &str {
        self.rows[row][col].as_str()
    }

    /// A finite number.
    pub fn num(&self, row: usize, col: usize) -> Result<f64> {
        let cell = self.cell(row, col).trim();
        cell.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| self.cell_error(row, col, "is not a finite number"))
    }

    /// A finite number greater than zero.
    pub fn positive(&self, row: usize, col: usize) -> Result<f64> {
        let v = self.num(row, col)?;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(self.cell_error(row, col, "must be greater than zero"))
        }
    }

    /// A positive number, or `None` for an empty cell.
    pub fn optional_positive(&self, row: usize, col: usize) -> Result<Option<f64>> {
        if self.cell(row, col).trim().is_empty() {
            Ok(None)
        } else {
            self.positive(row, col).map(Some)
        }
    }

    /// A whole count of at least one.
    pub fn count(&self, row: usize, col: usize) -> Result<u32> {
        self.cell(row, col)
            .trim()
            .parse::<u32>()
            .ok()
            .filter(|&n| n > 0)
            .ok_or_else(|| self.cell_error(row, col, "is not a whole number of at least 1"))
    }

    /// The first row whose cells in `cols` equal `keys`.
    pub fn find(&self, cols: &[usize], keys: &[&str]) -> Result<usize> {
        self.rows
            .iter()
            .position(|r| cols.iter().zip(keys).all(|(&c, k)| r[c] == *k))
            .ok_or_else(|| self.error(0, format!("no row for `{}`", keys.join("` / `"))))
    }

    /// A parse error at a line of this file.
    pub fn error(&self, line: usize, reason: String) -> Error {
        Error::Parse {
            file: self.file.clone(),
            line,
            reason,
        }
    }

    fn cell_error(&self, row: usize, col: usize, what: &str) -> Error {
        self.error(
            row + 2,
            format!(
                "`{}` in column `{}` {what}",
                self.cell(row, col),
                self.header[col]
            ),
        )
    }
}
