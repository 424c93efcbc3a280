//! The checked behavior tree: what the checker produces from the syntax tree, and what
//! the printer, the static analysis, the runtime, GP and GE work on.
//!
//! Every leaf holds all its parameters, in catalogue order, already checked against their
//! domains. Spans point back into the source when the tree came from text, and are
//! [`Span::NONE`] when it was built by a program (GP, GE, import). Equality of trees
//! ([`Tree::same`]) ignores spans, because two trees that print the same are the same tree.

use crate::catalogue::{LeafKind, ModuleId, Value};
use std::fmt;

/// A byte range `start..end` in the source text.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Span {
    pub start: usize,
    pub end: usize,
}

impl Span {
    /// The span of a node that has no source text.
    pub const NONE: Span = Span { start: 0, end: 0 };
    pub fn new(start: usize, end: usize) -> Span {
        Span { start, end }
    }
    pub fn range(self) -> std::ops::Range<usize> {
        self.start..self.end
    }
}

/// The four control nodes of Cedrata.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ControlKind {
    Sequence,
    Selector,
    SequenceStar,
    SelectorStar,
}

impl ControlKind {
    pub const ALL: [ControlKind; 4] = [
        ControlKind::Sequence,
        ControlKind::Selector,
        ControlKind::SequenceStar,
        ControlKind::SelectorStar,
    ];
    /// The keyword in `.bt` files.
    pub fn keyword(self) -> &'static str {
        match self {
            ControlKind::Sequence => "sequence",
            ControlKind::Selector => "selector",
            ControlKind::SequenceStar => "sequence*",
            ControlKind::SelectorStar => "selector*",
        }
    }
    /// The paper's symbol (→, ?, →*, ?*).
    pub fn symbol(self) -> &'static str {
        match self {
            ControlKind::Sequence => "→",
            ControlKind::Selector => "?",
            ControlKind::SequenceStar => "→*",
            ControlKind::SelectorStar => "?*",
        }
    }
    pub fn from_keyword(s: &str) -> Option<ControlKind> {
        ControlKind::ALL.into_iter().find(|k| k.keyword() == s)
    }
    /// Whether the node remembers its running child between ticks.
    pub fn has_memory(self) -> bool {
        matches!(self, ControlKind::SequenceStar | ControlKind::SelectorStar)
    }
    /// Whether it is a sequence (stops at the first failure) rather than a selector.
    pub fn is_sequence(self) -> bool {
        matches!(self, ControlKind::Sequence | ControlKind::SequenceStar)
    }
}

impl fmt::Display for ControlKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.keyword())
    }
}

/// A leaf: a module with all its parameters in catalogue order.
#[derive(Clone, Debug, PartialEq)]
pub struct Leaf {
    pub module: ModuleId,
    pub args: Vec<Value>,
    /// Span of each argument's value (`Span::NONE` where it was defaulted or synthesised).
    pub arg_spans: Vec<Span>,
}

impl Leaf {
    /// A leaf with every parameter at its default.
    pub fn with_defaults(module: ModuleId) -> Leaf {
        let args = module.spec().default_args();
        let arg_spans = vec![Span::NONE; args.len()];
        Leaf {
            module,
            args,
            arg_spans,
        }
    }
    /// A leaf with the given arguments (catalogue order) and no spans.
    pub fn new(module: ModuleId, args: Vec<Value>) -> Leaf {
        let arg_spans = vec![Span::NONE; args.len()];
        Leaf {
            module,
            args,
            arg_spans,
        }
    }
    pub fn kind(&self) -> LeafKind {
        self.module.kind()
    }
    /// The value of a parameter by name.
    pub fn arg(&self, name: &str) -> Option<Value> {
        self.module
            .spec()
            .param_index(name)
            .and_then(|i| self.args.get(i).copied())
    }
}

/// A node of the checked tree.
#[derive(Clone, Debug, PartialEq)]
pub enum NodeKind {
    Control {
        kind: ControlKind,
        children: Vec<Node>,
    },
    Leaf(Leaf),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    pub kind: NodeKind,
    pub span: Span,
}

impl Node {
    pub fn control(kind: ControlKind, children: Vec<Node>) -> Node {
        Node {
            kind: NodeKind::Control { kind, children },
            span: Span::NONE,
        }
    }
    pub fn leaf(leaf: Leaf) -> Node {
        Node {
            kind: NodeKind::Leaf(leaf),
            span: Span::NONE,
        }
    }
    pub fn children(&self) -> &[Node] {
        match &self.kind {
            NodeKind::Control { children, .. } => children,
            NodeKind::Leaf(_) => &[],
        }
    }
    pub fn as_leaf(&self) -> Option<&Leaf> {
        match &self.kind {
            NodeKind::Leaf(l) => Some(l),
            NodeKind::Control { .. } => None,
        }
    }
    /// Number of nodes in this subtree.
    pub fn size(&self) -> usize {
        1 + self.children().iter().map(Node::size).sum::<usize>()
    }
    /// Levels of this subtree (a leaf has depth 1).
    pub fn depth(&self) -> usize {
        1 + self.children().iter().map(Node::depth).max().unwrap_or(0)
    }
    /// Visits the nodes in pre-order (the order of the text).
    pub fn walk<'a>(&'a self, f: &mut impl FnMut(&'a Node)) {
        f(self);
        for c in self.children() {
            c.walk(f);
        }
    }
    /// Structural equality that ignores spans.
    pub fn same(&self, other: &Node) -> bool {
        match (&self.kind, &other.kind) {
            (
                NodeKind::Control {
                    kind: a,
                    children: ca,
                },
                NodeKind::Control {
                    kind: b,
                    children: cb,
                },
            ) => a == b && ca.len() == cb.len() && ca.iter().zip(cb).all(|(x, y)| x.same(y)),
            (NodeKind::Leaf(a), NodeKind::Leaf(b)) => a.module == b.module && a.args == b.args,
            _ => false,
        }
    }
    /// A copy with every span cleared.
    pub fn without_spans(&self) -> Node {
        let kind = match &self.kind {
            NodeKind::Control { kind, children } => NodeKind::Control {
                kind: *kind,
                children: children.iter().map(Node::without_spans).collect(),
            },
            NodeKind::Leaf(l) => NodeKind::Leaf(Leaf::new(l.module, l.args.clone())),
        };
        Node {
            kind,
            span: Span::NONE,
        }
    }
}

/// A whole behavior tree (one per `.bt` file).
#[derive(Clone, Debug, PartialEq)]
pub struct Tree {
    pub root: Node,
}

impl Tree {
    pub fn new(root: Node) -> Tree {
        Tree { root }
    }
    /// Structural equality that ignores spans.
    pub fn same(&self, other: &Tree) -> bool {
        self.root.same(&other.root)
    }
    /// All leaves in pre-order.
    pub fn leaves(&self) -> Vec<&Leaf> {
        let mut out = Vec::new();
        self.root.walk(&mut |n| {
            if let Some(l) = n.as_leaf() {
                out.push(l);
            }
        });
        out
    }
    /// Number of action and condition leaves.
    pub fn leaf_counts(&self) -> (usize, usize) {
        let leaves = self.leaves();
        let actions = leaves
            .iter()
            .filter(|l| l.kind() == LeafKind::Action)
            .count();
        (actions, leaves.len() - actions)
    }
}
