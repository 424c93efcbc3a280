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

/// Most diagnostics the human form shows per text; the rest are counted in one line
/// (`--format json` lists them all). A person reads the first few; 40 000 errors in a
/// generated file would only bury them.
pub const MAX_HUMAN: usize = 100;

/// Lines longer than this (bytes) are shown as an excerpt around the label, not whole:
/// codespan would print the full line once per diagnostic.
pub const LONG_LINE: usize = 400;

/// Writes the human form to any colour-capable writer.
pub fn write_human(
    w: &mut dyn termcolor::WriteColor,
    source: Source<'_>,
    problems: &[Problem],
) -> std::io::Result<()> {
    let file = SimpleFile::new(source.name, source.text);
    let index = LineIndex::new(source.text);
    let config = term::Config::default();
    for p in problems.iter().take(MAX_HUMAN) {
        let r = clamp(source.text, p.span.range());
        let line = index.line_range(r.start);
        let long = line.len() > LONG_LINE
            || p.secondary.iter().any(|(s, _)| {
                index.line_range(clamp(source.text, s.range()).start).len() > LONG_LINE
            });
        if long {
            write_excerpt(w, source, &index, p)?;
        } else {
            let d = to_codespan(source.text, p);
            term::emit(w, &config, &file, &d).map_err(|e| std::io::Error::other(e.to_string()))?;
        }
    }
    if problems.len() > MAX_HUMAN {
        writeln!(
            w,
            "note: {} more diagnostics for `{}` not shown (`--format json` lists every one)\n",
            problems.len() - MAX_HUMAN,
            source.name
        )?;
    }
    Ok(())
}

/// A diagnostic whose line is too long to print: location, an excerpt of about 80
/// characters around the primary label with a caret, and the notes.
fn write_excerpt(
    w: &mut dyn termcolor::WriteColor,
    source: Source<'_>,
    index: &LineIndex,
    p: &Problem,
) -> std::io::Result<()> {
    let text = source.text;
    let r = clamp(text, p.span.range());
    let (line, column) = index.line_column(r.start);
    let line_range = index.line_range(r.start);
    let from = floor_boundary(text, r.start.saturating_sub(40).max(line_range.start));
    let to = ceil_boundary(text, (r.end.max(r.start + 1) + 40).min(line_range.end));
    let before = if from > line_range.start { "…" } else { "" };
    let after = if to < line_range.end { "…" } else { "" };
    let excerpt: String = text[from..to]
        .chars()
        .map(|c| if c == '\t' { ' ' } else { c })
        .collect();
    let pad = before.chars().count() + text[from..r.start].chars().count();
    let width = text[r.start..r.end.min(to)].chars().count().max(1);
    let kind = p.severity.as_str();
    writeln!(w, "{kind}[{}]: {}", p.code, p.message)?;
    writeln!(w, "  ┌─ {}:{line}:{column}", source.name)?;
    writeln!(w, "  │ {before}{excerpt}{after}")?;
    writeln!(
        w,
        "  │ {}{} {}",
        " ".repeat(pad),
        "^".repeat(width),
        p.label
    )?;
    for n in &p.notes {
        writeln!(w, "  = {n}")?;
    }
    writeln!(w)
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
    json_with(source, &LineIndex::new(source.text), p)
}

fn json_with(source: Source<'_>, index: &LineIndex, p: &Problem) -> serde_json::Value {
    let r = clamp(source.text, p.span.range());
    let (line, column) = index.line_column(r.start);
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

/// All problems as JSON lines (each ending with a newline). The text is indexed once, so
/// this is linear in the text plus the problems, however many there are.
pub fn json_lines(source: Source<'_>, problems: &[Problem]) -> String {
    let index = LineIndex::new(source.text);
    let mut s = String::new();
    for p in problems {
        s.push_str(&json_with(source, &index, p).to_string());
        s.push('\n');
    }
    s
}

/// 1-based line and column (in characters) of byte offset `at` (clamped into the text).
pub fn line_column(text: &str, at: usize) -> (usize, usize) {
    LineIndex::new(text).line_column(at)
}

/// Line starts and character counts of a text, built in one pass, so that the location of
/// each of many diagnostics costs a binary search and at most [`CHUNK`] bytes of counting,
/// not a scan from the start of the file (which made 40 000 diagnostics take 35 s).
struct LineIndex<'a> {
    text: &'a str,
    line_starts: Vec<usize>,
    /// `(byte, chars before it)` at every [`CHUNK`] bytes (moved back to a char boundary).
    checkpoints: Vec<(usize, usize)>,
}

