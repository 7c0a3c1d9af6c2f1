//! The statements of the line-oriented text formats meshes come in (OBJ and its MTL
//! libraries), read the same way by both readers.

/// The statements of an OBJ or MTL text: (0-based line number, the line without its
/// comment, keyword, the rest of the line after the keyword, whose words are the statement's);
/// blank and comment-only lines are skipped.
pub(super) fn statements(text: &str) -> impl Iterator<Item = (usize, &str, &str, &str)> {
    text.lines().enumerate().filter_map(|(number, line)| {
        let line = line.split_once('#').map_or(line, |(before, _)| before);
        let (keyword, rest) = first_word(line);
        (!keyword.is_empty()).then_some((number, line, keyword, rest))
    })
}

/// A line's first whitespace-separated word (empty for none) and what follows it.
pub(super) fn first_word(line: &str) -> (&str, &str) {
    let start = line.trim_start();
    start.split_at(start.find(char::is_whitespace).unwrap_or(start.len()))
}
