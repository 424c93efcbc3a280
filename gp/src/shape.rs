//! The Cedrata shape, by level: leaf counts and the room they leave, and a validity check
//! that the operators' tests hold every result to.
//!
//! Level 1 is the root (a control node with 1–3 children), level 2 its children (a leaf, or
//! a control node with 1–3 leaves), level 3 their children (leaves only). A tree has at most
//! 4 actions and 4 conditions. Every leaf holds all its parameters, in domain, with
//! `nmin <= nmax`.

use bt_grammar::check::{MAX_ACTIONS, MAX_CHILDREN, MAX_CONDITIONS};
use bt_grammar::{LeafKind, Node, NodeKind, ParamType, Signal, Tree, Value};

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

/// Most nodes of a Cedrata tree's layout: the root, 3 level-2 nodes, 9 level-3 leaves
/// (the leaf limits allow 8, so a valid tree has at most 12; a genome holds 13).
pub const MAX_NODES: usize = 13;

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
