//! The Cedrata shape, by level: where a node sits, what may sit there, and a validity
//! check that the operators' tests hold every result to.
//!
//! Level 1 is the root (a control node with 1–3 children), level 2 its children (a leaf, or
//! a control node with 1–3 leaves), level 3 their children (leaves only). A tree has at most
//! 4 actions and 4 conditions. Every leaf holds all its parameters, in domain, with
//! `nmin <= nmax`.

use bt_grammar::check::{MAX_ACTIONS, MAX_CHILDREN, MAX_CONDITIONS};
use bt_grammar::{LeafKind, Node, NodeKind, ParamType, Signal, Tree, Value};

/// The place of a node in a Cedrata tree.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Pos {
    Root,
    /// Child `i` of the root.
    L2(usize),
    /// Child `j` of the root's child `i`.
    L3(usize, usize),
}

impl Pos {
    /// Whether a control node may sit here (the root and level 2 take one; level 3 does
    /// not).
    pub fn takes_control(self) -> bool {
        !matches!(self, Pos::L3(..))
    }
}

/// Action and condition leaves of a subtree.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Counts {
    pub actions: usize,
    pub conditions: usize,
}

impl Counts {
    pub fn of(n: &Node) -> Counts {
        let mut c = Counts::default();
        n.walk(&mut |m| {
            if let Some(l) = m.as_leaf() {
                match l.kind() {
                    LeafKind::Action => c.actions += 1,
                    LeafKind::Condition => c.conditions += 1,
                }
            }
        });
        c
    }
    pub fn fits(self) -> bool {
        self.actions <= MAX_ACTIONS && self.conditions <= MAX_CONDITIONS
    }
    /// `self − a + b`, the counts after replacing a subtree counted `a` by one counted `b`.
    pub fn swap(self, a: Counts, b: Counts) -> Counts {
        Counts {
            actions: self.actions + b.actions - a.actions,
            conditions: self.conditions + b.conditions - a.conditions,
        }
    }
    /// The leaves still allowed besides `self`: (actions, conditions).
    pub fn room(self) -> Room {
        Room {
            actions: MAX_ACTIONS.saturating_sub(self.actions),
            conditions: MAX_CONDITIONS.saturating_sub(self.conditions),
        }
    }
}

/// How many more action and condition leaves a tree may take.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Room {
    pub actions: usize,
    pub conditions: usize,
}

impl Room {
    pub const FULL: Room = Room {
        actions: MAX_ACTIONS,
        conditions: MAX_CONDITIONS,
    };
    pub fn total(self) -> usize {
        self.actions + self.conditions
    }
}

/// Most nodes of a Cedrata tree: the root, 3 level-2 nodes, 9 level-3 leaves.
pub const MAX_NODES: usize = 13;

/// The positions of a tree, held inline (the operators run millions of times, and a
/// Cedrata tree has at most [`MAX_NODES`] nodes).
#[derive(Clone, Copy, Debug)]
pub struct Positions {
    items: [Pos; MAX_NODES],
    len: usize,
}

impl Positions {
    pub fn as_slice(&self) -> &[Pos] {
        &self.items[..self.len]
    }
    fn push(&mut self, p: Pos) {
        // A valid tree never has more; extra nodes of an invalid tree are not offered to
        // the operators rather than panicking.
        if self.len < MAX_NODES {
            self.items[self.len] = p;
            self.len += 1;
        }
    }
}

/// Every position of a tree, in pre-order.
pub fn positions(t: &Tree) -> Positions {
    let mut out = Positions {
        items: [Pos::Root; MAX_NODES],
        len: 0,
    };
    out.push(Pos::Root);
    for (i, c) in t.root.children().iter().enumerate() {
        out.push(Pos::L2(i));
        for j in 0..c.children().len() {
            out.push(Pos::L3(i, j));
        }
    }
    out
}

pub fn get(t: &Tree, p: Pos) -> &Node {
    match p {
        Pos::Root => &t.root,
        Pos::L2(i) => &t.root.children()[i],
        Pos::L3(i, j) => &t.root.children()[i].children()[j],
    }
}

fn children_mut(n: &mut Node) -> Option<&mut Vec<Node>> {
    match &mut n.kind {
        NodeKind::Control { children, .. } => Some(children),
        NodeKind::Leaf(_) => None,
    }
}

/// The node at `p`, mutably; `None` if `p` is not in the tree.
pub fn get_mut(t: &mut Tree, p: Pos) -> Option<&mut Node> {
    match p {
        Pos::Root => Some(&mut t.root),
        Pos::L2(i) => children_mut(&mut t.root)?.get_mut(i),
        Pos::L3(i, j) => children_mut(children_mut(&mut t.root)?.get_mut(i)?)?.get_mut(j),
    }
}

/// Whether a value is of the parameter's type and inside its domain.
pub fn value_in_domain(ty: ParamType, v: Value) -> bool {
    match (ty, v) {
        (ParamType::Int { min, max }, Value::Int(x)) => min <= x && x <= max,
        (ParamType::Real { min, max, .. }, Value::Real(x)) => min <= x && x <= max,
        (ParamType::Signal { any_allowed }, Value::Signal(s)) => match s {
            Signal::Any => any_allowed,
            Signal::One(k) => (1..=bt_grammar::catalogue::MAX_SIGNAL).contains(&k),
        },
        _ => false,
    }
}

/// Checks every Cedrata constraint; the message says which one fails. The operators keep
/// trees valid by construction, and the tests check it with this function and with
/// `bt_grammar::parse_and_check` on the printed tree.
pub fn validate(t: &Tree) -> Result<(), String> {
    let NodeKind::Control { children, .. } = &t.root.kind else {
        return Err("the root is a leaf".into());
    };
    if children.is_empty() || children.len() > MAX_CHILDREN {
        return Err(format!("the root has {} children", children.len()));
    }
    for c in children {
        if let NodeKind::Control { children: gc, .. } = &c.kind {
            if gc.is_empty() || gc.len() > MAX_CHILDREN {
                return Err(format!("a level-2 node has {} children", gc.len()));
            }
            if gc.iter().any(|g| g.as_leaf().is_none()) {
                return Err("a level-3 node is not a leaf".into());
            }
        }
    }
    if !Counts::of(&t.root).fits() {
        let c = Counts::of(&t.root);
        return Err(format!(
            "{} actions and {} conditions",
            c.actions, c.conditions
        ));
    }
    for l in t.leaves() {
        let spec = l.module.spec();
        if l.args.len() != spec.params.len() {
            return Err(format!("{} has {} arguments", spec.name, l.args.len()));
        }
        for (p, v) in spec.params.iter().zip(&l.args) {
            if !value_in_domain(p.ty, *v) {
                return Err(format!(
                    "{}.{} = {v:?} is out of its domain",
                    spec.name, p.name
                ));
            }
        }
        if let (Some(Value::Int(a)), Some(Value::Int(b))) = (l.arg("nmin"), l.arg("nmax")) {
            if a > b {
                return Err(format!("{}: nmin {a} > nmax {b}", spec.name));
            }
        }
    }
    Ok(())
}
