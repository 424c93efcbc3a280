//! Cedrata-GP's variation operators, typed by level: each draws only among the changes
//! that leave a valid Cedrata tree, so no result needs repair or rejection.
//!
//! Compared with DEAP (reference/ge-gp-spec.md §2), three defects are gone: generation
//! never fails on an impossible height (see [`crate::gen`]); shrink always makes the tree
//! smaller when it can (DEAP's needs a node typed like its own child, which a layered
//! tree has none of, so it never changed anything); node replacement and uniform mutation
//! can reach the root (DEAP's node replacement never touches it).
//!
//! Every operator returns whether it changed the tree.

use crate::gen::{self, nmin_nmax, random_value, TreeShape};
use crate::shape::{get, get_mut, positions, Counts, Pos, MAX_NODES};
use bt_grammar::{ControlKind, Leaf, LeafKind, ModuleId, Node, NodeKind, Tree, Value};
use rand::Rng;

/// One-point (subtree) crossover: swaps a non-root subtree of `a` with one of `b`, drawn
/// uniformly among the pairs that keep both trees valid: a control node moves only into a
/// level-2 place, a leaf anywhere, and both trees keep at most 4 actions and 4 conditions.
/// Pairs of identical subtrees are skipped, since swapping them changes nothing. The root
/// is not a crossover point: swapping roots swaps whole trees.
pub fn crossover<R: Rng>(rng: &mut R, a: &mut Tree, b: &mut Tree) -> bool {
    let ca = Counts::of(&a.root);
    let cb = Counts::of(&b.root);
    let describe = |t: &Tree| {
        let mut out = [(Pos::Root, Counts::default(), false); MAX_NODES];
        let mut n = 0;
        for &p in positions(t).as_slice().iter().skip(1) {
            let node = get(t, p);
            out[n] = (p, Counts::of(node), node.as_leaf().is_none());
            n += 1;
        }
        (out, n)
    };
    let (pa, na) = describe(a);
    let (pb, nb) = describe(b);
    let mut pairs = [(0u8, 0u8); MAX_NODES * MAX_NODES];
    let mut n = 0;
    for (i, &(p, cp, ctl_p)) in pa[..na].iter().enumerate() {
        for (j, &(q, cq, ctl_q)) in pb[..nb].iter().enumerate() {
            let placeable = (!ctl_p || q.takes_control()) && (!ctl_q || p.takes_control());
            if placeable
                && ca.swap(cp, cq).fits()
                && cb.swap(cq, cp).fits()
                && !get(a, p).same(get(b, q))
            {
                pairs[n] = (i as u8, j as u8);
                n += 1;
            }
        }
    }
    if n == 0 {
        return false;
    }
    let (i, j) = pairs[rng.random_range(0..n)];
    let (p, q) = (pa[i as usize].0, pb[j as usize].0);
    match (get_mut(a, p), get_mut(b, q)) {
        (Some(x), Some(y)) => {
            std::mem::swap(x, y);
            true
        }
        _ => false,
    }
}

/// Uniform mutation: a node drawn uniformly (the root included) is replaced by a fresh
/// random subtree for its place: a whole half-and-half tree at the root, a leaf or a
/// subtree (probability `shape.p_subtree`) at level 2, a leaf at level 3, always within the
/// leaf limits left by the rest of the tree.
pub fn uniform<R: Rng>(rng: &mut R, t: &mut Tree, shape: TreeShape) -> bool {
    let all = positions(t);
    let ps = all.as_slice();
    let p = ps[rng.random_range(0..ps.len())];
    let rest = Counts::of(&t.root).swap(Counts::of(get(t, p)), Counts::default());
    let mut room = rest.room();
    let fresh = match p {
        Pos::Root => gen::half_and_half(rng, shape).root,
        Pos::L2(_) => {
            let cap = room.total();
            gen::random_level2(rng, &mut room, cap, shape.p_subtree)
        }
        Pos::L3(..) => Node::leaf(gen::random_leaf(rng, &mut room)),
    };
    replace(t, p, fresh)
}

fn replace(t: &mut Tree, p: Pos, fresh: Node) -> bool {
    match get_mut(t, p) {
        Some(slot) => {
            let changed = !slot.same(&fresh);
            *slot = fresh;
            changed
        }
        None => false,
    }
}

