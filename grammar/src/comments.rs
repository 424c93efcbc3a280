//! Comments of a `.bt` text, for `btc fmt`.
//!
//! Comments are not part of the syntax tree (pest skips them), but a formatter that drops
//! them would destroy the strategy notes users write. The language has no string literals,
//! so every `//` outside a comment starts one: a plain scan finds them all exactly, and the
//! printer ([`crate::printer::print_with_comments`]) puts them back next to the nodes.

use crate::tree::Span;

/// One `//` comment.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Comment {
    /// From the `//` to the end of the line (newline excluded).
    pub span: Span,
    /// The text, `//` included, trailing whitespace removed.
    pub text: String,
    /// Nothing but whitespace before it on its line (otherwise it ends a line of code).
    pub own_line: bool,
    /// A blank line separates it from the code or comment before it.
    pub blank_before: bool,
    /// A blank line separates it from the code or comment after it.
    pub blank_after: bool,
}

/// Every comment of `src`, in order.
pub fn comments(src: &str) -> Vec<Comment> {
    let b = src.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i + 1 < b.len() {
        if b[i] == b'/' && b[i + 1] == b'/' {
            let start = i;
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
            let text = src[start..i].trim_end().to_string();
            let before = &src[..start];
            let line_start = before.rfind('\n').map_or(0, |p| p + 1);
            let own_line = src[line_start..start].trim().is_empty();
            out.push(Comment {
                span: Span::new(start, i),
                text,
                own_line,
                blank_before: blank_gap(before.trim_end_matches(is_space).len(), start, src),
                blank_after: blank_gap(i, i + gap_len(&src[i..]), src),
            });
        } else {
            i += 1;
        }
    }
    out
}

fn is_space(c: char) -> bool {
    matches!(c, ' ' | '\t' | '\r' | '\n')
}

fn gap_len(s: &str) -> usize {
    s.len() - s.trim_start_matches(is_space).len()
}

/// Whether the whitespace `src[a..b]` holds a blank line and has text on both sides.
fn blank_gap(a: usize, b: usize, src: &str) -> bool {
    a > 0 && b < src.len() && src[a..b].matches('\n').count() >= 2
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_own_line_and_trailing_comments() {
        let src = "// strategy\n\nselector { // root\n    stop\n\n    // last\n}\n";
        let cs = comments(src);
        assert_eq!(cs.len(), 3);
        assert_eq!(cs[0].text, "// strategy");
        assert!(cs[0].own_line && !cs[0].blank_before && cs[0].blank_after);
        assert!(!cs[1].own_line);
        assert!(cs[2].own_line && cs[2].blank_before && !cs[2].blank_after);
    }

    #[test]
    fn a_comment_can_hold_slashes() {
        let cs = comments("selector { stop } // a // b\r\n");
        assert_eq!(cs.len(), 1);
        assert_eq!(cs[0].text, "// a // b");
    }
}
