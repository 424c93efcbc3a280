//! Rendering of [`bt_grammar::Problem`]s: codespan-reporting for people, JSON lines for
//! scripts.
//!
//! Every subcommand that reads a `.bt` text (`check`, `fmt`, `lint`, `import`, `simulate`…)
//! reports through [`emit`], so a diagnostic looks the same wherever it comes from. The
//! human form goes to stderr (`file:line:col`, the source line, a caret under the primary
//! label, secondary labels, notes); the JSON form goes to stdout, one object per line:
//!
//! ```json
//! {"file":"a.bt","severity":"error","code":"out-of-domain","message":"…","line":3,
//!  "column":27,"start":52,"end":53,"label":"out of range","notes":["…"]}
//! ```
//!
//! `line` and `column` are 1-based, of the primary label's start, the column counted in
//! characters; `start`/`end` are byte offsets. Spans are clamped to the text and moved to a
//! character boundary, so a problem at the end of the file or with an empty span renders
//! like any other.

use bt_grammar::{Problem, Severity};
use codespan_reporting::diagnostic::{Diagnostic, Label};
use codespan_reporting::files::SimpleFile;
use codespan_reporting::term::{self, termcolor};
use std::io::{IsTerminal, Write};
use std::ops::Range;

/// How diagnostics are written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Format {
    /// codespan-reporting text on stderr (coloured when stderr is a terminal).
    #[default]
    Human,
    /// One JSON object per diagnostic on stdout.
    Json,
}

/// One source text and its name (a path, or `<stdin>`).
#[derive(Clone, Copy, Debug)]
pub struct Source<'a> {
    pub name: &'a str,
    pub text: &'a str,
}

/// Writes `problems` of `source` in `format` (human: stderr, JSON: stdout). Write errors
/// (a closed pipe) are ignored: diagnostics are best effort and the exit code still says
/// whether the input was accepted.
pub fn emit(source: Source<'_>, problems: &[Problem], format: Format) {
    match format {
        Format::Human => {
            let color = if std::io::stderr().is_terminal() {
                termcolor::ColorChoice::Auto
            } else {
                termcolor::ColorChoice::Never
            };
            let mut err = termcolor::StandardStream::stderr(color);
            let _ = write_human(&mut err, source, problems);
        }
        Format::Json => {
            let mut out = std::io::stdout().lock();
            let _ = out.write_all(json_lines(source, problems).as_bytes());
            let _ = out.flush();
        }
    }
}

/// The human form as a string, without colour (for tests and for embedding in reports).
pub fn render_human(source: Source<'_>, problems: &[Problem]) -> String {
    let mut buf = termcolor::NoColor::new(Vec::new());
    let _ = write_human(&mut buf, source, problems);
    String::from_utf8_lossy(&buf.into_inner()).into_owned()
}

/// Writes the human form to any colour-capable writer.
pub fn write_human(
    w: &mut dyn termcolor::WriteColor,
    source: Source<'_>,
    problems: &[Problem],
) -> std::io::Result<()> {
    let file = SimpleFile::new(source.name, source.text);
    let config = term::Config::default();
    for p in problems {
        let d = to_codespan(source.text, p);
        term::emit(w, &config, &file, &d).map_err(|e| std::io::Error::other(e.to_string()))?;
    }
    Ok(())
}

/// The codespan-reporting diagnostic of one problem.
pub fn to_codespan(text: &str, p: &Problem) -> Diagnostic<()> {
    let d = match p.severity {
        Severity::Error => Diagnostic::error(),
        Severity::Warning => Diagnostic::warning(),
    };
    let mut labels = vec![Label::primary((), clamp(text, p.span.range())).with_message(&p.label)];
    for (span, msg) in &p.secondary {
        labels.push(Label::secondary((), clamp(text, span.range())).with_message(msg));
    }
    d.with_code(p.code)
        .with_message(&p.message)
        .with_labels(labels)
        .with_notes(p.notes.clone())
}

