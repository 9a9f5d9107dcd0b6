//! Client- and worker-chosen text (worker names, job names, reasons, echoed
//! identifiers) made safe to print: on one line, without terminal escape
//! codes, and bounded, so that it can forge no log line or table row and
//! cannot blow up a reply.

/// `s` with every control character (newline, carriage return, ESC, ...)
/// escaped as `\n`, `\u{1b}`, ..., cut to at most `max` characters (an
/// ellipsis marks the cut).
pub fn printable(s: &str, max: usize) -> String {
    let mut out = String::with_capacity(s.len().min(max + 8));
    for (n, c) in s.chars().enumerate() {
        if n == max {
            out.push('…');
            break;
        }
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_characters_are_escaped_and_long_text_is_cut() {
        assert_eq!(printable("w1\nFAKE LINE\u{1b}[2J", 100), "w1\\nFAKE LINE\\u{1b}[2J");
        assert_eq!(printable("abcdef", 3), "abc…");
        assert_eq!(printable("héllo", 10), "héllo");
    }
}
