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
use crate::genome::{Gene, Genome, Op};
use crate::shape::{Counts, MAX_NODES};
use bt_grammar::check::{MAX_ACTIONS, MAX_CONDITIONS};
use bt_grammar::{ControlKind, LeafKind, ModuleId, Value};
use rand::Rng;

/// One-point (subtree) crossover: swaps a non-root subtree of `a` with one of `b`, drawn
/// uniformly among the pairs that keep both trees valid: a control node moves only into a
/// level-2 place, a leaf anywhere, and both trees keep at most 4 actions and 4 conditions.
/// Pairs of identical subtrees are skipped, since swapping them changes nothing. The root
/// is not a crossover point: swapping roots swaps whole trees.
pub fn crossover<R: Rng>(rng: &mut R, a: &mut Genome, b: &mut Genome) -> bool {
    let (pa, pb) = (Points::of(a), Points::of(b));
    let mb = Masks::of(&pb, b.len());
    let mut pairs = [(0u8, 0u8); MAX_NODES * MAX_NODES];
    let mut n = 0;
    let at = |x: u8| (x as usize).min(MAX_NODES);
    for i in 1..a.len() {
        // The nodes of b that can trade places with node i of a, as a bit set: each tree
        // keeps at most 4 actions and 4 conditions after the swap (what comes in fits the
        // room the tree has once what goes out is gone), and a control node moves only
        // into a level-2 place.
        let mut ok = mb.actions_at_most[at(pa.action_room[i])]
            & mb.conditions_at_most[at(pa.condition_room[i])]
            & mb.action_room_at_least[at(pa.actions[i])]
            & mb.condition_room_at_least[at(pa.conditions[i])];
        if pa.control[i] {
            ok &= mb.level2;
        }
        if !pa.level2[i] {
            ok &= mb.leaf;
        }
        while ok != 0 {
            let j = ok.trailing_zeros() as usize;
            ok &= ok - 1;
            if pa.len[i] != pb.len[j]
                || a.genes()[i].op != b.genes()[j].op
                || pa.slice(a, i) != pb.slice(b, j)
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
    let (i, j) = (i as usize, j as usize);
    let mut from_a = [Gene::control(ControlKind::Sequence, 0); MAX_NODES];
    let sa = pa.slice(a, i);
    from_a[..sa.len()].copy_from_slice(sa);
    let from_a = &from_a[..sa.len()];
    // Both results have at most 4 + 4 leaves under a valid layout: they fit.
    a.replace_subtree(i, pb.slice(b, j)) && b.replace_subtree(j, from_a)
}

/// What crossover needs of each node of a genome, by index.
struct Points {
    len: [u8; MAX_NODES],
    /// Action and condition leaves of the subtree.
    actions: [u8; MAX_NODES],
    conditions: [u8; MAX_NODES],
    /// Leaves of each kind the tree could take in place of the subtree.
    action_room: [u8; MAX_NODES],
    condition_room: [u8; MAX_NODES],
    control: [bool; MAX_NODES],
    /// Whether the node's place takes a control node (level 2).
    level2: [bool; MAX_NODES],
}

/// Bit sets over the non-root nodes of a genome, for crossover's pair test.
struct Masks {
    /// `[v]`: the nodes whose subtree has at most `v` actions (conditions).
    actions_at_most: [u16; MAX_NODES + 1],
    conditions_at_most: [u16; MAX_NODES + 1],
    /// `[v]`: the nodes whose place leaves room for at least `v` actions (conditions).
    action_room_at_least: [u16; MAX_NODES + 1],
    condition_room_at_least: [u16; MAX_NODES + 1],
    /// Level-2 nodes, and leaves.
    level2: u16,
    leaf: u16,
}

impl Masks {
    fn of(p: &Points, len: usize) -> Masks {
        let at = |x: u8| (x as usize).min(MAX_NODES);
        let mut m = Masks {
            actions_at_most: [0; MAX_NODES + 1],
            conditions_at_most: [0; MAX_NODES + 1],
            action_room_at_least: [0; MAX_NODES + 1],
            condition_room_at_least: [0; MAX_NODES + 1],
            level2: 0,
            leaf: 0,
        };
        for j in 1..len.min(MAX_NODES) {
            let bit = 1u16 << j;
            m.actions_at_most[at(p.actions[j])] |= bit;
            m.conditions_at_most[at(p.conditions[j])] |= bit;
            m.action_room_at_least[at(p.action_room[j])] |= bit;
            m.condition_room_at_least[at(p.condition_room[j])] |= bit;
            if p.level2[j] {
                m.level2 |= bit;
            }
            if !p.control[j] {
                m.leaf |= bit;
            }
        }
        // From "exactly v" to "at most v" and "at least v".
        for v in 1..=MAX_NODES {
            m.actions_at_most[v] |= m.actions_at_most[v - 1];
            m.conditions_at_most[v] |= m.conditions_at_most[v - 1];
        }
        for v in (0..MAX_NODES).rev() {
            m.action_room_at_least[v] |= m.action_room_at_least[v + 1];
            m.condition_room_at_least[v] |= m.condition_room_at_least[v + 1];
        }
        m
    }
}

impl Points {
    /// One pass from the last gene back: a node's children are complete subtrees by then.
    fn of(t: &Genome) -> Points {
        let mut p = Points {
            len: [0; MAX_NODES],
            actions: [0; MAX_NODES],
            conditions: [0; MAX_NODES],
            action_room: [0; MAX_NODES],
            condition_room: [0; MAX_NODES],
            control: [false; MAX_NODES],
            level2: [false; MAX_NODES],
        };
        // Roots of the complete subtrees after the current gene, first child on top.
        let mut stack = [0u8; MAX_NODES];
        let mut top = 0;
        for (i, g) in t.genes().iter().enumerate().rev() {
            let (mut len, mut act, mut cond) = (1u8, 0u8, 0u8);
            match g.op {
                Op::Leaf(m) => match m.kind() {
                    LeafKind::Action => act = 1,
                    LeafKind::Condition => cond = 1,
                },
                Op::Control(_) => {
                    for _ in 0..g.arity {
                        if top == 0 {
                            break;
                        }
                        top -= 1;
                        let k = stack[top] as usize;
                        len += p.len[k];
                        act += p.actions[k];
                        cond += p.conditions[k];
                    }
                }
            }
            p.len[i] = len;
            p.actions[i] = act;
            p.conditions[i] = cond;
            p.control[i] = g.is_control();
            stack[top] = i as u8;
            top += 1;
        }
        // The root's children, each after the previous one's subtree.
        let mut k = 1;
        for _ in 0..t.genes().first().map_or(0, |r| r.arity) {
            match p.level2.get_mut(k) {
                Some(l2) if k < t.len() => *l2 = true,
                _ => break,
            }
            k += p.len[k] as usize;
        }
        let (ta, tc) = (p.actions[0] as usize, p.conditions[0] as usize);
        for i in 0..t.len() {
            p.action_room[i] = (MAX_ACTIONS + p.actions[i] as usize).saturating_sub(ta) as u8;
            p.condition_room[i] =
                (MAX_CONDITIONS + p.conditions[i] as usize).saturating_sub(tc) as u8;
        }
        p
    }
    fn slice<'a>(&self, t: &'a Genome, i: usize) -> &'a [Gene] {
        let n = self.len[i] as usize;
        t.genes().get(i..i + n).unwrap_or(&[])
    }
}

