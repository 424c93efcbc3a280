//! Property tests over random valid trees (`bt_grammar::random`): the canonical printer
//! round-trips bit for bit, messy spellings of the same tree check to the same tree,
//! formatting with comments is idempotent, and the strict rule accepts every tree written
//! with the strict grammar's decimals.

use bt_grammar::catalogue::ParamType;
use bt_grammar::random::random_tree;
use bt_grammar::{
    comments, parse_and_check, parse_strict, print, print_with_comments, Node, NodeKind, Signal,
    Tree, Value,
};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn tree(seed: u64) -> Tree {
    random_tree(&mut ChaCha8Rng::seed_from_u64(seed))
}

/// Structural equality with reals compared by their bits (so `-0.0 != 0.0`).
fn bit_equal(a: &Node, b: &Node) -> bool {
    match (&a.kind, &b.kind) {
        (
            NodeKind::Control {
                kind: ka,
                children: ca,
            },
            NodeKind::Control {
                kind: kb,
                children: cb,
            },
        ) => ka == kb && ca.len() == cb.len() && ca.iter().zip(cb).all(|(x, y)| bit_equal(x, y)),
        (NodeKind::Leaf(la), NodeKind::Leaf(lb)) => {
            la.module == lb.module
                && la.args.len() == lb.args.len()
                && la.args.iter().zip(&lb.args).all(|(x, y)| match (x, y) {
                    (Value::Real(x), Value::Real(y)) => x.to_bits() == y.to_bits(),
                    _ => x == y,
                })
        }
        _ => false,
    }
}

/// The same tree written untidily: random whitespace and comments between tokens,
/// parameters in random order, defaults sometimes omitted, `stop()` or `stop`, trailing
/// commas, other spellings of the same numbers.
fn messy(t: &Tree, rng: &mut ChaCha8Rng) -> String {
    let mut s = String::new();
    gap(&mut s, rng);
    messy_node(&mut s, &t.root, rng);
    gap(&mut s, rng);
    s
}

fn gap(s: &mut String, rng: &mut ChaCha8Rng) {
    match rng.random_range(0..8) {
        0 => {}
        1 => s.push_str("\n\n"),
        2 => s.push_str(" // a comment { } ( = )\n"),
        3 => s.push_str("\t\r\n  "),
        4 => s.push_str("\n// own line\n\n"),
        _ => s.push(' '),
    }
}

fn messy_node(s: &mut String, n: &Node, rng: &mut ChaCha8Rng) {
    match &n.kind {
        NodeKind::Control { kind, children } => {
            s.push_str(kind.keyword());
            gap(s, rng);
            s.push('{');
            for c in children {
                gap(s, rng);
                messy_node(s, c, rng);
                s.push(' ');
            }
            gap(s, rng);
            s.push('}');
        }
        NodeKind::Leaf(l) => {
            let spec = l.module.spec();
            s.push_str(spec.name);
            let mut order: Vec<usize> = (0..spec.params.len()).collect();
            for i in (1..order.len()).rev() {
                order.swap(i, rng.random_range(0..=i));
            }
            let written: Vec<usize> = order
                .into_iter()
                .filter(|&i| l.args[i] != spec.params[i].default || rng.random_bool(0.5))
                .collect();
            if written.is_empty() && rng.random_bool(0.5) {
                return;
            }
            gap(s, rng);
            s.push('(');
            for (k, &i) in written.iter().enumerate() {
                if k > 0 {
                    s.push(',');
                }
                gap(s, rng);
                s.push_str(spec.params[i].name);
                gap(s, rng);
                s.push('=');
                gap(s, rng);
                s.push_str(&messy_value(l.args[i], rng));
            }
            if !written.is_empty() && rng.random_bool(0.3) {
                s.push(',');
            }
            gap(s, rng);
            s.push(')');
        }
    }
}

fn messy_value(v: Value, rng: &mut ChaCha8Rng) -> String {
    match v {
        Value::Int(i) => match rng.random_range(0..3) {
            0 => format!("+{i}"),
            1 => format!("00{i}"),
            _ => i.to_string(),
        },
        Value::Real(r) => match rng.random_range(0..4) {
            0 => format!("{r:e}"),
            1 => format!("{r:E}"),
            2 if r == r.trunc() && r.abs() < 1e15 => format!("{}", r as i64),
            _ => format!("{r:?}"),
        },
        Value::Signal(Signal::Any) => "any".into(),
        Value::Signal(Signal::One(x)) => x.to_string(),
    }
}