/// Shrink mutation: replaces a control node by one of its children, drawn uniformly among
/// the replacements that stay valid: a level-2 control node by one of its leaves, or the
/// root by one of its level-2 control nodes (which becomes the root). A tree with no
/// control node below the root (height 1) instead loses one of the root's children, if
/// it has more than one. So shrink always makes the tree smaller unless it is a root over
/// a single leaf.
pub fn shrink<R: Rng>(rng: &mut R, t: &mut Tree) -> bool {
    let mut cands: Vec<(Pos, usize)> = Vec::new();
    for (i, c) in t.root.children().iter().enumerate() {
        if c.as_leaf().is_none() {
            cands.push((Pos::Root, i));
            for j in 0..c.children().len() {
                cands.push((Pos::L2(i), j));
            }
        }
    }
    if let Some(&(p, k)) = cands.get(rng.random_range(0..cands.len().max(1))) {
        let child = get(t, p).children()[k].clone();
        return replace(t, p, child);
    }
    let n = t.root.children().len();
    if n < 2 {
        return false;
    }
    let drop = rng.random_range(0..n);
    if let NodeKind::Control { children, .. } = &mut t.root.kind {
        children.remove(drop);
    }
    true
}

/// Node-replacement mutation: a node drawn uniformly, the root included, becomes another
/// node of the same place and arity: a control node another of the three other control
/// kinds, a leaf another module (uniform among the 13 others that fit the leaf limits).
/// Parameters the new module shares with the old one (same name and type, e.g. `beta`
/// from `black_floor` to `grey_floor`) are kept, the others drawn fresh.
pub fn node_replacement<R: Rng>(rng: &mut R, t: &mut Tree) -> bool {
    let all = positions(t);
    let ps = all.as_slice();
    let p = ps[rng.random_range(0..ps.len())];
    let rest = Counts::of(&t.root).swap(Counts::of(get(t, p)), Counts::default());
    let room = rest.room();
    let Some(node) = get_mut(t, p) else {
        return false;
    };
    match &mut node.kind {
        NodeKind::Control { kind, .. } => {
            let k = rng.random_range(0..ControlKind::ALL.len() - 1);
            let old = *kind;
            if let Some(other) = ControlKind::ALL.into_iter().filter(|&c| c != old).nth(k) {
                *kind = other;
            }
            true
        }
        NodeKind::Leaf(leaf) => {
            let current = leaf.module;
            let eligible = move || {
                ModuleId::ALL
                    .into_iter()
                    .filter(move |&m| m != current)
                    .filter(move |m| match m.kind() {
                        LeafKind::Action => room.actions > 0,
                        LeafKind::Condition => room.conditions > 0,
                    })
            };
            let n = eligible().count();
            if n == 0 {
                return false;
            }
            let Some(m) = eligible().nth(rng.random_range(0..n)) else {
                return false;
            };
            let old = leaf.clone();
            let mut args = gen::random_args(rng, m);
            for (i, p) in m.spec().params.iter().enumerate() {
                if let Some(j) = old.module.spec().param_index(p.name) {
                    if old.module.spec().params[j].ty == p.ty {
                        args[i] = old.args[j];
                    }
                }
            }
            if let Some((a, b)) = nmin_nmax(m) {
                if matches!((args[a], args[b]), (Value::Int(x), Value::Int(y)) if x > y) {
                    args.swap(a, b);
                }
            }
            *leaf = Leaf::new(m, args);
            true
        }
    }
}

