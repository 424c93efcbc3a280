//! The canonical printer: one way to write each tree.
//!
//! Four-space indentation, one node per line, every parameter written explicitly in
//! catalogue order, parameterless leaves without parentheses. Reals are written with Rust's
//! shortest round-trip representation (always with a decimal point), so that
//! `parse(print(t))` is `t` exactly, bit for bit.

use crate::catalogue::{Signal, Value};
use crate::tree::{Leaf, Node, NodeKind, Tree};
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
        let t = parse_and_check("selector{sequence{black_floor emit_signal(s=1)}exploration}")
            .unwrap();
        assert_eq!(
            print(&t),
            "selector {\n    sequence {\n        black_floor(beta = 1.0)\n        emit_signal(s = 1)\n    }\n    exploration(tau = 50)\n}\n"
        );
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
