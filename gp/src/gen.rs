//! Random trees, leaves and parameter values, typed by level so that every result is a
//! valid Cedrata tree without retries.
//!
//! DEAP's typed generators pick a height first and then fail (IndexError) when that height
//! forces a node type that does not exist; Cedrata-GP on DEAP needed retries. Here each
//! choice is made among the options that can still be completed: arities are drawn so that
//! the leaves fit the 4-action/4-condition limit, and a leaf's kind is drawn among the
//! kinds that still have room.
//!
//! Distributions (documented, since they shape the search): a leaf is an action or a
//! condition with probability ½ each when both have room, then a module uniform within the
//! kind (as GE's grammar picks them); a parameter is uniform over its domain, reals on the
//! grid of the catalogue's decimals, `nmin <= nmax` uniform over the valid pairs; a control
//! node is one of the four kinds uniformly, with 1–3 children uniformly among the arities
//! that fit.

use crate::genome::{Gene, Genome, MAX_PARAMS, PAD};
use crate::shape::Room;
use bt_grammar::{ControlKind, LeafKind, ModuleId, ParamType, Signal, Value};
use rand::Rng;

/// A value uniform over a parameter's domain.
pub fn random_value<R: Rng>(rng: &mut R, ty: ParamType) -> Value {
    match ty {
        ParamType::Int { min, max } => Value::Int(rng.random_range(min..=max.max(min))),
        ParamType::Real { min, max, decimals } => {
            let scale = 10f64.powi(decimals.min(9) as i32);
            let lo = (min * scale).round() as i64;
            let hi = ((max * scale).round() as i64).max(lo);
            // k / scale is the double nearest the decimal, so it prints as written.
            Value::Real(rng.random_range(lo..=hi) as f64 / scale)
        }
        ParamType::Signal { any_allowed } => {
            let max = bt_grammar::catalogue::MAX_SIGNAL;
            if any_allowed {
                match rng.random_range(0..=max) {
                    0 => Value::Signal(Signal::Any),
                    k => Value::Signal(Signal::One(k)),
                }
            } else {
                Value::Signal(Signal::One(rng.random_range(1..=max)))
            }
        }
    }
}

/// Indices of the `nmin` and `nmax` parameters of a module, when it has both.
pub fn nmin_nmax(m: ModuleId) -> Option<(usize, usize)> {
    let s = m.spec();
    Some((s.param_index("nmin")?, s.param_index("nmax")?))
}

/// Fresh parameters for `module` in `[..its parameter count]` (the rest [`PAD`]), all in
/// domain, `nmin <= nmax`.
pub fn random_args<R: Rng>(rng: &mut R, module: ModuleId) -> [Value; MAX_PARAMS] {
    let spec = module.spec();
    let mut args = [PAD; MAX_PARAMS];
    for (a, p) in args.iter_mut().zip(spec.params) {
        *a = random_value(rng, p.ty);
    }
    if let Some((a, b)) = nmin_nmax(module) {
        // Rejection gives a pair uniform over the valid ones; at most a few draws.
        while matches!((args[a], args[b]), (Value::Int(x), Value::Int(y)) if x > y) {
            args[a] = random_value(rng, spec.params[a].ty);
            args[b] = random_value(rng, spec.params[b].ty);
        }
    }
    args
}

/// A module of `kind`, uniform.
pub fn random_module<R: Rng>(rng: &mut R, kind: LeafKind) -> ModuleId {
    let n = ModuleId::of_kind(kind).count();
    ModuleId::of_kind(kind)
        .nth(rng.random_range(0..n))
        .unwrap_or(ModuleId::Stop)
}

/// A leaf that fits `room` (which must have room for one leaf), and `room` updated.
pub fn random_leaf<R: Rng>(rng: &mut R, room: &mut Room) -> Gene {
    let kind = match (room.actions > 0, room.conditions > 0) {
        (true, true) => {
            if rng.random_bool(0.5) {
                LeafKind::Action
            } else {
                LeafKind::Condition
            }
        }
        (false, true) => LeafKind::Condition,
        _ => LeafKind::Action,
    };
    match kind {
        LeafKind::Action => room.actions = room.actions.saturating_sub(1),
        LeafKind::Condition => room.conditions = room.conditions.saturating_sub(1),
    }
    let module = random_module(rng, kind);
    Gene::leaf(module, random_args(rng, module))
}

pub fn random_control<R: Rng>(rng: &mut R) -> ControlKind {
    ControlKind::ALL[rng.random_range(0..ControlKind::ALL.len())]
}

/// An arity in `1..=min(3, cap)`, uniform.
fn arity<R: Rng>(rng: &mut R, cap: usize) -> usize {
    rng.random_range(1..=cap.clamp(1, bt_grammar::check::MAX_CHILDREN))
}

