//! The statements of the line-oriented text formats meshes come in (OBJ and its MTL
//! libraries), read the same way by both readers.

/// The statements of an OBJ or MTL text: (0-based line number, the line without its
/// comment, keyword, the words after it); blank and comment-only lines are skipped.
pub(super) fn statements(text: &str) -> impl Iterator<Item = (usize, &str, &str, Vec<&str>)> {
    text.lines().enumerate().filter_map(|(number, line)| {
        let line = line.split('#').next().unwrap_or("");
        let mut words = line.split_whitespace();
        let keyword = words.next()?;
        Some((number, line, keyword, words.collect()))
    })
}