/// The tree's text with every real moved onto the strict grammar's grid and written with
/// its fixed decimals.
fn strict_text(t: &Tree) -> String {
    fn node(s: &mut String, n: &Node) {
        match &n.kind {
            NodeKind::Control { kind, children } => {
                s.push_str(kind.keyword());
                s.push_str(" { ");
                for c in children {
                    node(s, c);
                    s.push(' ');
                }
                s.push('}');
            }
            NodeKind::Leaf(l) => {
                let spec = l.module.spec();
                s.push_str(spec.name);
                if spec.params.is_empty() {
                    return;
                }
                let parts: Vec<String> = spec
                    .params
                    .iter()
                    .zip(&l.args)
                    .map(|(p, v)| match (p.ty, v) {
                        (ParamType::Real { min, max, decimals }, Value::Real(r)) => {
                            let scale = 10f64.powi(decimals as i32);
                            let q = ((r * scale).round() / scale).clamp(min, max);
                            format!("{} = {:.*}", p.name, decimals as usize, q)
                        }
                        _ => format!("{} = {}", p.name, bt_grammar::printer::value_text(*v)),
                    })
                    .collect();
                s.push('(');
                s.push_str(&parts.join(", "));
                s.push(')');
            }
        }
    }
    let mut s = String::new();
    node(&mut s, &t.root);
    s
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 10_000,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// `parse_and_check(print(t))` is `t`, bit for bit, and printing is idempotent.
    #[test]
    fn printer_round_trips(seed in any::<u64>()) {
        let t = tree(seed);
        let text = print(&t);
        let back = parse_and_check(&text)
            .map_err(|p| TestCaseError::fail(format!("{text}\n{p:?}")))?;
        prop_assert!(bit_equal(&t.root, &back.root), "{}", text);
        prop_assert_eq!(print(&back), text.clone());
        prop_assert_eq!(print_with_comments(&back, &comments(&text)), text);
    }

    /// Untidy spellings check to the same tree; `fmt` (with comments) is idempotent and
    /// keeps every comment.
    #[test]
    fn messy_text_checks_to_the_same_tree_and_fmt_is_idempotent(seed in any::<u64>()) {
        let t = tree(seed);
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x9e37_79b9_7f4a_7c15);
        let src = messy(&t, &mut rng);
        let back = parse_and_check(&src)
            .map_err(|p| TestCaseError::fail(format!("{src}\n{p:?}")))?;
        prop_assert!(bit_equal(&t.root, &back.root), "{}", src);
        let once = print_with_comments(&back, &comments(&src));
        let again = parse_and_check(&once)
            .map_err(|p| TestCaseError::fail(format!("{once}\n{p:?}")))?;
        prop_assert!(bit_equal(&t.root, &again.root));
        let twice = print_with_comments(&again, &comments(&once));
        prop_assert_eq!(&twice, &once, "source:\n{}", src);
        prop_assert_eq!(comments(&src).len(), comments(&once).len());
    }

    /// The strict rule derives these texts, and the checker accepts them.
    #[test]
    fn strict_texts_are_accepted(seed in any::<u64>()) {
        let text = strict_text(&tree(seed));
        prop_assert!(parse_strict(&text).is_ok(), "{}: {:?}", text, parse_strict(&text));
        prop_assert!(parse_and_check(&text).is_ok(), "{}", text);
    }
}

#[test]
fn awkward_reals_round_trip() {
    for beta in [
        0.0,
        1.0,
        f64::from_bits(1),
        0.1 + 0.2,
        1.0 - f64::EPSILON / 2.0,
        -0.0,
        1e-300,
    ] {
        let src = format!("selector {{ fixed_probability(beta = {beta:?}) }}");
        let t = parse_and_check(&src).expect("valid");
        let back = parse_and_check(&print(&t)).expect("valid");
        assert!(bit_equal(&t.root, &back.root), "{beta:?}");
        assert_eq!(back.leaves()[0].args[0], Value::Real(beta));
    }
}
