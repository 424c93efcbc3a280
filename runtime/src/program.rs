//! A checked tree prepared for execution: flat, typed, shared read-only by every robot.
//!
//! [`Program::new`] walks the tree once in pre-order and gives
//! - every node an index (the root is 0) and an [`Op`];
//! - every leaf an index (the k-th leaf in pre-order, the order of [`bt_grammar::Tree::leaves`])
//!   and its typed [`Module`] parameters, already truncated when the profile asks for it;
//! - every starred control node (`sequence*`, `selector*`) a memory slot (the k-th starred
//!   node in pre-order), the index into the robot's `u32` memory array.
//!
//! Per-robot mutable state (module state, memory slots, the view, the RNG) lives in
//! [`crate::Robot`]; a `Program` never changes after it is built, so one program serves a
//! whole swarm and any number of threads.

use crate::profile::Profile;
use crate::view::SIGNAL_ANY;
use bt_grammar::{ControlKind, Leaf, ModuleId, Node, NodeKind, Signal, Tree, Value};

/// One node of the flattened tree.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Op {
    /// A control node; its children are `Program::children(node)`.
    Control {
        kind: ControlKind,
        /// Where its children start in the program's child table.
        first_child: u32,
        child_count: u32,
        /// The memory slot of a starred node, `None` for `sequence`/`selector`.
        memory_slot: Option<u32>,
    },
    /// An action leaf; `leaf` indexes [`Program::leaves`] and the robot's module state.
    Action { leaf: u32 },
    /// A condition leaf; `leaf` indexes [`Program::leaves`].
    Condition { leaf: u32 },
}

/// A module with its typed parameters, as the runtime executes it.
///
/// Signals are `u8`: 1..=6, or [`SIGNAL_ANY`] (7) for `any`, as in AutoMoDe.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Module {
    Exploration { tau: u32 },
    Stop,
    Grouping { nmin: u32, nmax: u32, alpha: f64 },
    Isolation { nmin: u32, nmax: u32, alpha: f64 },
    Meeting { signal: u8, dmin: f64, alpha: f64 },
    Acknowledgement { signal: u8, tmax: u32 },
    EmitSignal { signal: u8 },
    BlackFloor { beta: f64 },
    GreyFloor { beta: f64 },
    WhiteFloor { beta: f64 },
    NeighborhoodCount { eta: f64, xi: u32 },
    InvertedNeighborhoodCount { eta: f64, xi: u32 },
    FixedProbability { beta: f64 },
    ReceivingSignal { signal: u8 },
}

impl Module {
    /// Types the parameters of a checked leaf. Values of the wrong type or out of range
    /// (possible only for trees built by a program without the checker) fall back to the
    /// catalogue default or are clamped into range, so this never panics.
    pub fn from_leaf(leaf: &Leaf, profile: &Profile) -> Module {
        let real = |name: &str| -> f64 {
            let v = match arg(leaf, name) {
                Value::Int(i) => i as f64,
                Value::Real(r) if r.is_finite() => r,
                _ => default(leaf.module, name).as_f64(),
            };
            if profile.integer_truncation {
                v.trunc()
            } else {
                v
            }
        };
        let prob = |name: &str| -> f64 {
            match arg(leaf, name) {
                Value::Real(r) if r.is_finite() => r.clamp(0.0, 1.0),
                Value::Int(i) => (i as f64).clamp(0.0, 1.0),
                _ => default(leaf.module, name).as_f64(),
            }
        };
        let eta = || -> f64 {
            match arg(leaf, "eta") {
                Value::Real(r) if r.is_finite() => r.max(0.0),
                Value::Int(i) => (i as f64).max(0.0),
                _ => default(leaf.module, "eta").as_f64(),
            }
        };
        let int = |name: &str| -> u32 {
            match arg(leaf, name) {
                Value::Int(i) => i.clamp(0, u32::MAX as i64) as u32,
                Value::Real(r) if r.is_finite() => r.trunc().clamp(0.0, u32::MAX as f64) as u32,
                _ => default(leaf.module, name).as_f64() as u32,
            }
        };
        let signal = || -> u8 {
            match arg(leaf, "s") {
                Value::Signal(Signal::Any) => SIGNAL_ANY,
                Value::Signal(Signal::One(s)) if (1..=6).contains(&s) => s,
                _ => match default(leaf.module, "s") {
                    Value::Signal(Signal::One(s)) => s,
                    _ => SIGNAL_ANY,
                },
            }
        };
        match leaf.module {
            ModuleId::Exploration => Module::Exploration {
                tau: int("tau").max(1),
            },
            ModuleId::Stop => Module::Stop,
            ModuleId::Grouping => {
                let (nmin, nmax) = ordered(int("nmin"), int("nmax"));
                Module::Grouping {
                    nmin,
                    nmax,
                    alpha: real("alpha"),
                }
            }
            ModuleId::Isolation => {
                let (nmin, nmax) = ordered(int("nmin"), int("nmax"));
                Module::Isolation {
                    nmin,
                    nmax,
                    alpha: real("alpha"),
                }
            }
            ModuleId::Meeting => Module::Meeting {
                signal: signal(),
                dmin: real("dmin"),
                alpha: real("alpha"),
            },
            ModuleId::Acknowledgement => {
                // The original stores tmax in a UInt8.
                let tmax = int("tmax");
                Module::Acknowledgement {
                    signal: signal().min(6),
                    tmax: if profile.integer_truncation {
                        tmax.min(u8::MAX as u32)
                    } else {
                        tmax
                    },
                }
            }
            ModuleId::EmitSignal => Module::EmitSignal {
                signal: signal().min(6),
            },
            ModuleId::BlackFloor => Module::BlackFloor { beta: prob("beta") },
            ModuleId::GreyFloor => Module::GreyFloor { beta: prob("beta") },
            ModuleId::WhiteFloor => Module::WhiteFloor { beta: prob("beta") },
            ModuleId::NeighborhoodCount => Module::NeighborhoodCount {
                eta: eta(),
                xi: int("xi"),
            },
            ModuleId::InvertedNeighborhoodCount => Module::InvertedNeighborhoodCount {
                eta: eta(),
                xi: int("xi"),
            },
            ModuleId::FixedProbability => Module::FixedProbability { beta: prob("beta") },
            ModuleId::ReceivingSignal => Module::ReceivingSignal { signal: signal() },
        }
    }

