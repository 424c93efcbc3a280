//! `btc prune`: the tree with its never-ticked nodes removed.
//!
//! Architecture invariant: prune only removes never-ticked nodes, and only replaces a node
//! by one that behaves identically; so the pruned tree gives the same run as the original
//! for the same seed, bit for bit — not just in distribution. A never-ticked module draws no
//! random number, changes no state and sets no actuator, so removing it shifts no draw.
//!
//! Two rewrites, repeated until nothing changes (so `prune(prune(t)) == prune(t)`):
//!
//! 1. **Dead children.** A child the analysis calls unreachable is dropped with its subtree.
//!    Unreachable children are always a suffix of their parent's children (reachability
//!    only fails through the previous sibling), so the indices of the remaining children,
//!    which starred nodes remember, do not change. The parent keeps its behaviour: it never
//!    got past the last remaining child before, and that child never produces the outcome
//!    that would move on, so "all children moved on" was impossible and still is.
//! 2. **Single-child control nodes.** `c { X }` is replaced by `X` when they are the same
//!    node to their parent: `sequence`, `selector` and `sequence*` with one child tick it and
//!    return what it returns (a starred node with one child only ever remembers index 0, i.e.
//!    nothing). `selector*` does too in the paper profile, but in the `automode` profile it
//!    turns its only child's failure into success (quirk 1), so it is unwrapped there only
//!    when `X` can never fail. The replacement sits at the same index, so no memory index
//!    above it moves. The root stays a control node: a root `c { leaf }` is kept.
//!
//! Nothing else is simplified. In particular nested nodes are never flattened into their
//! parent (`sequence* { sequence { a b } c }` is not `sequence* { a b c }`: the first
//! resumes at the inner sequence, i.e. at `a`, the second at `b`).

use crate::analysis::Analysis;
use bt_grammar::catalogue::ReturnSet;
use bt_grammar::tree::{ControlKind, Node, NodeKind, Tree};
use bt_runtime::Profile;
use std::fmt;

/// What pruning did.
#[derive(Clone, Debug)]
pub struct Pruned {
    /// The pruned tree (spans of kept nodes are those of the original, so that
    /// `bt_grammar::printer::print_derived_with_comments` can put the original's comments
    /// back).
    pub tree: Tree,
    /// Nodes removed because they are never ticked (each subtree counted in full).
    pub removed: usize,
    /// Single-child control nodes replaced by their child.
    pub unwrapped: usize,
}

/// Why a tree cannot be pruned to a valid tree.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PruneError {
    /// Nothing would remain. The root and its first child are always ticked, so this does
    /// not happen for checked trees; it is reported rather than assumed.
    NothingLeft,
}

impl fmt::Display for PruneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PruneError::NothingLeft => f.write_str(
                "nothing would remain after pruning: no module of this tree can ever be ticked",
            ),
        }
    }
}

impl std::error::Error for PruneError {}

/// Prunes a checked tree under a profile (the profile matters: the automode `selector*`
/// reaches different children).
pub fn prune(tree: &Tree, profile: &Profile) -> Result<Pruned, PruneError> {
    let mut cur = tree.clone();
    let mut removed = 0;
    let mut unwrapped = 0;
    // Each round removes at least one node or stops; a tree has at most a few dozen nodes,
    // the bound is a guard, not a limit that is reached.
    for _ in 0..=tree.root.size() {
        let analysis = Analysis::new(&cur, profile);
        let mut st = Stats::default();
        let mut next_id = 0;
        let root = rewrite(&cur.root, &analysis, &mut next_id, profile, true, &mut st);
        let Some(root) = root else {
            return Err(PruneError::NothingLeft);
        };
        if root.children().is_empty() {
            return Err(PruneError::NothingLeft);
        }
        removed += st.removed;
        unwrapped += st.unwrapped;
        let changed = st.removed + st.unwrapped > 0;
        cur = Tree::new(root);
        if !changed {
            break;
        }
    }
    Ok(Pruned {
        tree: cur,
        removed,
        unwrapped,
    })
}

/// Whether pruning would change the tree.
pub fn is_pruned(tree: &Tree, profile: &Profile) -> bool {
    prune(tree, profile).is_ok_and(|p| p.removed + p.unwrapped == 0)
}

#[derive(Default)]
struct Stats {
    removed: usize,
    unwrapped: usize,
}

