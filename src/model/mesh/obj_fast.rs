//! The lines nearly every OBJ is made of (`v x y z`, `vn x y z`, `vt u v`, `f a/b/c ...`
//! with plain decimal numbers and positive indices in range), read straight from the bytes
//! without splitting them into words first. A line this reader is not sure of (another
//! keyword, an exponent, a long mantissa, a negative index, a number out of range, a byte
//! that is not ASCII) is left to the general reader in `obj_lines`, which reads it as the
//! format says and names its problems; so what this one accepts, it reads exactly as the
//! general one would (the tests compare the two on random lines).

/// The corners of a face read here; a face of more goes through the general reader.
pub(super) const MAX_CORNERS: usize = 16;

/// A line read here.
pub(super) enum Fast {
    Position([f32; 3]),
    /// `v x y z r g b`: the position and its colour (each at least 0).
    Colored([f32; 3], [f32; 3]),
    Normal([f32; 3]),
    /// `vt u v`.
    Texture([f32; 2]),
    /// The corners' position, texture coordinate and normal indices, 0-based (`u32::MAX`
    /// where the corner names none), and how many there are.
    Face([[u32; 3]; MAX_CORNERS], usize),
}

/// What `char::is_whitespace` says of an ASCII byte other than the line end.
pub(super) fn is_blank(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\x0b' | b'\x0c' | b'\r')
}

fn skip_blanks(bytes: &[u8], mut i: usize) -> usize {
    while i < bytes.len() && is_blank(bytes[i]) {
        i += 1;
    }
    i
}

/// Where the next line starts, the line at `i` having only blanks and a comment left.
fn end_of_line(bytes: &[u8], i: usize) -> Option<usize> {
    let i = skip_blanks(bytes, i);
    match bytes.get(i) {
        None => Some(bytes.len()),
        Some(b'\n') => Some(i + 1),
        Some(b'#') => Some(next_line(bytes, i)),
        Some(_) => None,
    }
}

/// Where the line after the one `i` is in starts.
pub(super) fn next_line(bytes: &[u8], i: usize) -> usize {
    memchr::memchr(b'\n', &bytes[i..]).map_or(bytes.len(), |k| i + k + 1)
}

/// Whether a word ends at `i`.
fn word_ends(bytes: &[u8], i: usize) -> bool {
    bytes.get(i).is_none_or(|&b| is_blank(b) || b == b'\n' || b == b'#')
}

/// Exact powers of ten in f32.
const POWERS: [f32; 11] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10];

/// A number `-?digits[.digits]` (or `-?.digits`) at `i` whose digits make an integer m of at
/// most 2^24 with at most ten after the point: m and 10^k are exact in f32, so m / 10^k is
/// their correctly rounded quotient, which is what the correctly rounded `str::parse::<f32>`
/// gives (Clinger's fast path). Returns it and where it ends.
fn float(bytes: &[u8], mut i: usize) -> Option<(f32, usize)> {
    let negative = bytes.get(i) == Some(&b'-');
    i += negative as usize;
    let (mut mantissa, mut digits, mut fraction) = (0u64, 0usize, None);
    while let Some(&b) = bytes.get(i) {
        match b {
            b'0'..=b'9' => {
                mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(b - b'0'));
                digits += 1;
                fraction = fraction.map(|f: usize| f + 1);
            }
            b'.' if fraction.is_none() => fraction = Some(0),
            _ => break,
        }
        i += 1;
    }
    let fraction = fraction.unwrap_or(0);
    if digits == 0 || digits > 18 || mantissa > 1 << 24 || !word_ends(bytes, i) {
        return None;
    }
    let value = mantissa as f32 / *POWERS.get(fraction)?;
    Some((if negative { -value } else { value }, i))
}

/// A positive index of at most `count` at `i`, 0-based, and where it ends.
fn index(bytes: &[u8], mut i: usize, count: usize) -> Option<(u32, usize)> {
    let (mut value, start) = (0u64, i);
    while let Some(&b) = bytes.get(i).filter(|b| b.is_ascii_digit()) {
        value = value.wrapping_mul(10).wrapping_add(u64::from(b - b'0'));
        i += 1;
    }
    let fits = (1..=18).contains(&(i - start)) && value >= 1 && value <= count as u64;
    fits.then(|| ((value - 1) as u32, i))
}

