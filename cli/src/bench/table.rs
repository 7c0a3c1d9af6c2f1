//! Results tables written once: each column names itself and formats its cell, for the CSV
//! file, the Markdown report, or both, so that a table's columns are listed in one place.

use std::fmt::Write as _;

/// How one column appears in one form: its heading and its cell.
pub type Cell<T> = (&'static str, fn(&T) -> String);

/// One column of a table: in the CSV (name, value), in Markdown (heading, value), or both.
pub struct Column<T> {
    pub csv: Option<Cell<T>>,
    pub markdown: Option<Cell<T>>,
}

impl<T> Column<T> {
    /// A column in both forms.
    pub const fn both(csv: Cell<T>, markdown: Cell<T>) -> Self {
        Column { csv: Some(csv), markdown: Some(markdown) }
    }

    /// A column of the CSV only (the Markdown report leaves it out for brevity).
    pub const fn csv(csv: Cell<T>) -> Self {
        Column { csv: Some(csv), markdown: None }
    }

    /// A column of the Markdown report only.
    pub const fn markdown(markdown: Cell<T>) -> Self {
        Column { csv: None, markdown: Some(markdown) }
    }
}

/// The CSV: a header line of the names, then a line per row.
pub fn csv<'a, T: 'a>(columns: &[Column<T>], rows: impl IntoIterator<Item = &'a T>) -> String {
    let cells: Vec<Cell<T>> = columns.iter().filter_map(|c| c.csv).collect();
    let mut out = cells.iter().map(|c| c.0).collect::<Vec<_>>().join(",");
    out.push('\n');
    for row in rows {
        let _ = writeln!(out, "{}", cells.iter().map(|c| (c.1)(row)).collect::<Vec<_>>().join(","));
    }
    out
}

/// A Markdown table: the headings, the rule, then a line per row.
pub fn markdown<'a, T: 'a>(columns: &[Column<T>], rows: impl IntoIterator<Item = &'a T>) -> String {
    let cells: Vec<Cell<T>> = columns.iter().filter_map(|c| c.markdown).collect();
    let line = |values: Vec<String>| format!("| {} |\n", values.join(" | "));
    let mut out = line(cells.iter().map(|c| c.0.to_string()).collect());
    let _ = writeln!(out, "|{}", "---|".repeat(cells.len()));
    for row in rows {
        out.push_str(&line(cells.iter().map(|c| (c.1)(row)).collect()));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_column_list_gives_both_tables() {
        let columns: [Column<(u32, f64)>; 3] = [
            Column::csv(("id", |r| r.0.to_string())),
            Column::both(("ms", |r| format!("{:.4}", r.1)), ("time ms", |r| format!("{:.2}", r.1))),
            Column::markdown(("note", |r| if r.0 == 1 { "*".into() } else { String::new() })),
        ];
        let rows = [(1, 2.5), (2, 0.125)];
        assert_eq!(csv(&columns, &rows), "id,ms\n1,2.5000\n2,0.1250\n");
        assert_eq!(
            markdown(&columns, &rows),
            "| time ms | note |\n|---|---|\n| 2.50 | * |\n| 0.12 |  |\n"
        );
    }
}
