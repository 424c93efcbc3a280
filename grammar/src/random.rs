//! Random valid Cedrata trees, from an explicit random number generator.
//!
//! GP initialises populations with it, and the printer, import/export and JIT tests use it
//! to cover the whole language: every shape Cedrata allows (root with 1–3 children, level-2
//! nodes that are leaves or control nodes with 1–3 leaves, at most 4 actions and 4
//! conditions), every module, every parameter inside its domain. Reals are deliberately
//! awkward some of the time (domain ends, the neighbours of the ends, subnormals,
//! `0.1 + 0.2`, full 53-bit mantissas) so that round-trip tests exercise the printer. The
//! same generator state gives the same tree: pass a seeded generator (e.g.
//! `rand_chacha::ChaCha8Rng::seed_from_u64(seed)`) to make a test or a run reproducible.

use crate::catalogue::{LeafKind, ModuleId, ParamSpec, ParamType, Signal, Value, MAX_SIGNAL};
use crate::check::{MAX_ACTIONS, MAX_CHILDREN, MAX_CONDITIONS};
use crate::tree::{ControlKind, Leaf, Node, Tree};
use rand::Rng;

/// A random tree that passes the checker.
pub fn random_tree<R: Rng + ?Sized>(rng: &mut R) -> Tree {
    let mut budget = Budget {
        actions: MAX_ACTIONS,
        conditions: MAX_CONDITIONS,
    };
    let n = rng.random_range(1..=MAX_CHILDREN);
    let mut children = Vec::with_capacity(n);
    for _ in 0..n {
        if budget.total() == 0 {
            break;
        }
        if rng.random_bool(0.4) {
            let m = rng.random_range(1..=MAX_CHILDREN).min(budget.total());
            let leaves = (0..m)
                .map(|_| Node::leaf(random_leaf_within(rng, &mut budget)))
                .collect();
            children.push(Node::control(random_control(rng), leaves));
        } else {
            children.push(Node::leaf(random_leaf_within(rng, &mut budget)));
        }
    }
    Tree::new(Node::control(random_control(rng), children))
}

/// One of the four control nodes, uniformly.
pub fn random_control<R: Rng + ?Sized>(rng: &mut R) -> ControlKind {
    ControlKind::ALL[rng.random_range(0..ControlKind::ALL.len())]
}

/// A random leaf of the given kind, with random in-domain parameters.
pub fn random_leaf<R: Rng + ?Sized>(rng: &mut R, kind: LeafKind) -> Leaf {
    let modules: Vec<ModuleId> = ModuleId::of_kind(kind).collect();
    let module = modules[rng.random_range(0..modules.len())];
    Leaf::new(module, random_args(rng, module))
}

/// Random in-domain arguments of a module, in catalogue order, with `nmin <= nmax`.
pub fn random_args<R: Rng + ?Sized>(rng: &mut R, module: ModuleId) -> Vec<Value> {
    let spec = module.spec();
    let mut args: Vec<Value> = spec.params.iter().map(|p| random_value(rng, p)).collect();
    if let (Some(a), Some(b)) = (spec.param_index("nmin"), spec.param_index("nmax")) {
        if let (Value::Int(x), Value::Int(y)) = (args[a], args[b]) {
            if x > y {
                args.swap(a, b);
            }
        }
    }
    args
}

/// A random value inside a parameter's domain.
pub fn random_value<R: Rng + ?Sized>(rng: &mut R, p: &ParamSpec) -> Value {
    match p.ty {
        ParamType::Int { min, max } => Value::Int(rng.random_range(min..=max)),
        ParamType::Signal { any_allowed } => {
            if any_allowed && rng.random_range(0..=MAX_SIGNAL) == 0 {
                Value::Signal(Signal::Any)
            } else {
                Value::Signal(Signal::One(rng.random_range(1..=MAX_SIGNAL)))
            }
        }
        ParamType::Real { min, max, decimals } => Value::Real(random_real(rng, min, max, decimals)),
    }
}

/// A real in `[min, max]`: on the strict grammar's grid half of the time, otherwise an
/// awkward value.
fn random_real<R: Rng + ?Sized>(rng: &mut R, min: f64, max: f64, decimals: u32) -> f64 {
    let scale = 10f64.powi(decimals as i32);
    let v = match rng.random_range(0..10) {
        0 => min,
        1 => max,
        2 => next_up(min),
        3 => next_down(max),
        4 if min == 0.0 => f64::from_bits(rng.random_range(1..1u64 << 52)), // subnormal
        4 => min + (0.1 + 0.2),
        5..=7 => {
            let steps = ((max - min) * scale).round() as i64;
            (min * scale + rng.random_range(0..=steps) as f64) / scale
        }
        _ => min + (max - min) * rng.random::<f64>(),
    };
    v.clamp(min, max)
}

fn next_up(x: f64) -> f64 {
    if x == 0.0 {
        f64::from_bits(1)
    } else {
        f64::from_bits(x.to_bits() + 1) // x > 0 in every domain
    }
}

fn next_down(x: f64) -> f64 {
    f64::from_bits(x.to_bits() - 1) // x > 0 at every domain's upper end
}

/// How many more actions and conditions a tree may take.
struct Budget {
    actions: usize,
    conditions: usize,
}

impl Budget {
    fn total(&self) -> usize {
        self.actions + self.conditions
    }
}

/// A random leaf whose kind still fits the budget (the budget must not be empty).
fn random_leaf_within<R: Rng + ?Sized>(rng: &mut R, b: &mut Budget) -> Leaf {
    let action = match (b.actions, b.conditions) {
        (0, _) => false,
        (_, 0) => true,
        _ => rng.random_bool(0.5),
    };
    if action {
        b.actions -= 1;
        random_leaf(rng, LeafKind::Action)
    } else {
        b.conditions = b.conditions.saturating_sub(1);
        random_leaf(rng, LeafKind::Condition)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn same_seed_same_tree() {
        let a = random_tree(&mut ChaCha8Rng::seed_from_u64(7));
        let b = random_tree(&mut ChaCha8Rng::seed_from_u64(7));
        assert!(a.same(&b));
    }

    #[test]
    fn covers_every_module_and_control_node() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut modules = std::collections::HashSet::new();
        let mut controls = std::collections::HashSet::new();
        let mut sizes = std::collections::HashSet::new();
        for _ in 0..2000 {
            let t = random_tree(&mut rng);
            t.root.walk(&mut |n| match &n.kind {
                crate::tree::NodeKind::Leaf(l) => {
                    modules.insert(l.module);
                }
                crate::tree::NodeKind::Control { kind, .. } => {
                    controls.insert(*kind);
                }
            });
            sizes.insert(t.root.size());
        }
        assert_eq!(modules.len(), 14);
        assert_eq!(controls.len(), 4);
        assert!(
            sizes.contains(&2) && sizes.iter().any(|&s| s >= 10),
            "{sizes:?}"
        );
    }
}
