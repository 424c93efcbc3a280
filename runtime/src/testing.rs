//! Generators for differential tests of engines (the JIT against the interpreter): random
//! Cedrata-shaped trees and random raw readings, each a pure function of the RNG given.

use crate::{RabPacket, RawSensors};
use bt_grammar::{ControlKind, Tree};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Random raw readings for robot `id`: sparse proximity, one floor colour on all three
/// sensors, each of 19 other senders heard with probability 0.15 with a random signal.
pub fn random_sensors(rng: &mut ChaCha8Rng, id: u16) -> RawSensors {
    let mut s = RawSensors::default();
    for p in &mut s.proximity {
        *p = if rng.random_bool(0.3) {
            rng.random::<f64>()
        } else {
            0.0
        };
    }
    // Long stretches of one floor colour so that the filter changes now and then.
    let g = [0.0, 0.5, 1.0][rng.random_range(0..3)];
    s.ground = [g; 3];
    for sender in 0..20u16 {
        if sender != id && rng.random_bool(0.15) {
            s.packets.push(RabPacket {
                sender,
                range_cm: rng.random_range(0.0..63.0),
                bearing: rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
                signal: rng.random_range(0..7),
            });
        }
    }
    s
}

/// A random tree of Cedrata shape (root control node, ≤ 3 levels, 1–3 children; the limit
/// of 4 actions and 4 conditions is not enforced) with random leaves and parameters in
/// their domains, often at a domain end where probabilities are 0 or 1.
pub fn random_tree(rng: &mut ChaCha8Rng) -> Tree {
    Tree::new(random_node(rng, 2))
}

fn random_node(rng: &mut ChaCha8Rng, depth: usize) -> bt_grammar::Node {
    use bt_grammar::{Leaf, ModuleId, Node, ParamType, Signal, Value};
    if depth > 0 && (depth == 2 || rng.random_bool(0.4)) {
        let kind = ControlKind::ALL[rng.random_range(0..4)];
        let n = rng.random_range(1..=3);
        let children = (0..n).map(|_| random_node(rng, depth - 1)).collect();
        return Node::control(kind, children);
    }
    let module = ModuleId::ALL[rng.random_range(0..ModuleId::ALL.len())];
    let mut args: Vec<Value> = module
        .spec()
        .params
        .iter()
        .map(|p| match p.ty {
            ParamType::Int { min, max } => Value::Int(rng.random_range(min..=max)),
            ParamType::Real { min, max, .. } => {
                // Often an end of the domain, where probabilities are 0 or 1.
                match rng.random_range(0..4) {
                    0 => Value::Real(min),
                    1 => Value::Real(max),
                    _ => Value::Real(rng.random_range(min..=max)),
                }
            }
            ParamType::Signal { any_allowed } => {
                if any_allowed && rng.random_bool(0.3) {
                    Value::Signal(Signal::Any)
                } else {
                    Value::Signal(Signal::One(rng.random_range(1..=3)))
                }
            }
        })
        .collect();
    // nmin <= nmax.
    if matches!(module, ModuleId::Grouping | ModuleId::Isolation) {
        if let [Value::Int(a), Value::Int(b), ..] = args[..] {
            args[0] = Value::Int(a.min(b));
            args[1] = Value::Int(a.max(b));
        }
    }
    Node::leaf(Leaf::new(module, args))
}
