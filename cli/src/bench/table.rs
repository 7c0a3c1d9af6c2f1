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

/// The CSV: a header line of the names, then a line per row, every field quoted where it
/// must be (RFC 4180): a scene whose name holds a comma is one field.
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
    let names = cells.iter().map(|c| field(c.0)).chain(shared.iter().map(|c| field(c.0)));
    let mut out = names.collect::<Vec<_>>().join(",");
    out.push('\n');
    let tail: String = shared.iter().map(|c| format!(",{}", field(&c.1))).collect();
    for row in rows {
        let line = cells.iter().map(|c| field(&(c.1)(row)).into_owned()).collect::<Vec<_>>();
        let _ = writeln!(out, "{}{tail}", line.join(","));
    }
    out
}

/// One CSV field: as it is, or in double quotes (a quote doubled) where it holds a comma, a
/// quote or a line break.
pub fn field(text: &str) -> std::borrow::Cow<'_, str> {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\"")).into()
    } else {
        text.into()
    }
}

/// The records of a CSV text (RFC 4180: quoted fields may hold commas, doubled quotes and
/// line breaks), each a list of fields; blank lines are skipped.
pub fn parse(text: &str) -> Vec<Vec<String>> {
    let (mut records, mut record, mut field) = (Vec::new(), Vec::new(), String::new());
    let (mut quoted, mut chars) = (false, text.chars().peekable());
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                chars.next();
                field.push('"');
            }
            (true, '"') => quoted = false,
            (true, c) => field.push(c),
            (false, '"') => quoted = true,
            (false, ',') => record.push(std::mem::take(&mut field)),
            (false, '\r') => {}
            (false, '\n') => {
                record.push(std::mem::take(&mut field));
                if record.len() > 1 || !record[0].is_empty() {
                    records.push(std::mem::take(&mut record));
                }
                record.clear();
            }
            (false, c) => field.push(c),
        }
    }
    if !field.is_empty() || !record.is_empty() {
        record.push(field);
        records.push(record);
    }
    records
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