/// Ephemeral mutation (DEAP's `mutEphemeral`, mode "one"): one parameter of one leaf,
/// drawn uniformly among all the tree's parameters, gets a new value from its domain,
/// different from the old one when the domain allows it; `nmin` stays at most `nmax`.
pub fn ephemeral<R: Rng>(rng: &mut R, t: &mut Tree) -> bool {
    let all = positions(t);
    let arity = |p: &Pos| get(t, *p).as_leaf().map_or(0, |l| l.args.len());
    let total: usize = all.as_slice().iter().map(arity).sum();
    if total == 0 {
        return false;
    }
    // The r-th parameter of the tree, counting leaves in pre-order.
    let mut r = rng.random_range(0..total);
    let mut chosen = None;
    for p in all.as_slice() {
        let a = arity(p);
        if r < a {
            chosen = Some((*p, r));
            break;
        }
        r -= a;
    }
    let Some((p, k)) = chosen else {
        return false;
    };
    let Some(Node {
        kind: NodeKind::Leaf(leaf),
        ..
    }) = get_mut(t, p)
    else {
        return false;
    };
    let spec = leaf.module.spec();
    let mut ty = spec.params[k].ty;
    // Narrow nmin's domain to ..=nmax and nmax's to nmin..=, so the pair stays ordered.
    if let Some((a, b)) = nmin_nmax(leaf.module) {
        if let (Value::Int(lo), Value::Int(hi), bt_grammar::ParamType::Int { min, max }) =
            (leaf.args[a], leaf.args[b], ty)
        {
            if k == a {
                ty = bt_grammar::ParamType::Int { min, max: hi };
            } else if k == b {
                ty = bt_grammar::ParamType::Int { min: lo, max };
            }
        }
    }
    let old = leaf.args[k];
    for _ in 0..16 {
        let v = random_value(rng, ty);
        if v != old {
            leaf.args[k] = v;
            return true;
        }
    }
    false
}

/// Which mutations apply to an offspring, drawn independently in DEAP's order uniform →
/// shrink → node replacement → ephemeral (reference/ge-gp-spec.md §2.5; the paper gives
/// the four probabilities, not how they combine).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MutationRates {
    pub uniform: f64,
    pub shrink: f64,
    pub node_replacement: f64,
    pub ephemeral: f64,
}

