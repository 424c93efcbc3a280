//! Tree diagrams in the paper's notation: `→`, `?`, `→*`, `?*` for control nodes, actions
//! as rectangles, conditions as rounded pills, each leaf with its parameters; never-ticked
//! nodes greyed out and dashed.
//!
//! Layout is the classic tidy top-down layout: every subtree is as wide as the larger of its
//! root's box and its children's subtrees side by side, a parent is centred over its
//! children, and levels are equally spaced — so no two boxes can overlap.

use bt_grammar::printer::value_text;
use bt_grammar::{LeafKind, Node, NodeKind, Tree};
use std::fmt::Write;

/// Marks nodes by their pre-order index (the order of the text, root = 0).
pub type NodeMarks = [bool];

const CHAR_W: f64 = 7.2;
const LINE_H: f64 = 15.0;
const PAD_X: f64 = 10.0;
const GAP_X: f64 = 14.0;
const LEVEL_H: f64 = 80.0;
const MARGIN: f64 = 16.0;

struct Placed {
    index: usize,
    x: f64, // centre
    y: f64, // top
    w: f64,
    h: f64,
    lines: Vec<String>,
    shape: Shape,
    parent: Option<usize>,
}

#[derive(Clone, Copy, PartialEq)]
enum Shape {
    Control,
    Action,
    Condition,
}

fn labels(node: &Node) -> (Vec<String>, Shape) {
    match &node.kind {
        NodeKind::Control { kind, .. } => (vec![kind.symbol().to_string()], Shape::Control),
        NodeKind::Leaf(leaf) => {
            let spec = leaf.module.spec();
            let mut lines = vec![spec.name.to_string()];
            for (p, v) in spec.params.iter().zip(&leaf.args) {
                lines.push(format!("{} = {}", p.name, value_text(*v)));
            }
            let shape = match leaf.kind() {
                LeafKind::Action => Shape::Action,
                LeafKind::Condition => Shape::Condition,
            };
            (lines, shape)
        }
    }
}

fn box_size(lines: &[String], shape: Shape) -> (f64, f64) {
    let chars = lines.iter().map(|l| l.chars().count()).max().unwrap_or(1) as f64;
    let w = match shape {
        Shape::Control => 46.0_f64.max(chars * CHAR_W * 1.6 + 2.0 * PAD_X),
        _ => chars * CHAR_W + 2.0 * PAD_X,
    };
    (w, lines.len() as f64 * LINE_H + 12.0)
}

/// Width of the subtree rooted at `node`.
fn subtree_width(node: &Node) -> f64 {
    let (lines, shape) = labels(node);
    let own = box_size(&lines, shape).0;
    let kids = node.children();
    if kids.is_empty() {
        return own;
    }
    let sum: f64 = kids.iter().map(subtree_width).sum::<f64>() + GAP_X * (kids.len() as f64 - 1.0);
    own.max(sum)
}

fn place(
    node: &Node,
    left: f64,
    level: usize,
    parent: Option<usize>,
    next: &mut usize,
    out: &mut Vec<Placed>,
) {
    let index = *next;
    *next += 1;
    let width = subtree_width(node);
    let (lines, shape) = labels(node);
    let (w, h) = box_size(&lines, shape);
    out.push(Placed {
        index,
        x: left + width / 2.0,
        y: MARGIN + level as f64 * LEVEL_H,
        w,
        h,
        lines,
        shape,
        parent,
    });
    let kids = node.children();
    if kids.is_empty() {
        return;
    }
    let sum: f64 = kids.iter().map(subtree_width).sum::<f64>() + GAP_X * (kids.len() as f64 - 1.0);
    let mut x = left + (width - sum) / 2.0;
    for k in kids {
        let kw = subtree_width(k);
        place(k, x, level + 1, Some(index), next, out);
        x += kw + GAP_X;
    }
}

fn layout(tree: &Tree) -> (Vec<Placed>, f64, f64) {
    let mut out = Vec::new();
    let mut next = 0;
    place(&tree.root, MARGIN, 0, None, &mut next, &mut out);
    let width = subtree_width(&tree.root) + 2.0 * MARGIN;
    let height = out.iter().map(|p| p.y + p.h).fold(0.0_f64, f64::max) + MARGIN;
    (out, width, height)
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The tree as a standalone SVG document. `dead[i]` greys out the node of pre-order index
/// `i` (pass an empty slice for none).
pub fn svg(tree: &Tree, dead: &NodeMarks) -> String {
    let (nodes, width, height) = layout(tree);
    let is_dead = |i: usize| dead.get(i).copied().unwrap_or(false);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="DejaVu Sans Mono, monospace" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    // Edges first, so boxes are drawn over them.
    for n in &nodes {
        if let Some(p) = n.parent {
            let parent = &nodes[p];
            let dash = if is_dead(n.index) {
                r#" stroke-dasharray="4 3""#
            } else {
                ""
            };
            let colour = if is_dead(n.index) {
                "#bbbbbb"
            } else {
                "#555555"
            };
            let _ = writeln!(
                s,
                r#"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{colour}" stroke-width="1.2"{dash}/>"#,
                parent.x,
                parent.y + parent.h,
                n.x,
                n.y
            );
        }
    }
    for n in &nodes {
        let dead = is_dead(n.index);
        let (fill, stroke, text) = match (n.shape, dead) {
            (_, true) => ("#f2f2f2", "#bbbbbb", "#9a9a9a"),
            (Shape::Control, false) => ("#ffffff", "#333333", "#111111"),
            (Shape::Action, false) => ("#dbeafe", "#1d4ed8", "#0b2a6b"),
            (Shape::Condition, false) => ("#fef3c7", "#b45309", "#5b3204"),
        };
        let dash = if dead {
            r#" stroke-dasharray="4 3""#
        } else {
            ""
        };
        let x0 = n.x - n.w / 2.0;
        let rx = match n.shape {
            Shape::Condition => n.h / 2.0,
            Shape::Action => 3.0,
            Shape::Control => 0.0,
        };
        let _ = writeln!(
            s,
            "<g><title>node {}{}</title>",
            n.index,
            if dead { " (never ticked)" } else { "" }
        );
        let _ = writeln!(
            s,
            r#"<rect x="{x0:.1}" y="{:.1}" width="{:.1}" height="{:.1}" rx="{rx:.1}" fill="{fill}" stroke="{stroke}" stroke-width="1.4"{dash}/>"#,
            n.y, n.w, n.h
        );
        for (i, line) in n.lines.iter().enumerate() {
            let (size, weight) = match (n.shape, i) {
                (Shape::Control, _) => ("18", "bold"),
                (_, 0) => ("12", "bold"),
                _ => ("11", "normal"),
            };
            let y = n.y + 6.0 + LINE_H * (i as f64 + 0.8);
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{y:.1}" text-anchor="middle" font-size="{size}" font-weight="{weight}" fill="{text}">{}</text>"#,
                n.x,
                esc(line)
            );
        }
        let _ = writeln!(s, "</g>");
    }
    s.push_str("</svg>\n");
    s
}

