//! The text layer of an OBJ file, as exporters write it: a UTF-8 byte-order
//! mark is skipped, a line ends at LF, CRLF or a lone CR, `#` starts a
//! comment anywhere on a line, a `\` at a line's end joins it with the next,
//! and words are split at ASCII blanks. The bytes are not required to be
//! UTF-8: names and comments may be Latin-1 or anything else, and only the
//! words read as numbers must be ASCII.

use crate::Error;

/// One logical line: its words, and the number of the line it starts on in
/// the file (1-based), for messages.
pub(super) struct Line<'a> {
    pub number: usize,
    pub text: &'a [u8],
}

impl<'a> Line<'a> {
    /// The words of the line (split at spaces, tabs, vertical tabs and form
    /// feeds).
    pub fn words(&self) -> impl Iterator<Item = &'a [u8]> {
        self.text
            .split(|&b| is_blank(b))
            .filter(|word| !word.is_empty())
    }

    /// The line after its first word, blanks trimmed at both ends: a name
    /// that may hold spaces (`usemtl`, `newmtl`, `map_Kd`'s file).
    pub fn rest(&self) -> &'a [u8] {
        let text = trim_start(self.text);
        let after = text
            .iter()
            .position(|&b| is_blank(b))
            .map_or(&text[text.len()..], |i| &text[i..]);
        trim_end(trim_start(after))
    }
}

fn trim_start(text: &[u8]) -> &[u8] {
    let skip = text
        .iter()
        .position(|&b| !is_blank(b))
        .unwrap_or(text.len());
    &text[skip..]
}

fn is_blank(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | 0x0b | 0x0c)
}