/// Applies the mutation chain; returns whether the tree changed.
pub fn mutate<R: Rng>(rng: &mut R, t: &mut Tree, rates: MutationRates, shape: TreeShape) -> bool {
    let mut changed = false;
    if rng.random_bool(rates.uniform.clamp(0.0, 1.0)) {
        changed |= uniform(rng, t, shape);
    }
    if rng.random_bool(rates.shrink.clamp(0.0, 1.0)) {
        changed |= shrink(rng, t);
    }
    if rng.random_bool(rates.node_replacement.clamp(0.0, 1.0)) {
        changed |= node_replacement(rng, t);
    }
    if rng.random_bool(rates.ephemeral.clamp(0.0, 1.0)) {
        changed |= ephemeral(rng, t);
    }
    changed
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gen::half_and_half;
    use crate::shape::validate;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    const SHAPE: TreeShape = TreeShape { p_subtree: 0.5 };

    /// Applies `op` `n` times to a drifting population and checks every result, with the
    /// shape validator always and with the real parser + checker on a sample.
    fn stays_valid(
        n: usize,
        mut op: impl FnMut(&mut ChaCha8Rng, &mut Tree, &mut Tree) -> bool,
    ) -> usize {
        let mut rng = ChaCha8Rng::seed_from_u64(99);
        let mut pop: Vec<Tree> = (0..50).map(|_| half_and_half(&mut rng, SHAPE)).collect();
        let mut changed = 0;
        for i in 0..n {
            let x = rng.random_range(0..pop.len());
            let mut y = rng.random_range(0..pop.len());
            if y == x {
                y = (y + 1) % pop.len();
            }
            let (mut a, mut b) = (pop[x].clone(), pop[y].clone());
            if op(&mut rng, &mut a, &mut b) {
                changed += 1;
            }
            for t in [&a, &b] {
                if let Err(e) = validate(t) {
                    panic!("{e}: {}", bt_grammar::print_one_line(t));
                }
                if i % 16 == 0 {
                    let text = bt_grammar::print(t);
                    let back = bt_grammar::parse_and_check(&text)
                        .unwrap_or_else(|p| panic!("{}: {text}", p[0].message));
                    assert!(back.same(t));
                }
            }
            pop[x] = a;
            pop[y] = b;
            // keep some fresh trees in the mix so that shrink does not run dry
            if i % 5 == 0 {
                pop[rng.random_range(0..50)] = half_and_half(&mut rng, SHAPE);
            }
        }
        changed
    }

    #[test]
    fn every_operator_keeps_100k_trees_valid() {
        let n = 100_000;
        let c = stays_valid(n, crossover);
        assert!(c > n * 9 / 10, "crossover changed {c}");
        let c = stays_valid(n, |r, a, _| uniform(r, a, SHAPE));
        assert!(c > n * 8 / 10, "uniform changed {c}");
        stays_valid(n, |r, a, _| shrink(r, a));
        let c = stays_valid(n, |r, a, _| node_replacement(r, a));
        assert_eq!(c, n, "node replacement always changes the node");
        let c = stays_valid(n, |r, a, _| ephemeral(r, a));
        assert!(c > n * 9 / 10, "ephemeral changed {c}");
    }

    #[test]
    fn shrink_always_makes_the_tree_smaller_when_it_can() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for _ in 0..20_000 {
            let mut t = half_and_half(&mut rng, SHAPE);
            let before = t.root.size();
            let changed = shrink(&mut rng, &mut t);
            if before > 2 {
                assert!(changed && t.root.size() < before);
            } else {
                assert!(!changed && t.root.size() == before);
            }
        }
    }

    #[test]
    fn crossover_swaps_subtrees_of_compatible_levels() {
        let a0 = bt_grammar::parse_and_check(
            "sequence { selector { black_floor(beta = 0.5) stop } exploration(tau = 5) }",
        )
        .unwrap();
        let b0 = bt_grammar::parse_and_check("selector* { stop }").unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut outcomes = std::collections::HashSet::new();
        for _ in 0..500 {
            let (mut a, mut b) = (a0.clone(), b0.clone());
            assert!(crossover(&mut rng, &mut a, &mut b));
            // sizes are conserved and the subtree that moved sits at a legal level
            assert_eq!(
                a.root.size() + b.root.size(),
                a0.root.size() + b0.root.size()
            );
            validate(&a).unwrap();
            validate(&b).unwrap();
            outcomes.insert(bt_grammar::print_one_line(&b));
        }
        // b's `stop` can trade with: the selector (level 2 into level 2), black_floor,
        // exploration; the `stop` under the selector is identical and skipped.
        assert_eq!(outcomes.len(), 3, "{outcomes:?}");
    }

    #[test]
    fn node_replacement_reaches_the_root_and_keeps_shared_parameters() {
        let t0 = bt_grammar::parse_and_check("sequence { black_floor(beta = 0.25) }").unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let mut root_changed = 0;
        for _ in 0..2_000 {
            let mut t = t0.clone();
            assert!(node_replacement(&mut rng, &mut t));
            match &t.root.kind {
                NodeKind::Control { kind, children } if *kind != ControlKind::Sequence => {
                    root_changed += 1;
                    assert!(children[0].same(&t0.root.children()[0]));
                }
                _ => {
                    let l = t.root.children()[0].as_leaf().unwrap();
                    assert_ne!(l.module, ModuleId::BlackFloor);
                    if matches!(l.module, ModuleId::GreyFloor | ModuleId::WhiteFloor) {
                        assert_eq!(l.arg("beta"), Some(Value::Real(0.25)));
                    }
                }
            }
        }
        // two positions, so about half the time the root
        assert!((800..1200).contains(&root_changed), "{root_changed}");
    }

    #[test]
    fn mutation_probabilities_are_honoured() {
        // Count which operators fire through their effect on a tree where each one is
        // visible: probabilities within 3 standard deviations over 20 000 draws.
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let rates = MutationRates {
            uniform: 0.0,
            shrink: 0.1,
            node_replacement: 0.0,
            ephemeral: 0.5,
        };
        let t0 = bt_grammar::parse_and_check(
            "sequence { selector { black_floor(beta = 0.5) stop } exploration(tau = 5) }",
        )
        .unwrap();
        let (mut shrunk, mut param) = (0, 0);
        let n = 20_000;
        for _ in 0..n {
            let mut t = t0.clone();
            mutate(&mut rng, &mut t, rates, SHAPE);
            if t.root.size() < t0.root.size() {
                shrunk += 1;
            }
            let vals: Vec<_> = t.leaves().iter().flat_map(|l| l.args.clone()).collect();
            let vals0: Vec<_> = t0.leaves().iter().flat_map(|l| l.args.clone()).collect();
            if t.root.size() == t0.root.size() && vals != vals0 {
                param += 1;
            }
        }
        let sd = |p: f64| (n as f64 * p * (1.0 - p)).sqrt();
        assert!((shrunk as f64 - 2000.0).abs() < 3.0 * sd(0.1), "{shrunk}");
        // ephemeral fires with 0.5 and is visible when shrink did not fire
        let expect = n as f64 * 0.5 * 0.9;
        assert!((param as f64 - expect).abs() < 3.0 * sd(0.45), "{param}");
    }
}