/// The tree in Graphviz dot.
pub fn dot(tree: &Tree, dead: &NodeMarks) -> String {
    let (nodes, _, _) = layout(tree);
    let is_dead = |i: usize| dead.get(i).copied().unwrap_or(false);
    let mut s =
        String::from("digraph bt {\n  node [fontname=\"monospace\"];\n  edge [arrowhead=none];\n");
    for n in &nodes {
        let dead = is_dead(n.index);
        // One `style` per node: Graphviz keeps only the last one given.
        let (shape, style, fill) = match n.shape {
            Shape::Control => ("box", "solid", "white"),
            Shape::Action => ("box", "rounded,filled", "#dbeafe"),
            Shape::Condition => ("ellipse", "filled", "#fef3c7"),
        };
        let style = match (dead, n.shape) {
            (true, Shape::Control) => "dashed".to_string(),
            (true, Shape::Action) => "rounded,filled,dashed".to_string(),
            (true, Shape::Condition) => "filled,dashed".to_string(),
            (false, _) => style.to_string(),
        };
        let (fill, colour) = if dead {
            ("#f2f2f2", "gray")
        } else {
            (fill, "black")
        };
        let label = n
            .lines
            .iter()
            .map(|l| l.replace('\\', "\\\\").replace('"', "\\\""))
            .collect::<Vec<_>>()
            .join("\\n");
        let shape = format!(
            "{shape}, style=\"{style}\", fillcolor=\"{fill}\", color={colour}, fontcolor={colour}"
        );
        let _ = writeln!(s, "  n{} [label=\"{label}\", shape={shape}];", n.index);
    }
    for n in &nodes {
        if let Some(p) = n.parent {
            let style = if is_dead(n.index) {
                " [style=dashed, color=gray]"
            } else {
                ""
            };
            let _ = writeln!(s, "  n{p} -> n{}{style};", n.index);
        }
    }
    s.push_str("}\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use bt_grammar::parse_and_check;

    const T: &str = "selector { sequence { black_floor(beta = 1.0) emit_signal(s = 1) } \
                     sequence* { receiving_signal(s = 1) meeting(s = 1, dmin = 10.0, alpha = 3.0) } \
                     exploration(tau = 60) }";

    #[test]
    fn boxes_never_overlap() {
        let tree = parse_and_check(T).unwrap();
        let (nodes, w, _) = layout(&tree);
        assert_eq!(nodes.len(), tree.root.size());
        for a in &nodes {
            assert!(a.x - a.w / 2.0 >= 0.0 && a.x + a.w / 2.0 <= w);
            for b in &nodes {
                if a.index < b.index && (a.y - b.y).abs() < 1.0 {
                    let apart = (a.x - b.x).abs() >= (a.w + b.w) / 2.0;
                    assert!(apart, "nodes {} and {} overlap", a.index, b.index);
                }
            }
        }
    }

    #[test]
    fn svg_has_symbols_params_and_dead_style() {
        let tree = parse_and_check(T).unwrap();
        let mut dead = vec![false; tree.root.size()];
        dead[7] = true;
        let s = svg(&tree, &dead);
        assert!(s.starts_with("<svg"));
        for needle in [
            "?",
            "→",
            "→*",
            "meeting",
            "dmin = 10.0",
            "tau = 60",
            "never ticked",
        ] {
            assert!(s.contains(needle), "missing {needle}");
        }
        assert_eq!(s.matches("stroke-dasharray").count(), 2); // the dead box and its edge
    }

    #[test]
    fn dot_lists_every_node_and_edge() {
        let tree = parse_and_check(T).unwrap();
        let d = dot(&tree, &[]);
        assert_eq!(d.matches("[label=").count(), tree.root.size());
        assert_eq!(d.matches(" -> ").count(), tree.root.size() - 1);
        // Graphviz keeps only the last `style` of a node: exactly one per node line.
        let mut dead = vec![false; tree.root.size()];
        dead[7] = true;
        let d = dot(&tree, &dead);
        for line in d.lines().filter(|l| l.contains("[label=")) {
            assert_eq!(line.matches("style=").count(), 1, "{line}");
        }
        assert!(d.contains("filled,dashed") || d.contains("rounded,filled,dashed"));
    }
}
