//! Plain-text tables aligned for a terminal: the first column left-aligned,
//! the others right-aligned, optional labels spanning blocks of columns.

pub enum Row {
    Cells(Vec<String>),
    /// A line of its own (a group name), not aligned.
    Title(String),
}

#[derive(Default)]
pub struct Table {
    /// Labels over blocks of columns after the first: (label, number of columns).
    pub spans: Vec<(String, usize)>,
    pub header: Vec<String>,
    pub rows: Vec<Row>,
    /// How many leading columns are text (left-aligned); at least the first.
    pub text_columns: usize,
}

const GAP: &str = "  ";
const BLOCK_GAP: &str = "  |  ";

impl Table {
    pub fn new(header: &[&str]) -> Table {
        Table {
            header: header.iter().map(|s| s.to_string()).collect(),
            ..Table::default()
        }
    }

    pub fn row(&mut self, cells: Vec<String>) {
        self.rows.push(Row::Cells(cells));
    }

    pub fn title(&mut self, text: impl Into<String>) {
        self.rows.push(Row::Title(text.into()));
    }

    /// Column index → whether a block boundary sits just before it.
    fn block_starts(&self, ncols: usize) -> Vec<bool> {
        let mut starts = vec![false; ncols + 1];
        let mut col = 1;
        for (_, n) in &self.spans {
            if col < starts.len() {
                starts[col] = true;
            }
            col += n;
        }
        starts
    }

    pub fn render(&self) -> String {
        let ncols = self
            .rows
            .iter()
            .filter_map(|r| match r {
                Row::Cells(c) => Some(c.len()),
                Row::Title(_) => None,
            })
            .chain([self.header.len()])
            .max()
            .unwrap_or(0);
        let width = |s: &str| s.chars().count();
        let mut widths = vec![0usize; ncols];
        for cells in std::iter::once(&self.header).chain(self.rows.iter().filter_map(|r| match r {
            Row::Cells(c) => Some(c),
            Row::Title(_) => None,
        })) {
            for (i, c) in cells.iter().enumerate() {
                widths[i] = widths[i].max(width(c));
            }
        }
        let starts = self.block_starts(ncols);
        let sep = |i: usize| if starts[i] { BLOCK_GAP } else { GAP };
        // Widen a block's last column if its label is longer than the block.
        let mut col = 1;
        for (label, n) in &self.spans {
            let end = (col + n).min(ncols);
            if col < end {
                let inner: usize =
                    widths[col..end].iter().sum::<usize>() + GAP.len() * (end - col - 1);
                if width(label) > inner {
                    widths[end - 1] += width(label) - inner;
                }
            }
            col += n;
        }

        let line = |cells: &[String]| {
            let mut s = String::new();
            for (i, w) in widths.iter().enumerate() {
                let c = cells.get(i).map(String::as_str).unwrap_or("");
                if i > 0 {
                    s.push_str(sep(i));
                }
                if i < self.text_columns.max(1) {
                    s.push_str(&format!("{c:<w$}"));
                } else {
                    s.push_str(&format!("{c:>w$}"));
                }
            }
            s.trim_end().to_string()
        };

        let mut out = String::new();
        if !self.spans.is_empty() && ncols > 0 {
            let mut s = " ".repeat(widths[0]);
            let mut col = 1;
            for (label, n) in &self.spans {
                let end = (col + n).min(ncols);
                if col >= end {
                    break;
                }
                let inner: usize =
                    widths[col..end].iter().sum::<usize>() + GAP.len() * (end - col - 1);
                s.push_str(sep(col));
                s.push_str(&format!("{label:^inner$}"));
                col += n;
            }
            out.push_str(s.trim_end());
            out.push('\n');
        }
        let header = line(&self.header);
        let rule_len =
            widths.iter().sum::<usize>() + (1..ncols).map(|i| sep(i).len()).sum::<usize>();
        out.push_str(&header);
        out.push('\n');
        out.push_str(&"-".repeat(rule_len));
        out.push('\n');
        for r in &self.rows {
            match r {
                Row::Cells(c) => out.push_str(&line(c)),
                Row::Title(t) => out.push_str(t),
            }
            out.push('\n');
        }
        out
    }
}

/// A number with `decimals` places, or `-` when absent.
pub fn num(v: Option<f64>, decimals: usize) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x:.decimals$}"),
        _ => "-".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_line_up() {
        let mut t = Table::new(&["joint", "mean", "max"]);
        t.spans = vec![("paper".into(), 2)];
        t.title("limb joints");
        t.row(vec!["elbow_l".into(), "1.25".into(), "10.50".into()]);
        t.row(vec!["knee_r".into(), "-".into(), "3.00".into()]);
        let text = t.render();
        let lines: Vec<&str> = text.lines().collect();
        assert!(lines[0].contains("paper"));
        // Right-aligned numbers end in the same column.
        let end = |l: &str| l.len();
        assert_eq!(end(lines[4]), end(lines[5]));
        assert!(lines[4].starts_with("elbow_l"));
        assert_eq!(num(None, 2), "-");
        assert_eq!(num(Some(1.0 / 3.0), 2), "0.33");
    }
}
