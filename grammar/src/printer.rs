//! The canonical printer: one way to write each tree.
//!
//! Four-space indentation, one node per line, every parameter written explicitly in
//! catalogue order, parameterless leaves without parentheses. Reals are written with Rust's
//! shortest round-trip representation (always with a decimal point, or an exponent for
//! very small or large values), so that `parse(print(t))` is `t` exactly, bit for bit.
//!
//! [`print_with_comments`] is the same layout with the source's comments put back: an
//! own-line comment before the node (or closing `}`) that follows it, an end-of-line
//! comment at the end of the printed line of the node it followed, one blank line kept
//! around comments where the source had one. That is what `btc fmt` writes.

use crate::catalogue::{Signal, Value};
use crate::comments::Comment;
use crate::tree::{Leaf, Node, NodeKind, Span, Tree};
use std::fmt::Write;

/// The canonical text of a tree, ending with a newline.
pub fn print(tree: &Tree) -> String {
    let mut out = String::new();
    node(&mut out, &tree.root, 0);
    out
}

/// The canonical text on one line (`selector { stop exploration(tau = 5) }`), for logs,
/// cache keys and messages.
pub fn print_one_line(tree: &Tree) -> String {
    let mut out = String::new();
    one_line(&mut out, &tree.root);
    out
}

/// A leaf as written in a tree, e.g. `exploration(tau = 50)`.
pub fn leaf_text(leaf: &Leaf) -> String {
    let spec = leaf.module.spec();
    if spec.params.is_empty() {
        return spec.name.to_string();
    }
    let mut s = String::from(spec.name);
    s.push('(');
    for (i, (p, v)) in spec.params.iter().zip(&leaf.args).enumerate() {
        if i > 0 {
            s.push_str(", ");
        }
        let _ = write!(s, "{} = {}", p.name, value_text(*v));
    }
    s.push(')');
    s
}

/// A value as written: integers plainly, reals always with a decimal point, `any`.
pub fn value_text(v: Value) -> String {
    match v {
        Value::Int(i) => i.to_string(),
        Value::Real(r) => format!("{r:?}"),
        Value::Signal(Signal::Any) => "any".to_string(),
        Value::Signal(Signal::One(s)) => s.to_string(),
    }
}

/// The canonical text of a tree with `comments` (from [`crate::comments::comments`] of the
/// text the tree was checked from) put back in place. Without comments it is [`print()`].
pub fn print_with_comments(tree: &Tree, comments: &[Comment]) -> String {
    let lines = layout_of(tree);
    let (leading, trailing) = attach(&lines, comments);
    render(&lines, &leading, &trailing)
}

/// [`print_with_comments`] for a tree made from `original` by removing nodes and replacing
/// control nodes by one of their children, each kept node with its span in `original`'s
/// text (what `btc prune` makes): `comments` are those of that text.
///
/// Each comment is attached to a line of `original` as [`print_with_comments`] attaches it
/// (an own-line comment to the node or `}` after it, an end-of-line comment to the line it
/// ends), then follows that line:
/// - a line that is still printed keeps its comments where they were;
/// - a removed node takes its comments with it (they describe a node that is gone, and
///   left behind they would seem to describe a neighbour);
/// - a control node replaced by its child leaves its comments in front of whatever is
///   printed next (the child, for its first line; what follows it, for its `}`), on
///   their own lines.
pub fn print_derived_with_comments(tree: &Tree, original: &Tree, comments: &[Comment]) -> String {
    let old = layout_of(original);
    let (old_leading, old_trailing) = attach(&old, comments);
    let lines = layout_of(tree);
    let mut leading: Vec<Vec<&Comment>> = vec![Vec::new(); lines.len() + 1];
    let mut trailing: Vec<Option<&Comment>> = vec![None; lines.len()];
    // The first printed line at or after source offset `at`.
    let first_from = |at: usize| lines.partition_point(|l| l.anchor < at);
    for (i, group) in old_leading.iter().enumerate() {
        let Some(line) = old.get(i) else {
            // Comments after the last line.
            leading[lines.len()].extend(group);
            break;
        };
        let j = first_from(line.anchor);
        let kept = lines
            .get(j)
            .is_some_and(|l| l.anchor == line.anchor && l.kind == line.kind);
        if kept {
            leading[j].extend(group);
            trailing[j] = old_trailing[i];
            continue;
        }
        // Removed with its node: nothing of the node's source text is printed.
        let k = first_from(line.node.start);
        if lines.get(k).is_none_or(|l| l.anchor >= line.node.end) {
            continue;
        }
        // A control node replaced by its child: before the next printed line.
        let next = first_from(line.anchor + 1);
        leading[next].extend(group);
        leading[next].extend(old_trailing[i]);
    }
    render(&lines, &leading, &trailing)
}