/// Call `f` with each logical line of `bytes`, blank ones included. Joining
/// continued lines is the only copy made, one logical line at a time.
pub(super) fn for_each_line(
    bytes: &[u8],
    mut f: impl FnMut(&Line<'_>) -> Result<(), Error>,
) -> Result<(), Error> {
    let mut rest = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let mut number = 0;
    let mut joined: Vec<u8> = Vec::new();
    let mut joined_from = 0;
    loop {
        let end = rest
            .iter()
            .position(|&b| b == b'\n' || b == b'\r')
            .unwrap_or(rest.len());
        let at_end = end == rest.len();
        let mut text: &[u8] = &rest[..end];
        number += 1;
        rest = match rest.get(end..end + 2) {
            Some(b"\r\n") => &rest[end + 2..],
            _ => &rest[(end + 1).min(rest.len())..],
        };
        // A comment ends at the line's end: a `\` in it (a Windows path)
        // continues nothing.
        let comment = text.iter().position(|&b| b == b'#');
        if let Some(hash) = comment {
            text = &text[..hash];
        }
        let trimmed = trim_end(text);
        if comment.is_none() && !at_end && trimmed.last() == Some(&b'\\') {
            if joined.is_empty() {
                joined_from = number;
            }
            joined.extend_from_slice(&trimmed[..trimmed.len() - 1]);
            joined.push(b' ');
            continue;
        }
        if joined.is_empty() {
            f(&Line { number, text })?;
        } else {
            joined.extend_from_slice(text);
            f(&Line {
                number: joined_from,
                text: &joined,
            })?;
            joined.clear();
        }
        if at_end {
            return Ok(());
        }
    }
}

fn trim_end(text: &[u8]) -> &[u8] {
    let keep = text
        .iter()
        .rposition(|&b| !is_blank(b))
        .map_or(0, |i| i + 1);
    &text[..keep]
}

/// A word as a number, or `None`: Rust's grammar for floats (`1`, `-2.5`,
/// `3e-7`, `.5`, `inf`, `nan`), which covers what exporters print.
pub(super) fn number(word: &[u8]) -> Option<f64> {
    std::str::from_utf8(word).ok()?.parse().ok()
}

/// A coordinate, read in double precision and adjusted so that converting it
/// to single precision gives what reading it in single precision would: the
/// two roundings differ only when the double lands exactly halfway between
/// two floats, and there the double is moved one step to the float's side.
pub(super) fn coordinate(word: &[u8]) -> Option<f64> {
    let x = number(word)?;
    let single = x as f32;
    // Halfway between two floats: the 29 bits a float does not keep are
    // 1000…0 (and more zeros below the smallest normal float).
    if single as f64 != x && x.to_bits() & ((1 << 28) - 1) == 0 {
        let direct: f32 = std::str::from_utf8(word).ok()?.parse().ok()?;
        if direct != single {
            return Some(step_toward(x, direct as f64));
        }
    }
    Some(x)
}

/// The double next to `x` (not zero) in the direction of `target`.
fn step_toward(x: f64, target: f64) -> f64 {
    let away_from_zero = (target > x) == (x > 0.0);
    let bits = x.to_bits();
    f64::from_bits(if away_from_zero { bits + 1 } else { bits - 1 })
}

/// A whole-number word (`12`, `-3`, `+4`), or `None` (also when it
/// overflows). Read by hand: faces are most of a file's words.
pub(super) fn integer(word: &[u8]) -> Option<i64> {
    let (negative, digits) = match word {
        [b'-', rest @ ..] => (true, rest),
        [b'+', rest @ ..] => (false, rest),
        _ => (false, word),
    };
    if digits.is_empty() {
        return None;
    }
    let mut value: i64 = 0;
    for &d in digits {
        if !d.is_ascii_digit() {
            return None;
        }
        value = value.checked_mul(10)?.checked_add(i64::from(d - b'0'))?;
    }
    Some(if negative { -value } else { value })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lines(bytes: &[u8]) -> Vec<(usize, String)> {
        let mut out = Vec::new();
        for_each_line(bytes, |line| {
            let words: Vec<String> = line
                .words()
                .map(|w| String::from_utf8_lossy(w).into_owned())
                .collect();
            out.push((line.number, words.join(" ")));
            Ok(())
        })
        .unwrap();
        out.retain(|(_, text)| !text.is_empty());
        out
    }

    #[test]
    fn every_line_end_and_the_byte_order_mark() {
        let expected = vec![(1, "v 1 2 3".to_string()), (2, "f 1 2 3".to_string())];
        assert_eq!(lines(b"v 1 2 3\nf 1 2 3\n"), expected);
        assert_eq!(lines(b"v 1 2 3\r\nf 1 2 3\r\n"), expected);
        assert_eq!(lines(b"v 1 2 3\rf 1 2 3"), expected);
        assert_eq!(lines(b"\xEF\xBB\xBFv 1 2 3\nf 1 2 3"), expected);
        // A blank line between CRLF lines still counts once.
        assert_eq!(lines(b"\r\n\r\nv 1\r\n")[0].0, 3);
    }

    #[test]
    fn comments_continuations_and_any_bytes() {
        assert_eq!(
            lines(b"v 1 2 3 # note\n# caf\xe9 \\\nf 1 2 3\n"),
            vec![(1, "v 1 2 3".into()), (3, "f 1 2 3".into())]
        );
        assert_eq!(
            lines(b"f 1 \\\n  2 \\  \r\n3\nv 0\n"),
            vec![(1, "f 1 2 3".into()), (4, "v 0".into())]
        );
        // A `\` on the last line joins nothing.
        assert_eq!(lines(b"f 1 2 \\"), vec![(1, "f 1 2 \\".into())]);
        assert_eq!(
            lines(b"o Mod\xe8le\tx\x0cy"),
            vec![(1, "o Mod\u{fffd}le x y".into())]
        );
    }

    #[test]
    fn coordinates_round_to_single_precision_as_if_read_so() {
        // Just above halfway between 1 and the next float: in double it is
        // halfway, which single precision rounds down to 1 (to even).
        let word = b"1.00000005960464477539062500001";
        let read: f32 = "1.00000005960464477539062500001".parse().unwrap();
        assert_eq!(read, 1.0 + f32::EPSILON);
        assert_eq!(number(word).unwrap() as f32, 1.0, "the double rounding");
        assert_eq!(coordinate(word).unwrap() as f32, read);
        let negative = b"-1.00000005960464477539062500001";
        assert_eq!(coordinate(negative).unwrap() as f32, -read);
        // Exactly halfway stays halfway, and rounds to even either way.
        let half = b"1.000000059604644775390625";
        assert_eq!(coordinate(half).unwrap() as f32, 1.0);
        for word in [
            "0.1",
            "-2.5e-3",
            "123456.789",
            "3e38",
            "1e39",
            "nan",
            "-inf",
        ] {
            let single: f32 = word.parse().unwrap();
            let ours = coordinate(word.as_bytes()).unwrap() as f32;
            assert!(
                ours == single || (ours.is_nan() && single.is_nan()),
                "{word}"
            );
        }
        assert_eq!(coordinate(b"1,5"), None);
        assert_eq!(integer(b"+4"), Some(4));
        assert_eq!(integer(b"-12"), Some(-12));
        assert_eq!(integer(b"4.0"), None);
        assert_eq!(integer(b"-"), None);
        assert_eq!(integer(b"1-2"), None);
        assert_eq!(integer(b"9223372036854775807"), Some(i64::MAX));
        assert_eq!(integer(b"9223372036854775808"), None);
    }
}
