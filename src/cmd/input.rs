//! Reading a `.bt` tree from a file or stdin, with diagnostics for everything that can go
//! wrong on the way (missing file, invalid UTF-8, syntax, Cedrata rules). Shared by every
//! subcommand that takes one tree.

use bt_compiler::diagnostics::{self, Format, Source};
use bt_grammar::{Problem, Span, Tree};
use std::io::Read;

/// A tree read and checked, with the name to report it under.
pub struct Loaded {
    pub name: String,
    pub tree: Tree,
}

/// Reads `path` (`-` for stdin) as text; the error is already reported.
pub fn read_text(path: &str, format: Format) -> Result<(String, String), u8> {
    let (name, bytes) = if path == "-" {
        let mut buf = Vec::new();
        if let Err(e) = std::io::stdin().read_to_end(&mut buf) {
            eprintln!("error: cannot read standard input: {e}");
            return Err(super::USAGE);
        }
        ("<stdin>".to_string(), buf)
    } else {
        match std::fs::read(path) {
            Ok(b) => (path.to_string(), b),
            // A file that cannot be read is a usage error (exit 2), as in `btc check`.
            Err(e) => {
                eprintln!("error: cannot read `{path}`: {e}");
                return Err(super::USAGE);
            }
        }
    };
    match String::from_utf8(bytes) {
        Ok(text) => Ok((name, text)),
        Err(e) => {
            let at = e.utf8_error().valid_up_to();
            let text = String::from_utf8_lossy(e.as_bytes()).into_owned();
            let p = Problem::error(
                "invalid-utf8",
                Span::new(at, at + 1),
                "the file is not valid UTF-8",
            )
            .with_label("invalid byte")
            .with_note(".bt files are UTF-8 text");
            // Offsets in the lossy text match up to the first invalid byte.
            diagnostics::emit(
                Source {
                    name: &name,
                    text: &text,
                },
                &[p],
                format,
            );
            Err(super::REJECTED)
        }
    }
}

/// Reads and checks one tree; diagnostics are printed and the exit code returned on error.
pub fn load_tree(path: &str, format: Format) -> Result<Loaded, u8> {
    let (name, text) = read_text(path, format)?;
    match bt_grammar::parse_and_check(&text) {
        Ok(tree) => Ok(Loaded { name, tree }),
        Err(problems) => {
            diagnostics::emit(
                Source {
                    name: &name,
                    text: &text,
                },
                &problems,
                format,
            );
            Err(super::REJECTED)
        }
    }
}

/// Writes `contents` to `path`, or to stdout when `path` is `-`.
pub fn write_output(path: &str, contents: &str) -> Result<(), u8> {
    if path == "-" {
        use std::io::Write;
        let mut out = std::io::stdout().lock();
        let _ = out.write_all(contents.as_bytes());
        return Ok(());
    }
    std::fs::write(path, contents).map_err(|e| {
        eprintln!("error: cannot write `{path}`: {e}");
        super::REJECTED
    })
}

/// Parses a `--profile` value.
pub fn profile(name: &str) -> Result<bt_runtime::Profile, u8> {
    bt_runtime::Profile::from_name(name).ok_or_else(|| {
        eprintln!(
            "error: unknown profile `{name}`; the profiles are: {}",
            bt_runtime::Profile::NAMES.join(", ")
        );
        super::USAGE
    })
}
