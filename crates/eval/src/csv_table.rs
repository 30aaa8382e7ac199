//! Every CSV table windarena writes goes through the `csv` crate (a field is quoted when it
//! needs to be), built row by row. Numbers are written with Rust's `Display`: the shortest text
//! that parses back to the same f64.

use std::fmt::Display;

/// A CSV table being written: add fields to the current row, end it, take the text.
pub struct CsvTable {
    writer: csv::Writer<Vec<u8>>,
    row: Vec<String>,
}

impl Default for CsvTable {
    fn default() -> Self {
        Self::new()
    }
}

impl CsvTable {
    /// An empty table (its first row is the header).
    pub fn new() -> Self {
        Self {
            writer: csv::WriterBuilder::new()
                .flexible(true)
                .from_writer(Vec::new()),
            row: Vec::new(),
        }
    }

    /// Append a field to the current row.
    pub fn field(&mut self, value: impl Display) -> &mut Self {
        self.row.push(value.to_string());
        self
    }

    /// Append one field per value.
    pub fn fields<I>(&mut self, values: I) -> &mut Self
    where
        I: IntoIterator,
        I::Item: Display,
    {
        self.row.extend(values.into_iter().map(|v| v.to_string()));
        self
    }

    /// Append a number, or an empty field for NaN (a value that does not exist, such as an
    /// interval of a single seed).
    pub fn number(&mut self, value: f64) -> &mut Self {
        self.row.push(if value.is_nan() {
            String::new()
        } else {
            value.to_string()
        });
        self
    }

    /// End the current row.
    pub fn end_row(&mut self) {
        self.writer
            .write_record(&self.row)
            .expect("writing CSV to memory cannot fail");
        self.row.clear();
    }

    /// The table's text.
    pub fn into_string(self) -> String {
        assert!(self.row.is_empty(), "a CSV row was left unfinished");
        let bytes = self
            .writer
            .into_inner()
            .expect("flushing CSV to memory cannot fail");
        String::from_utf8(bytes).expect("CSV of strings is UTF-8")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_comma_separated_lines_quoted_only_where_needed() {
        let mut t = CsvTable::new();
        t.fields(["a", "b", "c"]).end_row();
        t.field("P0").field(0.1 + 0.2).number(f64::NAN).end_row();
        t.field("x,y").field("say \"hi\"").field(-0.0).end_row();
        assert_eq!(
            t.into_string(),
            "a,b,c\nP0,0.30000000000000004,\n\"x,y\",\"say \"\"hi\"\"\",-0\n"
        );
    }
}