    /// Whether the module is an action (else a condition).
    pub fn is_action(&self) -> bool {
        matches!(
            self,
            Module::Exploration { .. }
                | Module::Stop
                | Module::Grouping { .. }
                | Module::Isolation { .. }
                | Module::Meeting { .. }
                | Module::Acknowledgement { .. }
                | Module::EmitSignal { .. }
        )
    }
}

fn ordered(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

fn arg(leaf: &Leaf, name: &str) -> Value {
    leaf.arg(name).unwrap_or_else(|| default(leaf.module, name))
}

fn default(module: ModuleId, name: &str) -> Value {
    let spec = module.spec();
    spec.param_index(name)
        .map(|i| spec.params[i].default)
        .unwrap_or(Value::Int(0))
}

/// One leaf of the program: its module with typed parameters, and its node index.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LeafProgram {
    pub module: Module,
    /// The catalogue id (for names in traces and diagnostics).
    pub id: ModuleId,
    /// Index of the leaf's node in [`Program::ops`].
    pub node: u32,
}

/// A checked tree prepared for execution (see the module documentation). Two programs are
/// equal when they run identically: the same flattened tree under the same profile.
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    ops: Vec<Op>,
    children: Vec<u32>,
    leaves: Vec<LeafProgram>,
    memory_slots: u32,
    profile: Profile,
}

impl Program {
    /// Flattens `tree` for `profile`. Never fails: a checked tree is always executable.
    pub fn new(tree: &Tree, profile: Profile) -> Program {
        let mut p = Program {
            ops: Vec::new(),
            children: Vec::new(),
            leaves: Vec::new(),
            memory_slots: 0,
            profile,
        };
        p.add(&tree.root);
        p
    }

    /// Appends `node` and its subtree in pre-order, returns its index.
    fn add(&mut self, node: &Node) -> u32 {
        let index = self.ops.len() as u32;
        match &node.kind {
            NodeKind::Leaf(leaf) => {
                let module = Module::from_leaf(leaf, &self.profile);
                let l = self.leaves.len() as u32;
                self.leaves.push(LeafProgram {
                    module,
                    id: leaf.module,
                    node: index,
                });
                self.ops.push(if module.is_action() {
                    Op::Action { leaf: l }
                } else {
                    Op::Condition { leaf: l }
                });
            }
            NodeKind::Control { kind, children } => {
                let memory_slot = kind.has_memory().then(|| {
                    self.memory_slots += 1;
                    self.memory_slots - 1
                });
                self.ops.push(Op::Control {
                    kind: *kind,
                    first_child: 0,
                    child_count: children.len() as u32,
                    memory_slot,
                });
                let ids: Vec<u32> = children.iter().map(|c| self.add(c)).collect();
                let first = self.children.len() as u32;
                self.children.extend_from_slice(&ids);
                if let Some(Op::Control { first_child, .. }) = self.ops.get_mut(index as usize) {
                    *first_child = first;
                }
            }
        }
        index
    }