/// A level-2 control node with 1–3 leaves, taking at most `cap` leaves from `room`.
/// The kind is drawn after the leaves (the order of the draws is part of a run's result).
pub fn random_subtree<R: Rng>(rng: &mut R, room: &mut Room, cap: usize) -> Genome {
    let k = arity(rng, cap.min(room.total()));
    let mut out = Genome::of(Gene::control(ControlKind::Sequence, k));
    for _ in 0..k {
        out.push(random_leaf(rng, room));
    }
    set_control(&mut out, random_control(rng));
    out
}

fn set_control(g: &mut Genome, kind: ControlKind) {
    if let Some(root) = g.gene_mut(0) {
        root.op = crate::genome::Op::Control(kind);
    }
}

/// What fills a level-2 slot: a subtree with probability `p_subtree` (when there is room
/// for one leaf, a subtree always fits), otherwise a leaf.
pub fn random_level2<R: Rng>(rng: &mut R, room: &mut Room, cap: usize, p_subtree: f64) -> Genome {
    if rng.random_bool(p_subtree.clamp(0.0, 1.0)) {
        random_subtree(rng, room, cap)
    } else {
        Genome::of(random_leaf(rng, room))
    }
}

/// How initial and regenerated trees are drawn.
#[derive(Clone, Copy, Debug)]
pub struct TreeShape {
    /// Probability that a level-2 node of a *grow* tree is a control node.
    pub p_subtree: f64,
}

/// DEAP's half-and-half over Cedrata's heights: per tree, *full* or *grow* with
/// probability ½, and a height uniform in {1, 2} (root depth 0, DEAP's convention). A
/// height-1 tree is a root over leaves; a *full* height-2 tree has a control node in every
/// level-2 place; a *grow* height-2 tree has one there with probability `p_subtree`.
pub fn half_and_half<R: Rng>(rng: &mut R, shape: TreeShape) -> Genome {
    let full = rng.random_bool(0.5);
    let height = rng.random_range(1..=2);
    let p = match (height, full) {
        (1, _) => 0.0,
        (_, true) => 1.0,
        (_, false) => shape.p_subtree,
    };
    random_tree(rng, Room::FULL, p)
}

/// A root with 1–3 level-2 nodes, each a subtree with probability `p_subtree`, within
/// `room`. Arities are drawn so that every later place still gets at least one leaf; the
/// root's kind is drawn last.
pub fn random_tree<R: Rng>(rng: &mut R, mut room: Room, p_subtree: f64) -> Genome {
    let r = arity(rng, room.total());
    let mut out = Genome::of(Gene::control(ControlKind::Sequence, r));
    for i in 0..r {
        let reserve = r - i - 1;
        let cap = room.total().saturating_sub(reserve);
        // 1 + 3 × (1 + 3) nodes at most: always fits.
        out.append(&random_level2(rng, &mut room, cap, p_subtree));
    }
    set_control(&mut out, random_control(rng));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn half_and_half_is_valid_and_covers_both_heights() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let shape = TreeShape { p_subtree: 0.5 };
        let mut depths = [0usize; 4];
        let mut full_nine = 0;
        for _ in 0..20_000 {
            let g = half_and_half(&mut rng, shape);
            g.validate().unwrap();
            let t = g.to_tree();
            depths[t.root.depth()] += 1;
            if t.leaves().len() == 8 {
                full_nine += 1;
            }
        }
        assert_eq!(depths[0] + depths[1], 0);
        // height 1 half the time, plus grow trees that drew no subtree
        assert!(depths[2] > 9_000 && depths[3] > 7_000, "{depths:?}");
        assert!(full_nine > 0, "the leaf limit is reachable");
    }

    #[test]
    fn reals_are_on_the_decimal_grid_and_pairs_ordered() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let mut seen_pairs = std::collections::HashSet::new();
        for _ in 0..20_000 {
            let args = random_args(&mut rng, ModuleId::Grouping);
            let [Value::Int(a), Value::Int(b), Value::Real(alpha)] = args else {
                panic!("{args:?}")
            };
            assert!(a <= b);
            seen_pairs.insert((a, b));
            assert!((1.0..=5.0).contains(&alpha));
            let printed = format!("{alpha:?}");
            assert!(printed.split('.').nth(1).unwrap().len() <= 2, "{printed}");
        }
        assert_eq!(seen_pairs.len(), 66, "every valid (nmin, nmax) pair occurs");
    }

    #[test]
    fn every_module_occurs_with_the_documented_kind_split() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut per = [0usize; 14];
        for _ in 0..28_000 {
            let mut room = Room::FULL;
            let leaf = random_leaf(&mut rng, &mut room);
            per[leaf.module().unwrap() as usize] += 1;
        }
        for (m, &n) in per.iter().enumerate() {
            assert!((1700..2300).contains(&n), "module {m}: {n}");
        }
    }
}