/// A face corner `v`, `v/t`, `v//n` or `v/t/n` at `i` (`totals`: the file's `v`, `vt`, `vn`).
fn corner(bytes: &[u8], i: usize, totals: &[usize; 3]) -> Option<([u32; 3], usize)> {
    let (position, mut i) = index(bytes, i, totals[0])?;
    let (mut uv, mut normal) = (u32::MAX, u32::MAX);
    if bytes.get(i) == Some(&b'/') {
        i += 1;
        if bytes.get(i) != Some(&b'/') {
            (uv, i) = index(bytes, i, totals[1])?;
        }
        if bytes.get(i) == Some(&b'/') {
            (normal, i) = index(bytes, i + 1, totals[2])?;
        }
    }
    word_ends(bytes, i).then_some(([position, uv, normal], i))
}

/// `n` numbers after the keyword that ends at `i`, and where the next line starts.
fn floats<const N: usize>(bytes: &[u8], mut i: usize) -> Option<([f32; N], usize)> {
    let mut values = [0.0f32; N];
    for value in &mut values {
        let start = skip_blanks(bytes, i);
        if start == i {
            return None;
        }
        (*value, i) = float(bytes, start)?;
    }
    Some((values, end_of_line(bytes, i)?))
}

/// The line at `at`, where this reader is sure of it, and where the next line starts.
pub(super) fn line(bytes: &[u8], at: usize, totals: &[usize; 3]) -> Option<(Fast, usize)> {
    let i = skip_blanks(bytes, at);
    let keyword = match (bytes.get(i), bytes.get(i + 1)) {
        (Some(b'v'), Some(&b)) if is_blank(b) => 0,
        (Some(b'f'), Some(&b)) if is_blank(b) => 3,
        (Some(b'v'), Some(b't')) if bytes.get(i + 2).copied().is_some_and(is_blank) => 1,
        (Some(b'v'), Some(b'n')) if bytes.get(i + 2).copied().is_some_and(is_blank) => 2,
        _ => return None,
    };
    match keyword {
        0 => floats::<3>(bytes, i + 1).map(|(p, next)| (Fast::Position(p), next)).or_else(|| {
            // A vertex colour (read again from the start: only coloured files get here).
            let (v, next) = floats::<6>(bytes, i + 1)?;
            let color = [v[3], v[4], v[5]];
            color
                .iter()
                .all(|&c| c >= 0.0)
                .then_some((Fast::Colored([v[0], v[1], v[2]], color), next))
        }),
        // A zero normal is an error the general reader names (it decides in f64).
        2 => floats::<3>(bytes, i + 2)
            .filter(|(n, _)| n.iter().any(|&v| v != 0.0))
            .map(|(n, next)| (Fast::Normal(n), next)),
        // The common two numbers; one or three go through the general reader.
        1 => floats::<2>(bytes, i + 2).map(|(t, next)| (Fast::Texture(t), next)),
        _ => {
            let mut corners = [[0u32; 3]; MAX_CORNERS];
            let (mut count, mut i) = (0, i + 1);
            loop {
                let start = skip_blanks(bytes, i);
                if start == bytes.len() || matches!(bytes[start], b'\n' | b'#') {
                    let next = end_of_line(bytes, start)?;
                    return (count >= 3).then_some((Fast::Face(corners, count), next));
                }
                if start == i || count == MAX_CORNERS {
                    return None;
                }
                (corners[count], i) = corner(bytes, start, totals)?;
                count += 1;
            }
        }
    }
}

/// Whether the line at `at` is a `v`, `vt` or `vn` statement (its slot), and where the next
/// line starts; `None` where the line's keyword is not plain ASCII (the general reader
/// decides).
pub(super) fn keyword_slot(bytes: &[u8], at: usize) -> Option<(Option<usize>, usize)> {
    let start = skip_blanks(bytes, at);
    let mut end = start;
    while let Some(&b) = bytes.get(end) {
        if is_blank(b) || b == b'\n' || b == b'#' {
            break;
        }
        if b >= 0x80 {
            return None;
        }
        end += 1;
    }
    let slot = match &bytes[start..end] {
        b"v" => Some(0),
        b"vt" => Some(1),
        b"vn" => Some(2),
        _ => None,
    };
    let next = match bytes.get(end) {
        None => bytes.len(),
        Some(b'\n') => end + 1,
        Some(_) => next_line(bytes, end),
    };
    Some((slot, next))
}
