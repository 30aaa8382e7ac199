//! Markdown tables for the reports (`comparison.md`, `report.md`, `summary.md`): one way to lay
//! out a header, its rule and the rows.

/// A Markdown table being built: a header, then rows of cells.
#[derive(Debug, Clone, Default)]
pub struct MarkdownTable {
    text: String,
}

impl MarkdownTable {
    /// A table with these column headers.
    pub fn new<I>(header: I) -> Self
    where
        I: IntoIterator,
        I::Item: AsRef<str>,
    {
        let mut t = Self::default();
        let n = t.push_row(header);
        t.text.push('|');
        t.text.push_str(&"---|".repeat(n));
        t.text.push('\n');
        t
    }

    /// Add a row (an empty cell is written as `| |`).
    pub fn row<I>(&mut self, cells: I) -> &mut Self
    where
        I: IntoIterator,
        I::Item: AsRef<str>,
    {
        self.push_row(cells);
        self
    }

    fn push_row<I>(&mut self, cells: I) -> usize
    where
        I: IntoIterator,
        I::Item: AsRef<str>,
    {
        self.text.push('|');
        let mut n = 0;
        for c in cells {
            let c = c.as_ref();
            if !c.is_empty() {
                self.text.push(' ');
                self.text.push_str(c);
            }
            self.text.push_str(" |");
            n += 1;
        }
        self.text.push('\n');
        n
    }

    /// The table's text, ending with a newline.
    pub fn into_string(self) -> String {
        self.text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_header_its_rule_and_rows() {
        let mut t = MarkdownTable::new(["a", "b"]);
        t.row(["1", ""]).row(["x", "**y**"]);
        assert_eq!(
            t.into_string(),
            "| a | b |\n|---|---|\n| 1 | |\n| x | **y** |\n"
        );
    }
}