/// Uniform mutation: a node drawn uniformly (the root included) is replaced by a fresh
/// random subtree for its place: a whole half-and-half tree at the root, a leaf or a
/// subtree (probability `shape.p_subtree`) at level 2, a leaf at level 3, always within the
/// leaf limits left by the rest of the tree.
pub fn uniform<R: Rng>(rng: &mut R, t: &mut Genome, shape: TreeShape) -> bool {
    if t.is_empty() {
        return false;
    }
    let p = rng.random_range(0..t.len());
    let rest = Genome::counts(t.genes()).swap(Genome::counts(t.subtree(p)), Counts::default());
    let mut room = rest.room();
    let fresh = match t.levels()[p] {
        1 => gen::half_and_half(rng, shape),
        2 => {
            let cap = room.total();
            gen::random_level2(rng, &mut room, cap, shape.p_subtree)
        }
        _ => Genome::of(gen::random_leaf(rng, &mut room)),
    };
    replace(t, p, &fresh)
}

/// Replaces the subtree at `p` by `fresh`; whether that changed the tree.
fn replace(t: &mut Genome, p: usize, fresh: &Genome) -> bool {
    let changed = t.subtree(p) != fresh.genes();
    t.replace_subtree(p, fresh.genes()) && changed
}

/// Shrink mutation: replaces a control node by one of its children, drawn uniformly among
/// the replacements that stay valid: a level-2 control node by one of its leaves, or the
/// root by one of its level-2 control nodes (which becomes the root). A tree with no
/// control node below the root (height 1) instead loses one of the root's children, if
/// it has more than one. So shrink always makes the tree smaller unless it is a root over
/// a single leaf.
pub fn shrink<R: Rng>(rng: &mut R, t: &mut Genome) -> bool {
    // (node to replace, its child that replaces it), in the order of the Tree version.
    let mut cands = [(0u8, 0u8); MAX_NODES];
    let mut n = 0;
    for c in t.children(0) {
        if t.genes()[c].is_control() {
            cands[n] = (0, c as u8);
            n += 1;
            for g in t.children(c) {
                cands[n] = (c as u8, g as u8);
                n += 1;
            }
        }
    }
    // Drawn even when there is no candidate, as the Tree version did.
    let k = rng.random_range(0..n.max(1));
    if k < n {
        let (p, c) = (cands[k].0 as usize, cands[k].1 as usize);
        let mut child = [Gene::control(ControlKind::Sequence, 0); MAX_NODES];
        let sc = t.subtree(c);
        child[..sc.len()].copy_from_slice(sc);
        let child = &child[..sc.len()];
        let changed = t.subtree(p) != child;
        return t.replace_subtree(p, child) && changed;
    }
    let n = t.genes().first().map_or(0, |g| g.arity as usize);
    if n < 2 {
        return false;
    }
    let drop = rng.random_range(0..n);
    t.remove_root_child(drop)
}