/// Rewrites node `n` (pre-order id `*next_id`), advancing `*next_id` past its subtree.
fn rewrite(
    n: &Node,
    a: &Analysis,
    next_id: &mut usize,
    profile: &Profile,
    is_root: bool,
    st: &mut Stats,
) -> Option<Node> {
    *next_id += 1;
    let NodeKind::Control { kind, children } = &n.kind else {
        return Some(n.clone());
    };
    let mut kept = Vec::with_capacity(children.len());
    for c in children {
        let cid = *next_id;
        if a.node(cid).reachable {
            if let Some(c2) = rewrite(c, a, next_id, profile, false, st) {
                kept.push(c2);
            }
        } else {
            st.removed += c.size();
            *next_id += c.size();
        }
    }
    if kept.len() == 1 {
        let only = &kept[0];
        let keep_root_control = is_root && only.as_leaf().is_some();
        if !keep_root_control && unwrap_is_identity(*kind, only, profile) {
            st.unwrapped += 1;
            return kept.pop();
        }
    }
    if kept.is_empty() {
        // Only a node that had no children (a tree built without the checker): keep it,
        // it returns its end-of-body status like any other.
        return Some(n.clone());
    }
    Some(Node {
        kind: NodeKind::Control {
            kind: *kind,
            children: kept,
        },
        span: n.span,
    })
}

/// Whether `kind { only }` behaves exactly as `only` (see the module doc, rule 2).
fn unwrap_is_identity(kind: ControlKind, only: &Node, profile: &Profile) -> bool {
    match kind {
        ControlKind::Sequence | ControlKind::Selector | ControlKind::SequenceStar => true,
        ControlKind::SelectorStar => {
            if !profile.selector_star_all_fail_succeeds {
                return true;
            }
            // The child's own return set, computed on it alone.
            let t = Tree::new(Node::control(ControlKind::Sequence, vec![only.clone()]));
            let r = Analysis::new(&t, profile).node(1).returns;
            !r.contains(ReturnSet::F)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bt_grammar::{parse_and_check, print_one_line};

    fn pruned(src: &str, p: Profile) -> String {
        let t = parse_and_check(src).unwrap();
        let out = prune(&t, &p).unwrap();
        let again = prune(&out.tree, &p).unwrap();
        assert!(again.tree.same(&out.tree), "not a fixpoint: {src}");
        assert_eq!(again.removed + again.unwrapped, 0);
        print_one_line(&out.tree)
    }

    #[test]
    fn removes_dead_suffixes() {
        assert_eq!(
            pruned(
                "sequence { black_floor(beta = 0.5) exploration(tau = 5) stop }",
                Profile::paper()
            ),
            "sequence { black_floor(beta = 0.5) exploration(tau = 5) }"
        );
    }

    #[test]
    fn unwraps_single_children_that_behave_the_same() {
        // The root keeps a control node; the level-2 sequence becomes its child.
        assert_eq!(
            pruned(
                "selector { sequence { exploration(tau = 5) stop } emit_signal(s = 1) }",
                Profile::paper()
            ),
            "selector { exploration(tau = 5) }"
        );
        // A single-child root over a control node is replaced by it.
        assert_eq!(
            pruned(
                "sequence { selector { black_floor(beta = 0.5) stop } }",
                Profile::paper()
            ),
            "selector { black_floor(beta = 0.5) stop }"
        );
        assert_eq!(
            pruned(
                "sequence* { selector { stop black_floor(beta = 0.5) } }",
                Profile::paper()
            ),
            "sequence* { stop }"
        );
        // automode selector* with a child that can fail is kept.
        assert_eq!(
            pruned(
                "sequence { selector* { black_floor(beta = 0.5) } stop }",
                Profile::automode()
            ),
            "sequence { selector* { black_floor(beta = 0.5) } stop }"
        );
        assert_eq!(
            pruned(
                "sequence { selector* { black_floor(beta = 0.5) } stop }",
                Profile::paper()
            ),
            "sequence { black_floor(beta = 0.5) stop }"
        );
        // automode selector* whose child cannot fail is the child.
        assert_eq!(
            pruned(
                "sequence { selector* { emit_signal(s = 1) } stop }",
                Profile::automode()
            ),
            "sequence { emit_signal(s = 1) stop }"
        );
    }

    #[test]
    fn never_flattens() {
        let src = "sequence* { sequence { black_floor(beta = 0.5) grouping(nmin = 1, nmax = 2, alpha = 1.0) } stop }";
        assert_eq!(pruned(src, Profile::paper()), src);
    }

    #[test]
    fn counts_what_it_did() {
        let t = parse_and_check(
            "sequence { exploration(tau = 5) selector { stop black_floor(beta = 0.5) } }",
        )
        .unwrap();
        let p = prune(&t, &Profile::paper()).unwrap();
        assert_eq!(p.removed, 3);
        assert_eq!(p.unwrapped, 0);
        assert_eq!(print_one_line(&p.tree), "sequence { exploration(tau = 5) }");
    }
}