    /// The profile the parameters were typed for and the modules run under.
    pub fn profile(&self) -> &Profile {
        &self.profile
    }
    /// The root's node index (always 0).
    pub const ROOT: u32 = 0;
    /// All nodes in pre-order.
    pub fn ops(&self) -> &[Op] {
        &self.ops
    }
    /// The node at `index`.
    pub fn op(&self, index: u32) -> Option<&Op> {
        self.ops.get(index as usize)
    }
    /// The child node indices of node `index` (empty for leaves).
    pub fn children(&self, index: u32) -> &[u32] {
        match self.ops.get(index as usize) {
            Some(&Op::Control {
                first_child,
                child_count,
                ..
            }) => self.child_run(first_child, child_count),
            _ => &[],
        }
    }
    /// The children of a control node from its `first_child` and `child_count`: what
    /// [`Program::children`] returns, for an engine that has already matched the node.
    #[inline]
    pub fn child_run(&self, first_child: u32, child_count: u32) -> &[u32] {
        let a = first_child as usize;
        self.children
            .get(a..a + child_count as usize)
            .unwrap_or(&[])
    }
    /// All leaves in pre-order.
    pub fn leaves(&self) -> &[LeafProgram] {
        &self.leaves
    }
    /// The leaf at `index`.
    pub fn leaf(&self, index: u32) -> Option<&LeafProgram> {
        self.leaves.get(index as usize)
    }
    /// Number of memory slots (starred control nodes) a robot needs.
    pub fn memory_slots(&self) -> u32 {
        self.memory_slots
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn program(src: &str, profile: Profile) -> Program {
        let tree = bt_grammar::parse_and_check(src).expect("test tree is valid");
        Program::new(&tree, profile)
    }

    #[test]
    fn flattens_in_pre_order_with_memory_slots() {
        let p = program(
            "sequence* { selector { black_floor(beta = 0.5) stop } selector* { exploration(tau = 7) } }",
            Profile::paper(),
        );
        assert_eq!(p.ops().len(), 6);
        assert_eq!(p.children(0), &[1, 4]);
        assert_eq!(p.children(1), &[2, 3]);
        assert_eq!(p.children(4), &[5]);
        assert!(matches!(
            p.op(0),
            Some(Op::Control {
                kind: ControlKind::SequenceStar,
                memory_slot: Some(0),
                ..
            })
        ));
        assert!(matches!(
            p.op(1),
            Some(Op::Control {
                memory_slot: None,
                ..
            })
        ));
        assert!(matches!(
            p.op(4),
            Some(Op::Control {
                memory_slot: Some(1),
                ..
            })
        ));
        assert_eq!(p.memory_slots(), 2);
        assert_eq!(p.op(2), Some(&Op::Condition { leaf: 0 }));
        assert_eq!(p.op(3), Some(&Op::Action { leaf: 1 }));
        assert_eq!(
            p.leaf(2).map(|l| l.module),
            Some(Module::Exploration { tau: 7 })
        );
        assert_eq!(p.leaf(2).map(|l| l.node), Some(5));
    }

    #[test]
    fn truncation_follows_the_profile() {
        let src = "selector { meeting(s = any, dmin = 12.7, alpha = 4.9) grouping(nmin = 1, nmax = 3, alpha = 2.5) }";
        let paper = program(src, Profile::paper());
        let automode = program(src, Profile::automode());
        assert_eq!(
            paper.leaf(0).map(|l| l.module),
            Some(Module::Meeting {
                signal: SIGNAL_ANY,
                dmin: 12.7,
                alpha: 4.9
            })
        );
        assert_eq!(
            automode.leaf(0).map(|l| l.module),
            Some(Module::Meeting {
                signal: SIGNAL_ANY,
                dmin: 12.0,
                alpha: 4.0
            })
        );
        assert_eq!(
            automode.leaf(1).map(|l| l.module),
            Some(Module::Grouping {
                nmin: 1,
                nmax: 3,
                alpha: 2.0
            })
        );
        assert_eq!(
            paper.leaf(1).map(|l| l.module),
            Some(Module::Grouping {
                nmin: 1,
                nmax: 3,
                alpha: 2.5
            })
        );
    }

    #[test]
    fn probabilities_are_not_truncated() {
        let p = program(
            "selector { fixed_probability(beta = 0.26) neighborhood_count(eta = 2.5, xi = 4) }",
            Profile::automode(),
        );
        assert_eq!(
            p.leaf(0).map(|l| l.module),
            Some(Module::FixedProbability { beta: 0.26 })
        );
        assert_eq!(
            p.leaf(1).map(|l| l.module),
            Some(Module::NeighborhoodCount { eta: 2.5, xi: 4 })
        );
    }

    #[test]
    fn wrong_argument_types_fall_back_without_panicking() {
        let leaf = Leaf::new(ModuleId::Exploration, vec![Value::Real(f64::NAN)]);
        let tree = Tree::new(Node::control(ControlKind::Sequence, vec![Node::leaf(leaf)]));
        let p = Program::new(&tree, Profile::paper());
        assert_eq!(
            p.leaf(0).map(|l| l.module),
            Some(Module::Exploration { tau: 50 })
        );
        let leaf = Leaf::new(ModuleId::Grouping, vec![]);
        let tree = Tree::new(Node::control(ControlKind::Sequence, vec![Node::leaf(leaf)]));
        let p = Program::new(&tree, Profile::paper());
        assert!(matches!(
            p.leaf(0).map(|l| l.module),
            Some(Module::Grouping {
                nmin: 0,
                nmax: 10,
                ..
            })
        ));
    }
}