/// Node-replacement mutation: a node drawn uniformly, the root included, becomes another
/// node of the same place and arity: a control node another of the three other control
/// kinds, a leaf another module (uniform among the 13 others that fit the leaf limits).
/// Parameters the new module shares with the old one (same name and type, e.g. `beta`
/// from `black_floor` to `grey_floor`) are kept, the others drawn fresh.
pub fn node_replacement<R: Rng>(rng: &mut R, t: &mut Genome) -> bool {
    if t.is_empty() {
        return false;
    }
    let p = rng.random_range(0..t.len());
    let rest = Genome::counts(t.genes()).swap(Genome::counts(t.subtree(p)), Counts::default());
    let room = rest.room();
    let Some(node) = t.gene_mut(p) else {
        return false;
    };
    match node.op {
        Op::Control(old) => {
            let k = rng.random_range(0..ControlKind::ALL.len() - 1);
            if let Some(other) = ControlKind::ALL.into_iter().filter(|&c| c != old).nth(k) {
                node.op = Op::Control(other);
            }
            true
        }
        Op::Leaf(current) => {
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
            let old = *node;
            let mut args = gen::random_args(rng, m);
            let old_spec = current.spec();
            for (i, p) in m.spec().params.iter().enumerate() {
                if let Some(j) = old_spec.param_index(p.name) {
                    if old_spec.params[j].ty == p.ty && j < old.nargs() {
                        args[i] = old.param(j);
                    }
                }
            }
            if let Some((a, b)) = nmin_nmax(m) {
                if matches!((args[a], args[b]), (Value::Int(x), Value::Int(y)) if x > y) {
                    args.swap(a, b);
                }
            }
            *node = Gene::leaf(m, args);
            true
        }
    }
}