/// The JSON object of one problem.
pub fn to_json(source: Source<'_>, p: &Problem) -> serde_json::Value {
    let r = clamp(source.text, p.span.range());
    let (line, column) = line_column(source.text, r.start);
    serde_json::json!({
        "file": source.name,
        "severity": p.severity.as_str(),
        "code": p.code,
        "message": p.message,
        "line": line,
        "column": column,
        "start": r.start,
        "end": r.end,
        "label": p.label,
        "notes": p.notes,
    })
}

/// All problems as JSON lines (each ending with a newline).
pub fn json_lines(source: Source<'_>, problems: &[Problem]) -> String {
    let mut s = String::new();
    for p in problems {
        s.push_str(&to_json(source, p).to_string());
        s.push('\n');
    }
    s
}

/// 1-based line and column (in characters) of byte offset `at` (clamped into the text).
pub fn line_column(text: &str, at: usize) -> (usize, usize) {
    let at = floor_boundary(text, at.min(text.len()));
    let before = &text[..at];
    let line = before.bytes().filter(|&b| b == b'\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, text[line_start..at].chars().count() + 1)
}

/// A byte range inside the text, on character boundaries, with `start <= end`.
fn clamp(text: &str, r: Range<usize>) -> Range<usize> {
    let start = floor_boundary(text, r.start.min(text.len()));
    let end = ceil_boundary(text, r.end.clamp(start, text.len()));
    start..end
}

fn floor_boundary(text: &str, mut i: usize) -> usize {
    while i > 0 && !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn ceil_boundary(text: &str, mut i: usize) -> usize {
    while i < text.len() && !text.is_char_boundary(i) {
        i += 1;
    }
    i
}

#[cfg(test)]
mod tests {
    use super::*;
    use bt_grammar::Span;

    fn src(text: &str) -> Source<'_> {
        Source { name: "t.bt", text }
    }

    #[test]
    fn human_form_has_location_source_line_caret_and_notes() {
        let text = "selector {\n    exploration(tau = 0)\n}\n";
        let ps = bt_grammar::parse_and_check(text).unwrap_err();
        let out = render_human(src(text), &ps);
        assert!(out.contains("error[out-of-domain]"), "{out}");
        assert!(out.contains("t.bt:2:23"), "{out}");
        assert!(out.contains("exploration(tau = 0)"), "{out}");
        assert!(out.contains('^'), "{out}");
        assert!(
            out.contains("= `tau` takes an integer from 1 to 100"),
            "{out}"
        );
    }

    #[test]
    fn secondary_labels_are_shown() {
        let text = "sequence { exploration(tau = 3, tau = 4) }";
        let ps = bt_grammar::parse_and_check(text).unwrap_err();
        let out = render_human(src(text), &ps);
        assert!(out.contains("first defined here"), "{out}");
    }

    #[test]
    fn json_fields() {
        let text = "selector {\n  émit\n}";
        let ps = bt_grammar::parse_and_check(text).unwrap_err();
        let v = to_json(src(text), &ps[0]);
        assert_eq!(v["file"], "t.bt");
        assert_eq!(v["severity"], "error");
        assert_eq!(v["code"], "syntax-error");
        assert_eq!(v["line"], 2);
        assert_eq!(v["column"], 3);
        assert_eq!(v["start"], 13);
        assert!(v["notes"].is_array());
    }

    #[test]
    fn columns_count_characters() {
        assert_eq!(line_column("é = x", 3), (1, 3));
        assert_eq!(line_column("a\nbc", 3), (2, 2));
        assert_eq!(line_column("a\n", 99), (2, 1));
    }

    #[test]
    fn end_of_file_and_empty_and_bad_spans_render() {
        for text in ["selector { stop", "", "selector {\n", "é"] {
            for span in [
                Span::new(text.len(), text.len()),
                Span::new(0, 0),
                Span::new(1, 1),
                Span::new(5, 2),
                Span::new(1000, 2000),
            ] {
                let p = Problem::error("x", span, "m")
                    .with_label("l")
                    .with_secondary(span, "s");
                let out = render_human(src(text), std::slice::from_ref(&p));
                assert!(out.contains("error[x]"), "{text:?} {span:?}: {out}");
                let v = to_json(src(text), &p);
                assert!(v["start"].as_u64().unwrap() <= v["end"].as_u64().unwrap());
            }
        }
    }
}