const CHUNK: usize = 1024;

impl<'a> LineIndex<'a> {
    fn new(text: &'a str) -> LineIndex<'a> {
        let mut line_starts = vec![0];
        line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        let mut checkpoints = Vec::with_capacity(text.len() / CHUNK + 1);
        let (mut at, mut chars) = (0, 0);
        for k in 0..=text.len() / CHUNK {
            let next = floor_boundary(text, (k * CHUNK).min(text.len()));
            chars += text[at..next].chars().count();
            at = next;
            checkpoints.push((at, chars));
        }
        LineIndex {
            text,
            line_starts,
            checkpoints,
        }
    }

    /// Characters before byte `at` (a char boundary).
    fn chars_before(&self, at: usize) -> usize {
        let (from, chars) = self.checkpoints[(at / CHUNK).min(self.checkpoints.len() - 1)];
        let from = from.min(at);
        chars + self.text[from..at].chars().count()
    }

    /// Index (0-based) of the line holding byte `at`.
    fn line_of(&self, at: usize) -> usize {
        self.line_starts.partition_point(|&s| s <= at) - 1
    }

    /// The byte range of the line holding `at`, newline excluded.
    fn line_range(&self, at: usize) -> Range<usize> {
        let at = at.min(self.text.len());
        let l = self.line_of(at);
        let start = self.line_starts[l];
        let end = self
            .line_starts
            .get(l + 1)
            .map_or(self.text.len(), |&next| next - 1);
        start..end
    }

    fn line_column(&self, at: usize) -> (usize, usize) {
        let at = floor_boundary(self.text, at.min(self.text.len()));
        let l = self.line_of(at);
        let start = self.line_starts[l];
        (l + 1, self.chars_before(at) - self.chars_before(start) + 1)
    }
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
    fn many_diagnostics_on_long_lines_stay_fast_and_short() {
        for sep in [" ", "\n"] {
            let text = format!(
                "selector {{ {} }}",
                format!("exploration(tau = 0){sep}").repeat(40_000)
            );
            let ps = bt_grammar::parse_and_check(&text).unwrap_err();
            assert!(ps.len() >= 40_000);
            let t = std::time::Instant::now();
            let json = json_lines(src(&text), &ps);
            let human = render_human(src(&text), &ps);
            assert!(t.elapsed().as_secs_f64() < 5.0, "{:?}", t.elapsed());
            assert_eq!(json.lines().count(), ps.len());
            assert!(human.len() < 100_000, "{}", human.len());
            assert!(
                human.contains("more diagnostics"),
                "{}",
                &human[human.len() - 200..]
            );
            // The last diagnostic's location agrees with the one-off computation.
            let last = ps.last().unwrap();
            let v: serde_json::Value = serde_json::from_str(json.lines().last().unwrap()).unwrap();
            let (l, c) = line_column_slow(&text, last.span.start);
            assert_eq!(
                (v["line"].as_u64(), v["column"].as_u64()),
                (Some(l as u64), Some(c as u64))
            );
        }
    }

    fn line_column_slow(text: &str, at: usize) -> (usize, usize) {
        let before = &text[..at];
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        (
            before.matches('\n').count() + 1,
            text[line_start..at].chars().count() + 1,
        )
    }

    #[test]
    fn index_agrees_with_a_plain_count() {
        let text = "é\n".repeat(700) + &"aé€😀".repeat(900) + "\nxyz";
        let idx = LineIndex::new(&text);
        for at in (0..=text.len()).filter(|&i| text.is_char_boundary(i)) {
            assert_eq!(idx.line_column(at), line_column_slow(&text, at), "{at}");
        }
    }

    #[test]
    fn long_lines_are_shown_as_an_excerpt() {
        let text = format!("selector {{ {}exploration(tau = 0) }}", "stop ".repeat(200));
        let ps = bt_grammar::parse_and_check(&text).unwrap_err();
        let out = render_human(src(&text), &ps);
        assert!(out.contains("t.bt:1:1030"), "{out}");
        assert!(out.contains("stop stop exploration(tau = 0) }"), "{out}");
        assert!(out.lines().all(|l| l.chars().count() < 200), "{out}");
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