fn layout_of(tree: &Tree) -> Vec<Line> {
    let mut lines = Vec::new();
    layout(&mut lines, &tree.root, 0);
    lines
}

/// The comments before each line (one more group for the end of the file) and the one at
/// the end of each line.
type Attached<'c> = (Vec<Vec<&'c Comment>>, Vec<Option<&'c Comment>>);

/// Which line each comment goes with, by its place in the source.
fn attach<'c>(lines: &[Line], comments: &'c [Comment]) -> Attached<'c> {
    let mut leading: Vec<Vec<&Comment>> = vec![Vec::new(); lines.len() + 1];
    let mut trailing: Vec<Option<&Comment>> = vec![None; lines.len()];
    for c in comments {
        let at = c.span.start;
        let next = lines.partition_point(|l| l.anchor <= at);
        // A comment inside a leaf's parentheses belongs to that leaf.
        let inside_leaf = next
            .checked_sub(1)
            .filter(|&i| lines[i].kind == LineKind::Leaf && at < lines[i].end);
        if c.own_line {
            leading[inside_leaf.unwrap_or(next)].push(c);
        } else {
            // An end-of-line comment ends the printed line of the node it followed; a
            // second one for the same line (several lines of one leaf) goes on its own
            // line after it.
            let i = lines.partition_point(|l| l.anchor < at).saturating_sub(1);
            match trailing.get_mut(i) {
                Some(t @ None) => *t = Some(c),
                _ => leading[(i + 1).min(lines.len())].push(c),
            }
        }
    }
    (leading, trailing)
}

