//! A seedable generator of random Cedrata trees for the round-trip property tests of
//! [`crate::automode`] and [`crate::btcpp`]. Seeded splitmix64, no dependency: the same
//! seed gives the same trees on every machine.

use bt_grammar::catalogue::{LeafKind, ModuleId, ParamType, Signal, Value, MAX_SIGNAL};
use bt_grammar::{ControlKind, Leaf, Node, Tree};

pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `0..n`.
    pub fn below(&mut self, n: u64) -> u64 {
        self.next_u64() % n
    }
    /// Uniform in [0, 1), 53 bits.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A random value of a parameter: the bounds, round numbers and full-precision reals.
fn value(rng: &mut Rng, ty: ParamType) -> Value {
    match ty {
        ParamType::Int { min, max } => Value::Int(min + rng.below((max - min + 1) as u64) as i64),
        ParamType::Real { min, max, .. } => Value::Real(match rng.below(4) {
            0 => min,
            1 => max,
            2 => (min + rng.unit() * (max - min)).round(),
            _ => min + rng.unit() * (max - min),
        }),
        ParamType::Signal { any_allowed } => {
            if any_allowed && rng.below(4) == 0 {
                Value::Signal(Signal::Any)
            } else {
                Value::Signal(Signal::One(1 + rng.below(u64::from(MAX_SIGNAL)) as u8))
            }
        }
    }
}

fn leaf(rng: &mut Rng, kind: LeafKind) -> Node {
    let modules: Vec<ModuleId> = ModuleId::of_kind(kind).collect();
    let module = modules[rng.below(modules.len() as u64) as usize];
    let mut args: Vec<Value> = module
        .spec()
        .params
        .iter()
        .map(|p| value(rng, p.ty))
        .collect();
    if let (Some(a), Some(b)) = (
        module.spec().param_index("nmin"),
        module.spec().param_index("nmax"),
    ) {
        if let (Value::Int(x), Value::Int(y)) = (args[a], args[b]) {
            if x > y {
                args.swap(a, b);
            }
        }
    }
    Node::leaf(Leaf::new(module, args))
}

fn control(rng: &mut Rng) -> ControlKind {
    ControlKind::ALL[rng.below(4) as usize]
}

/// A random tree that satisfies the Cedrata rules: up to 3 levels, 1 to 3 children per
/// control node, at most 4 actions and 4 conditions.
pub fn tree(rng: &mut Rng) -> Tree {
    let mut budget = [4usize, 4usize]; // actions, conditions left
    let pick_leaf = |rng: &mut Rng, budget: &mut [usize; 2]| -> Option<Node> {
        let kind = if rng.below(2) == 0 {
            LeafKind::Action
        } else {
            LeafKind::Condition
        };
        let (i, kind) = match kind {
            LeafKind::Action if budget[0] > 0 => (0, LeafKind::Action),
            LeafKind::Condition if budget[1] > 0 => (1, LeafKind::Condition),
            _ if budget[0] > 0 => (0, LeafKind::Action),
            _ if budget[1] > 0 => (1, LeafKind::Condition),
            _ => return None,
        };
        budget[i] -= 1;
        Some(leaf(rng, kind))
    };
    let n = 1 + rng.below(3);
    let mut children = Vec::new();
    for _ in 0..n {
        if rng.below(2) == 0 {
            let m = 1 + rng.below(3);
            let mut grand = Vec::new();
            for _ in 0..m {
                if let Some(l) = pick_leaf(rng, &mut budget) {
                    grand.push(l);
                }
            }
            if !grand.is_empty() {
                children.push(Node::control(control(rng), grand));
            }
        } else if let Some(l) = pick_leaf(rng, &mut budget) {
            children.push(l);
        }
    }
    if children.is_empty() {
        children.push(leaf(rng, LeafKind::Action));
    }
    Tree::new(Node::control(control(rng), children))
}
