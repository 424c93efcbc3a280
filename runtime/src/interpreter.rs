//! The tree-walking interpreter: the semantic reference every other engine is tested
//! against. It is deliberately plain: one recursive function, one match.
//!
//! Tick semantics (Marzinotto et al. 2014; automode-code-spec §1.2):
//! - `sequence` ticks its children left to right and stops at the first FAILURE or
//!   RUNNING, which it returns; SUCCESS when all succeed.
//! - `selector` stops at the first SUCCESS or RUNNING; FAILURE when all fail.
//! - `sequence*` / `selector*` start at the child in their memory slot; a RUNNING child is
//!   stored there, and the slot is reset to 0 whenever the node returns SUCCESS or FAILURE.
//!   Children before the stored one are not re-ticked while a later one keeps running.
//!   When every child of a `selector*` fails it returns FAILURE (paper) or SUCCESS
//!   (`Profile::selector_star_all_fail_succeeds`, quirk 1).

use crate::program::{Op, Program};
use crate::robot::{Robot, Status, TickEngine};
use bt_grammar::ControlKind;

/// The reference engine.
#[derive(Clone, Copy, Debug, Default)]
pub struct Interpreter;

impl TickEngine for Interpreter {
    fn tick_root(&self, program: &Program, robot: &mut Robot) -> Status {
        tick(program, robot, Program::ROOT)
    }
    fn name(&self) -> &'static str {
        "interpreter"
    }
}

/// Ticks node `index` and its subtree.
pub fn tick(program: &Program, robot: &mut Robot, index: u32) -> Status {
    match program.op(index) {
        Some(&Op::Action { leaf }) => robot.tick_action(program, leaf),
        Some(&Op::Condition { leaf }) => robot.tick_condition(program, leaf),
        Some(&Op::Control {
            kind, memory_slot, ..
        }) => {
            let children = program.children(index);
            // The status that ends the loop early: FAILURE for sequences, SUCCESS for selectors.
            let (stop_on, all_done) = if kind.is_sequence() {
                (Status::Failure, Status::Success)
            } else {
                (Status::Success, Status::Failure)
            };
            let start = memory_slot.map_or(0, |s| robot.memory(s) as usize);
            for (i, &child) in children.iter().enumerate().skip(start) {
                let s = tick(program, robot, child);
                if s == Status::Running {
                    if let Some(slot) = memory_slot {
                        robot.set_memory(slot, i as u32);
                    }
                    return Status::Running;
                }
                if s == stop_on {
                    if let Some(slot) = memory_slot {
                        robot.set_memory(slot, 0);
                    }
                    return s;
                }
            }
            if let Some(slot) = memory_slot {
                robot.set_memory(slot, 0);
            }
            if kind == ControlKind::SelectorStar
                && program.profile().selector_star_all_fail_succeeds
            {
                Status::Success
            } else {
                all_done
            }
        }
        None => Status::Failure,
    }
}