/// The lines with their comments.
fn render(lines: &[Line], leading: &[Vec<&Comment>], trailing: &[Option<&Comment>]) -> String {
    let mut out = String::new();
    for (i, group) in leading.iter().enumerate() {
        let indent = match lines.get(i) {
            Some(l) if l.kind == LineKind::Close => l.indent + 1,
            Some(l) => l.indent,
            None => 0,
        };
        for c in group {
            if c.blank_before && !out.is_empty() && !out.ends_with("\n\n") {
                out.push('\n');
            }
            push_indent(&mut out, indent);
            out.push_str(&c.text);
            out.push('\n');
        }
        let Some(line) = lines.get(i) else { break };
        if group.last().is_some_and(|c| c.blank_after) {
            out.push('\n');
        }
        push_indent(&mut out, line.indent);
        out.push_str(&line.text);
        if let Some(t) = trailing[i] {
            out.push(' ');
            out.push_str(&t.text);
        }
        out.push('\n');
    }
    out
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum LineKind {
    Open,
    Leaf,
    Close,
}

/// One printed line and where its node sits in the source.
struct Line {
    indent: usize,
    text: String,
    kind: LineKind,
    /// Source offset of what the line prints: a leaf or a control keyword's start, the
    /// closing `}` of a control node. Increasing along the lines of a tree from text.
    anchor: usize,
    /// End of the source text the line prints.
    end: usize,
    /// The source text of the node the line belongs to (all of it, for a control node's
    /// lines).
    node: Span,
}

fn layout(lines: &mut Vec<Line>, n: &Node, indent: usize) {
    match &n.kind {
        NodeKind::Leaf(l) => lines.push(Line {
            indent,
            text: leaf_text(l),
            kind: LineKind::Leaf,
            anchor: n.span.start,
            end: n.span.end,
            node: n.span,
        }),
        NodeKind::Control { kind, children } => {
            lines.push(Line {
                indent,
                text: format!("{} {{", kind.keyword()),
                kind: LineKind::Open,
                anchor: n.span.start,
                end: n.span.start,
                node: n.span,
            });
            for c in children {
                layout(lines, c, indent + 1);
            }
            lines.push(Line {
                indent,
                text: "}".to_string(),
                kind: LineKind::Close,
                anchor: n.span.end.saturating_sub(1),
                end: n.span.end,
                node: n.span,
            });
        }
    }
}

fn push_indent(out: &mut String, indent: usize) {
    for _ in 0..indent {
        out.push_str("    ");
    }
}

fn node(out: &mut String, n: &Node, indent: usize) {
    for _ in 0..indent {
        out.push_str("    ");
    }
    match &n.kind {
        NodeKind::Leaf(l) => {
            out.push_str(&leaf_text(l));
            out.push('\n');
        }
        NodeKind::Control { kind, children } => {
            out.push_str(kind.keyword());
            out.push_str(" {\n");
            for c in children {
                node(out, c, indent + 1);
            }
            for _ in 0..indent {
                out.push_str("    ");
            }
            out.push_str("}\n");
        }
    }
}

fn one_line(out: &mut String, n: &Node) {
    match &n.kind {
        NodeKind::Leaf(l) => out.push_str(&leaf_text(l)),
        NodeKind::Control { kind, children } => {
            out.push_str(kind.keyword());
            out.push_str(" {");
            for c in children {
                out.push(' ');
                one_line(out, c);
            }
            out.push_str(" }");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::parse_and_check;

    #[test]
    fn canonical_form() {
        let t =
            parse_and_check("selector{sequence{black_floor emit_signal(s=1)}exploration}").unwrap();
        assert_eq!(
            print(&t),
            "selector {\n    sequence {\n        black_floor(beta = 1.0)\n        emit_signal(s = 1)\n    }\n    exploration(tau = 50)\n}\n"
        );
    }

    fn fmt(src: &str) -> String {
        let t = parse_and_check(src).unwrap();
        print_with_comments(&t, &crate::comments::comments(src))
    }

    #[test]
    fn comments_are_kept_in_place() {
        let src = "// strategy\n// two lines\n\nselector{ // root\n  sequence {black_floor // on black\n\n  // then\n  emit_signal(s=1)\n  // closing\n  }\n exploration(\n // inside\n tau = 5) } // end\n\n// footer\n";
        let want = "// strategy\n// two lines\n\nselector { // root\n    sequence {\n        black_floor(beta = 1.0) // on black\n\n        // then\n        emit_signal(s = 1)\n        // closing\n    }\n    // inside\n    exploration(tau = 5)\n} // end\n\n// footer\n";
        assert_eq!(fmt(src), want);
        assert_eq!(fmt(want), want, "idempotent");
    }

    /// A tree made of `original`'s nodes (as prune makes it), printed with its comments.
    #[test]
    fn derived_trees_keep_the_comments_of_kept_nodes() {
        let src = "// strategy\nsequence { // root\n    // walk\n    exploration(tau = 5) // forever\n    // never reached\n    selector {\n        black_floor(beta = 0.5) // dead\n        stop\n    }\n    // end\n} // done\n\n// footer\n";
        let t = parse_and_check(src).unwrap();
        let mut root = t.root.clone();
        if let NodeKind::Control { children, .. } = &mut root.kind {
            children.truncate(1);
        }
        let derived = Tree::new(root);
        let out = print_derived_with_comments(&derived, &t, &crate::comments::comments(src));
        assert_eq!(
            out,
            "// strategy\nsequence { // root\n    // walk\n    exploration(tau = 5) // forever\n    // end\n} // done\n\n// footer\n"
        );
        // Nothing removed: the same as fmt.
        assert_eq!(
            print_derived_with_comments(&t, &t, &crate::comments::comments(src)),
            fmt(src)
        );

        // A control node replaced by its only child leaves its comments around the child.
        let src = "sequence { // outer\n    selector* { // inner\n        black_floor(beta = 0.5)\n        // closing\n    } // after inner\n    stop\n}\n";
        let t = parse_and_check(src).unwrap();
        let kids = t.root.children();
        let derived = Tree::new(Node {
            kind: NodeKind::Control {
                kind: crate::ControlKind::Sequence,
                children: vec![kids[0].children()[0].clone(), kids[1].clone()],
            },
            span: t.root.span,
        });
        let out = print_derived_with_comments(&derived, &t, &crate::comments::comments(src));
        assert_eq!(
            out,
            "sequence { // outer\n    // inner\n    black_floor(beta = 0.5)\n    // closing\n    // after inner\n    stop\n}\n"
        );
        assert_eq!(fmt(&out), out, "already in fmt's form");
    }

    #[test]
    fn without_comments_it_is_print() {
        let src = "selector { sequence { stop } exploration }";
        let t = parse_and_check(src).unwrap();
        assert_eq!(print_with_comments(&t, &[]), print(&t));
    }

    #[test]
    fn reals_round_trip_exactly() {
        let t = parse_and_check("sequence { fixed_probability(beta = 0.1234567890123456789) }")
            .unwrap();
        let again = parse_and_check(&print(&t)).unwrap();
        assert!(t.same(&again));
        assert_eq!(print(&t), print(&again));
    }
}