/// Ephemeral mutation (DEAP's `mutEphemeral`, mode "one"): one parameter of one leaf,
/// drawn uniformly among all the tree's parameters, gets a new value from its domain,
/// different from the old one when the domain allows it; `nmin` stays at most `nmax`.
pub fn ephemeral<R: Rng>(rng: &mut R, t: &mut Genome) -> bool {
    let total: usize = t.genes().iter().map(|g| g.nargs()).sum();
    if total == 0 {
        return false;
    }
    // The r-th parameter of the tree, counting leaves in pre-order.
    let mut r = rng.random_range(0..total);
    let mut chosen = None;
    for (i, g) in t.genes().iter().enumerate() {
        let a = g.nargs();
        if r < a {
            chosen = Some((i, r));
            break;
        }
        r -= a;
    }
    let Some((p, k)) = chosen else {
        return false;
    };
    let Some(leaf) = t.gene_mut(p) else {
        return false;
    };
    let Some(module) = leaf.module() else {
        return false;
    };
    let spec = module.spec();
    let Some(param) = spec.params.get(k) else {
        return false;
    };
    let mut ty = param.ty;
    // Narrow nmin's domain to ..=nmax and nmax's to nmin..=, so the pair stays ordered.
    if let Some((a, b)) = nmin_nmax(module) {
        if let (Value::Int(lo), Value::Int(hi), bt_grammar::ParamType::Int { min, max }) =
            (leaf.param(a), leaf.param(b), ty)
        {
            if k == a {
                ty = bt_grammar::ParamType::Int { min, max: hi };
            } else if k == b {
                ty = bt_grammar::ParamType::Int { min: lo, max };
            }
        }
    }
    let old = leaf.param(k);
    for _ in 0..16 {
        let v = random_value(rng, ty);
        if v != old {
            return leaf.set_param(k, v);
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
pub fn mutate<R: Rng>(rng: &mut R, t: &mut Genome, rates: MutationRates, shape: TreeShape) -> bool {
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
    use bt_grammar::{NodeKind, Tree};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    const SHAPE: TreeShape = TreeShape { p_subtree: 0.5 };

    fn genome(src: &str) -> Genome {
        Genome::from_tree(&bt_grammar::parse_and_check(src).unwrap()).unwrap()
    }

    /// Applies `op` `n` times to a drifting population and checks every result: its
    /// layout and every Cedrata constraint always, and on a sample that the real parser +
    /// checker accept its printed text and give back the same tree, whose one-line text is
    /// the genome's.
    fn stays_valid(
        n: usize,
        mut op: impl FnMut(&mut ChaCha8Rng, &mut Genome, &mut Genome) -> bool,
    ) -> usize {
        let mut rng = ChaCha8Rng::seed_from_u64(99);
        let mut pop: Vec<Genome> = (0..50).map(|_| half_and_half(&mut rng, SHAPE)).collect();
        let mut changed = 0;
        for i in 0..n {
            let x = rng.random_range(0..pop.len());
            let mut y = rng.random_range(0..pop.len());
            if y == x {
                y = (y + 1) % pop.len();
            }
            let (mut a, mut b) = (pop[x], pop[y]);
            if op(&mut rng, &mut a, &mut b) {
                changed += 1;
            }
            for g in [&a, &b] {
                if let Err(e) = g.validate() {
                    panic!("{e}: {}", g.one_line());
                }
                if i % 16 == 0 {
                    let t = g.to_tree();
                    let text = bt_grammar::print(&t);
                    let back = bt_grammar::parse_and_check(&text)
                        .unwrap_or_else(|p| panic!("{}: {text}", p[0].message));
                    assert!(back.same(&t));
                    assert_eq!(g.one_line(), bt_grammar::print_one_line(&back));
                    let mut plain = String::new();
                    g.write_one_line_plain(&mut plain);
                    assert_eq!(plain, g.one_line());
                    assert_eq!(Genome::from_tree(&back).unwrap(), *g);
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
    fn an_empty_genome_is_left_alone() {
        let mut rng = ChaCha8Rng::seed_from_u64(6);
        let (mut a, mut b) = (Genome::EMPTY, Genome::EMPTY);
        assert!(!crossover(&mut rng, &mut a, &mut b));
        assert!(!uniform(&mut rng, &mut a, SHAPE));
        assert!(!shrink(&mut rng, &mut a));
        assert!(!node_replacement(&mut rng, &mut a));
        assert!(!ephemeral(&mut rng, &mut a));
        assert!(a.is_empty());
    }

    #[test]
    fn shrink_always_makes_the_tree_smaller_when_it_can() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for _ in 0..20_000 {
            let mut t = half_and_half(&mut rng, SHAPE);
            let before = t.len();
            let changed = shrink(&mut rng, &mut t);
            if before > 2 {
                assert!(changed && t.len() < before);
            } else {
                assert!(!changed && t.len() == before);
            }
        }
    }

    #[test]
    fn crossover_swaps_subtrees_of_compatible_levels() {
        let a0 =
            genome("sequence { selector { black_floor(beta = 0.5) stop } exploration(tau = 5) }");
        let b0 = genome("selector* { stop }");
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut outcomes = std::collections::HashSet::new();
        for _ in 0..500 {
            let (mut a, mut b) = (a0, b0);
            assert!(crossover(&mut rng, &mut a, &mut b));
            // sizes are conserved and the subtree that moved sits at a legal level
            assert_eq!(a.len() + b.len(), a0.len() + b0.len());
            a.validate().unwrap();
            b.validate().unwrap();
            outcomes.insert(b.one_line());
        }
        // b's `stop` can trade with: the selector (level 2 into level 2), black_floor,
        // exploration; the `stop` under the selector is identical and skipped.
        assert_eq!(outcomes.len(), 3, "{outcomes:?}");
    }

    #[test]
    fn node_replacement_reaches_the_root_and_keeps_shared_parameters() {
        let t0 = genome("sequence { black_floor(beta = 0.25) }");
        let leaf0 = t0.genes()[1];
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let mut root_changed = 0;
        for _ in 0..2_000 {
            let mut t = t0;
            assert!(node_replacement(&mut rng, &mut t));
            let tree: Tree = t.to_tree();
            match &tree.root.kind {
                NodeKind::Control { kind, .. } if *kind != ControlKind::Sequence => {
                    root_changed += 1;
                    assert_eq!(t.genes()[1], leaf0);
                }
                _ => {
                    let l = tree.root.children()[0].as_leaf().unwrap();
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
        let t0 =
            genome("sequence { selector { black_floor(beta = 0.5) stop } exploration(tau = 5) }");
        let (mut shrunk, mut param) = (0, 0);
        let n = 20_000;
        let vals =
            |t: &Genome| -> Vec<Value> { t.genes().iter().flat_map(|g| g.params()).collect() };
        for _ in 0..n {
            let mut t = t0;
            mutate(&mut rng, &mut t, rates, SHAPE);
            if t.len() < t0.len() {
                shrunk += 1;
            }
            if t.len() == t0.len() && vals(&t) != vals(&t0) {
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
