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

/// The CSV: a header line of the names, then a line per row, written by the `csv` crate
/// (RFC 4180: a field is quoted where it must be, so a scene whose name holds a comma is one
/// field).
pub fn csv<'a, T: 'a>(columns: &[Column<T>], rows: impl IntoIterator<Item = &'a T>) -> String {
    csv_with(columns, rows, &[])
}

/// `csv` with `shared` columns after the others, each the same on every row (what the whole
/// run shares: its machine and version).
pub fn csv_with<'a, T: 'a>(
    columns: &[Column<T>],
    rows: impl IntoIterator<Item = &'a T>,
    shared: &[(&str, String)],
) -> String {
    let cells: Vec<Cell<T>> = columns.iter().filter_map(|c| c.csv).collect();
    let names = cells.iter().map(|c| c.0.to_string()).chain(shared.iter().map(|c| c.0.to_string()));
    let header: Vec<String> = names.collect();
    let lines = rows.into_iter().map(|row| {
        let own = cells.iter().map(|c| (c.1)(row));
        own.chain(shared.iter().map(|c| c.1.clone())).collect::<Vec<String>>()
    });
    records(std::iter::once(header).chain(lines))
}

/// CSV text of `records`, each a list of fields (the first, the header, is written like any).
pub fn records<R: IntoIterator<Item = F>, F: AsRef<[u8]>>(
    records: impl IntoIterator<Item = R>,
) -> String {
    let mut writer = ::csv::WriterBuilder::new().flexible(true).from_writer(Vec::new());
    for record in records {
        // Into memory, a write cannot fail.
        let _ = writer.write_record(record);
    }
    let bytes = writer.into_inner().unwrap_or_default();
    // Every field came from a `str`, and the writer adds only ASCII.
    String::from_utf8(bytes).unwrap_or_default()
}

/// The records of a CSV text (RFC 4180: quoted fields may hold commas, doubled quotes and
/// line breaks), each a list of fields, read by the `csv` crate; blank lines are skipped, and
/// reading stops at a record it cannot read.
pub fn parse(text: &str) -> Vec<Vec<String>> {
    let mut reader =
        ::csv::ReaderBuilder::new().has_headers(false).flexible(true).from_reader(text.as_bytes());
    let mut out = Vec::new();
    for record in reader.records() {
        let Ok(record) = record else { break };
        out.push(record.iter().map(str::to_string).collect());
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
        let named: [Column<&str>; 2] =
            [Column::csv(("scene", |r| r.to_string())), Column::csv(("n", |_| "1".into()))];
        let text = csv(&named, &["a,b.toml", "say \"hi\"", "two\nlines", "plain"]);
        assert_eq!(
            text,
            "scene,n\n\"a,b.toml\",1\n\"say \"\"hi\"\"\",1\n\"two\nlines\",1\nplain,1\n"
        );
        let records = parse(&text);
        assert_eq!(records.len(), 5);
        assert!(records.iter().all(|r| r.len() == 2), "{records:?}");
        assert_eq!(records[1][0], "a,b.toml");
        assert_eq!(records[2][0], "say \"hi\"");
        assert_eq!(records[3][0], "two\nlines");
        assert_eq!(
            markdown(&columns, &rows),
            "| time ms | note |\n|---|---|\n| 2.50 | * |\n| 0.12 |  |\n"
        );
    }
}
