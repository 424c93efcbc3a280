//! Problems found in a `.bt` text, as plain data. The grammar crate does no I/O and knows
//! nothing of terminals: `bt-compiler` renders these with codespan-reporting or as JSON.

use crate::tree::Span;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Severity {
    Error,
    Warning,
}

impl Severity {
    pub fn as_str(self) -> &'static str {
        match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
        }
    }
}

/// One diagnostic: a stable kebab-case `code`, a message, a primary label and notes.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    pub severity: Severity,
    /// Stable kebab-case name, e.g. `too-many-children`; scripts match on it.
    pub code: &'static str,
    pub message: String,
    /// Where the primary label goes.
    pub span: Span,
    /// The text of the primary label.
    pub label: String,
    /// Secondary labels (related places).
    pub secondary: Vec<(Span, String)>,
    /// What is allowed, or how to fix it.
    pub notes: Vec<String>,
}

impl Problem {
    pub fn error(code: &'static str, span: Span, message: impl Into<String>) -> Problem {
        Problem {
            severity: Severity::Error,
            code,
            message: message.into(),
            span,
            label: String::new(),
            secondary: Vec::new(),
            notes: Vec::new(),
        }
    }
    pub fn warning(code: &'static str, span: Span, message: impl Into<String>) -> Problem {
        Problem {
            severity: Severity::Warning,
            ..Problem::error(code, span, message)
        }
    }
    pub fn with_label(mut self, label: impl Into<String>) -> Problem {
        self.label = label.into();
        self
    }
    pub fn with_note(mut self, note: impl Into<String>) -> Problem {
        self.notes.push(note.into());
        self
    }
    pub fn with_secondary(mut self, span: Span, label: impl Into<String>) -> Problem {
        self.secondary.push((span, label.into()));
        self
    }
}

/// `text` cut to 40 characters (with `…`), so that a 10 MB identifier or number does not end
/// up in a message whole.
pub fn shorten(text: &str) -> std::borrow::Cow<'_, str> {
    const MAX: usize = 40;
    match text.char_indices().nth(MAX) {
        None => text.into(),
        Some((cut, _)) => format!("{}…", &text[..cut]).into(),
    }
}
