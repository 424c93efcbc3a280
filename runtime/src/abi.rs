//! The ABI that JIT-compiled trees call: a small table of `extern "C"` functions over raw
//! pointers to [`Robot`] and [`Program`] (no generics, no Rust types beyond pointers and
//! scalars cross it).
//!
//! # The compiled tick function
//! A compiled tree is a [`CompiledTick`]:
//! `unsafe extern "C" fn(robot: *mut Robot, program: *const Program, memory: *mut u32) -> u8`.
//! [`run_compiled`] calls it with `memory` = [`btc_memory`]`(robot)` and decodes the status.
//!
//! # Status bytes
//! Every status crossing the ABI is a [`Status`] discriminant: [`STATUS_SUCCESS`] = 0,
//! [`STATUS_FAILURE`] = 1, [`STATUS_RUNNING`] = 2. Boolean results are 0 (false) / 1 (true).
//!
//! # Memory slots
//! `memory` points at `program.memory_slots()` consecutive `u32` (C layout, native endian):
//! slot k belongs to the k-th starred control node (`sequence*`, `selector*`) in pre-order
//! (`Op::Control { memory_slot: Some(k), .. }`) and holds the index of the child it resumes
//! at, 0 when it has no running child. Compiled code reads and writes them directly with
//! the semantics of [`crate::interpreter`]. The pointer is valid for the duration of one
//! tick (the robot must not be resized meanwhile).
//!
//! # Functions (register each with the JIT builder under its name, see [`symbols`])
//! | name | signature | does |
//! |---|---|---|
//! | `btc_action_tick` | `(robot: *mut Robot, program: *const Program, leaf: u32) -> u8` | ticks action leaf `leaf` (Failed → Succeeded → ControlStep) |
//! | `btc_condition_tick` | `(robot: *mut Robot, program: *const Program, leaf: u32) -> u8` | verifies condition leaf `leaf`, status SUCCESS/FAILURE |
//! | `btc_ground_reading` | `(robot: *const Robot) -> f64` | filtered ground reading 0.0 / 0.5 / 1.0 |
//! | `btc_bernoulli` | `(robot: *mut Robot, p: f64) -> u8` | `Bernoulli(p)` on the robot's RNG (draw rule below) |
//! | `btc_receiving` | `(robot: *const Robot, signal: u8) -> u8` | 1 if a buffered message matches `signal` (7 = any) |
//! | `btc_neighbours` | `(robot: *const Robot) -> u32` | distinct senders heard this tick |
//! | `btc_memory` | `(robot: *mut Robot) -> *mut u32` | the memory slots (layout above) |
//!
//! # Inlining cheap leaves
//! Leaf parameters are constants of the [`Program`] (`program.leaf(i).module`), so compiled
//! code may inline the conditions that need no module state:
//! - `black_floor`/`grey_floor`/`white_floor(beta)`: `g = btc_ground_reading(robot)`; the
//!   floor matches by [`crate::modules::floor_matches`] (black `g <= 0.01`, grey
//!   `0.1 < g < 0.95`, white `g >= 0.95`); if it does not, FAILURE **without** calling
//!   `btc_bernoulli`; if it does, `btc_bernoulli(robot, beta)`.
//! - `fixed_probability(beta)`: `btc_bernoulli(robot, beta)`.
//! - `receiving_signal(s)`: `btc_receiving(robot, s)` (no draw).
//! - `neighborhood_count`/`inverted_neighborhood_count`: call `btc_condition_tick` (the
//!   probability depends on the profile's unsigned quirk).
//! - every action: call `btc_action_tick`.
//!
//! # The draw invariant
//! The JIT and the interpreter must consume exactly the same random draws in the same
//! order, so a run gives identical bits with either engine. The robot's RNG is touched only
//! by `btc_bernoulli`, `btc_condition_tick` and `btc_action_tick` (exploration's turn
//! draw), which are the interpreter's own functions. Compiled code therefore keeps the
//! invariant if it (1) ticks the same leaves in the same order as the interpreter (same
//! short-circuits, same memory resumption), and (2) calls `btc_bernoulli` exactly where the
//! interpreter would draw. Because `bernoulli(p)` draws nothing when `p <= 0` or `p >= 1`,
//! constant-folding such a call (e.g. `fixed_probability(beta = 1.0)` → SUCCESS) is allowed;
//! skipping a call with `0 < p < 1` is not.
//!
//! # Safety
//! Every function takes raw pointers that must be valid (non-dangling, properly aligned,
//! not aliased by a live `&mut` elsewhere) for the duration of the call; `program` must be
//! the program the robot runs. Null pointers and out-of-range leaf indices are tolerated
//! (FAILURE, 0 or a null memory pointer) so that no call can unwind across the ABI.

use crate::modules;
use crate::program::Program;
use crate::robot::{Robot, Status};

/// Status byte of SUCCESS.
pub const STATUS_SUCCESS: u8 = Status::Success as u8;
/// Status byte of FAILURE.
pub const STATUS_FAILURE: u8 = Status::Failure as u8;
/// Status byte of RUNNING.
pub const STATUS_RUNNING: u8 = Status::Running as u8;

/// The signature of a compiled tree's tick function.
pub type CompiledTick =
    unsafe extern "C" fn(robot: *mut Robot, program: *const Program, memory: *mut u32) -> u8;

/// Runs a compiled tick on `robot`: makes sure its state fits `program`, passes the memory
/// slots and decodes the status byte.
///
/// # Safety
/// `f` must be a function that honours this module's contract for `program`.
pub unsafe fn run_compiled(f: CompiledTick, program: &Program, robot: &mut Robot) -> Status {
    robot.fit(program);
    let memory = robot.memory.as_mut_ptr();
    let status = f(robot as *mut Robot, program as *const Program, memory);
    Status::from_u8(status)
}

/// Ticks action leaf `leaf`; returns a status byte.
///
/// # Safety
/// See the module documentation.
pub unsafe extern "C" fn btc_action_tick(
    robot: *mut Robot,
    program: *const Program,
    leaf: u32,
) -> u8 {
    match (robot.as_mut(), program.as_ref()) {
        (Some(r), Some(p)) => r.tick_action(p, leaf) as u8,
        _ => STATUS_FAILURE,
    }
}

/// Verifies condition leaf `leaf`; returns SUCCESS or FAILURE.
///
/// # Safety
/// See the module documentation.
pub unsafe extern "C" fn btc_condition_tick(
    robot: *mut Robot,
    program: *const Program,
    leaf: u32,
) -> u8 {
    match (robot.as_mut(), program.as_ref()) {
        (Some(r), Some(p)) => r.tick_condition(p, leaf) as u8,
        _ => STATUS_FAILURE,
    }
}

/// The filtered ground reading (0.0, 0.5 or 1.0); 0.5 for a null robot.
///
/// # Safety
/// See the module documentation.
pub unsafe extern "C" fn btc_ground_reading(robot: *const Robot) -> f64 {
    robot.as_ref().map_or(0.5, |r| r.view.ground())
}

/// `Bernoulli(p)` on the robot's RNG: one draw iff `0 < p < 1`. Returns 1 on success.
///
/// # Safety
/// See the module documentation.
pub unsafe extern "C" fn btc_bernoulli(robot: *mut Robot, p: f64) -> u8 {
    robot
        .as_mut()
        .map_or(0, |r| modules::bernoulli(&mut r.rng, p) as u8)
}

/// 1 if a buffered message matches `signal` (1..=6, or 7 for any non-zero signal).
///
/// # Safety
/// See the module documentation.
pub unsafe extern "C" fn btc_receiving(robot: *const Robot, signal: u8) -> u8 {
    robot.as_ref().map_or(0, |r| r.view.receiving(signal) as u8)
}

/// Distinct senders heard this tick.
///
/// # Safety
/// See the module documentation.
pub unsafe extern "C" fn btc_neighbours(robot: *const Robot) -> u32 {
    robot.as_ref().map_or(0, |r| r.view.neighbours())
}

/// The robot's memory slots (see the module documentation), null for a null robot.
///
/// # Safety
/// See the module documentation.
pub unsafe extern "C" fn btc_memory(robot: *mut Robot) -> *mut u32 {
    robot
        .as_mut()
        .map_or(std::ptr::null_mut(), |r| r.memory.as_mut_ptr())
}

/// Every ABI function with its symbol name, for `JITBuilder::symbol`.
pub fn symbols() -> [(&'static str, *const u8); 7] {
    [
        ("btc_action_tick", btc_action_tick as *const u8),
        ("btc_condition_tick", btc_condition_tick as *const u8),
        ("btc_ground_reading", btc_ground_reading as *const u8),
        ("btc_bernoulli", btc_bernoulli as *const u8),
        ("btc_receiving", btc_receiving as *const u8),
        ("btc_neighbours", btc_neighbours as *const u8),
        ("btc_memory", btc_memory as *const u8),
    ]
}

#[cfg(test)]
mod tests {
    //! A hand-lowered engine that goes through the ABI exactly as compiled code would
    //! (inlined floor, fixed-probability and receiving conditions, memory through the raw
    //! slot pointer) must agree bit for bit with the interpreter.

    use super::*;
    use crate::program::{Module, Op};
    use crate::testing::{compare_engines, random_sensors, random_tree};
    use crate::{Interpreter, Profile, TickEngine};
    use bt_grammar::ControlKind;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Mirrors what the JIT emits for one node.
    unsafe fn lowered(robot: *mut Robot, program: &Program, memory: *mut u32, index: u32) -> u8 {
        match program.op(index) {
            Some(&Op::Action { leaf }) => btc_action_tick(robot, program, leaf),
            Some(&Op::Condition { leaf }) => {
                let Some(l) = program.leaf(leaf) else {
                    return STATUS_FAILURE;
                };
                match l.module {
                    Module::BlackFloor { beta }
                    | Module::GreyFloor { beta }
                    | Module::WhiteFloor { beta } => {
                        let g = btc_ground_reading(robot);
                        if modules::floor_matches(&l.module, g) && btc_bernoulli(robot, beta) == 1 {
                            STATUS_SUCCESS
                        } else {
                            STATUS_FAILURE
                        }
                    }
                    Module::FixedProbability { beta } => {
                        if btc_bernoulli(robot, beta) == 1 {
                            STATUS_SUCCESS
                        } else {
                            STATUS_FAILURE
                        }
                    }
                    Module::ReceivingSignal { signal } => {
                        if btc_receiving(robot, signal) == 1 {
                            STATUS_SUCCESS
                        } else {
                            STATUS_FAILURE
                        }
                    }
                    _ => btc_condition_tick(robot, program, leaf),
                }
            }
            Some(&Op::Control {
                kind, memory_slot, ..
            }) => {
                let seq = kind.is_sequence();
                let stop_on = if seq { STATUS_FAILURE } else { STATUS_SUCCESS };
                let slot = memory_slot.map(|s| memory.add(s as usize));
                let start = slot.map_or(0, |p| *p as usize);
                for (i, &c) in program.children(index).iter().enumerate().skip(start) {
                    let s = lowered(robot, program, memory, c);
                    if s == STATUS_RUNNING {
                        if let Some(p) = slot {
                            *p = i as u32;
                        }
                        return s;
                    }
                    if s == stop_on {
                        if let Some(p) = slot {
                            *p = 0;
                        }
                        return s;
                    }
                }
                if let Some(p) = slot {
                    *p = 0;
                }
                let quirk = kind == ControlKind::SelectorStar
                    && program.profile().selector_star_all_fail_succeeds;
                if seq || quirk {
                    STATUS_SUCCESS
                } else {
                    STATUS_FAILURE
                }
            }
            None => STATUS_FAILURE,
        }
    }

    unsafe extern "C" fn lowered_root(
        robot: *mut Robot,
        program: *const Program,
        memory: *mut u32,
    ) -> u8 {
        match program.as_ref() {
            Some(p) => lowered(robot, p, memory, Program::ROOT),
            None => STATUS_FAILURE,
        }
    }

    struct Lowered;
    impl TickEngine for Lowered {
        fn tick_root(&self, program: &Program, robot: &mut Robot) -> Status {
            unsafe { run_compiled(lowered_root, program, robot) }
        }
        fn name(&self) -> &'static str {
            "lowered"
        }
    }

    const TREES: &[&str] = &[
        "selector { sequence { black_floor(beta = 1.0) emit_signal(s = 1) } sequence { receiving_signal(s = 1) meeting(s = 1, dmin = 10.0, alpha = 3.0) } exploration(tau = 50) }",
        "sequence* { selector { grey_floor(beta = 0.7) stop } selector* { fixed_probability(beta = 0.3) grouping(nmin = 1, nmax = 3, alpha = 2.5) } acknowledgement(s = 2, tmax = 5) }",
        "selector* { sequence* { neighborhood_count(eta = 2.0, xi = 2) isolation(nmin = 0, nmax = 4, alpha = 4.2) } sequence { inverted_neighborhood_count(eta = 1.0, xi = 1) white_floor(beta = 0.5) } exploration(tau = 3) }",
        "sequence { fixed_probability(beta = 0.5) selector* { receiving_signal(s = any) fixed_probability(beta = 0.2) } meeting(s = any, dmin = 30.0, alpha = 1.0) }",
    ];

    #[test]
    fn lowered_engine_agrees_with_the_interpreter_bit_for_bit() {
        for profile in [Profile::paper(), Profile::automode()] {
            for (t, src) in TREES.iter().enumerate() {
                let tree = bt_grammar::parse_and_check(src).expect("test tree is valid");
                let program = Program::new(&tree, profile);
                let mut a = Robot::new(&program, 3, 77 + t as u64);
                let mut b = Robot::new(&program, 3, 77 + t as u64);
                let mut world = ChaCha8Rng::seed_from_u64(t as u64);
                for tick in 0..3000 {
                    let s = random_sensors(&mut world, 3);
                    let oa = a.control_step(&program, &Interpreter, &s);
                    let ob = b.control_step(&program, &Lowered, &s);
                    assert_eq!(oa.left_cm_s.to_bits(), ob.left_cm_s.to_bits(), "{t} {tick}");
                    assert_eq!(
                        oa.right_cm_s.to_bits(),
                        ob.right_cm_s.to_bits(),
                        "{t} {tick}"
                    );
                    assert_eq!(oa.signal, ob.signal, "{t} {tick}");
                    assert_eq!(a.last_status(), b.last_status());
                    assert_eq!(a.memory_slots(), b.memory_slots());
                }
                // Same number of draws: the streams are still aligned.
                assert_eq!(a.rng_mut().random::<u64>(), b.rng_mut().random::<u64>());
            }
        }
    }

    #[test]
    fn lowered_engine_agrees_on_random_trees() {
        let mut gen = ChaCha8Rng::seed_from_u64(2026);
        for t in 0..150u64 {
            let tree = random_tree(&mut gen);
            for profile in [Profile::paper(), Profile::automode()] {
                let program = Program::new(&tree, profile);
                if let Err(d) = compare_engines(&Interpreter, &Lowered, &program, t, t, 400) {
                    panic!(
                        "{} ({}): {d}",
                        bt_grammar::print_one_line(&tree),
                        profile.name
                    );
                }
            }
        }
    }

    /// The harness itself must catch an engine that skips a draw.
    #[test]
    fn compare_engines_catches_a_skipped_draw() {
        struct Sloppy;
        impl TickEngine for Sloppy {
            fn tick_root(&self, program: &Program, robot: &mut Robot) -> Status {
                // Evaluates the condition without its Bernoulli draw.
                let _ = (program, robot);
                Status::Failure
            }
            fn name(&self) -> &'static str {
                "sloppy"
            }
        }
        let tree = bt_grammar::parse_and_check("sequence { fixed_probability(beta = 0.0) }")
            .expect("valid");
        let program = Program::new(&tree, Profile::paper());
        // beta = 0 never draws: indistinguishable.
        assert_eq!(
            compare_engines(&Interpreter, &Sloppy, &program, 1, 1, 50),
            Ok(())
        );
        let tree = bt_grammar::parse_and_check("sequence { fixed_probability(beta = 0.000001) }")
            .expect("valid");
        let program = Program::new(&tree, Profile::paper());
        let d = compare_engines(&Interpreter, &Sloppy, &program, 1, 1, 50).expect_err("diverges");
        assert_eq!(d.tick, 0);
        assert!(d.what.contains("RNG"), "{d}");
    }

    #[test]
    fn null_pointers_are_tolerated() {
        unsafe {
            assert_eq!(
                btc_action_tick(std::ptr::null_mut(), std::ptr::null(), 0),
                STATUS_FAILURE
            );
            assert_eq!(btc_bernoulli(std::ptr::null_mut(), 0.5), 0);
            assert_eq!(btc_ground_reading(std::ptr::null()), 0.5);
            assert!(btc_memory(std::ptr::null_mut()).is_null());
        }
        let tree = bt_grammar::parse_and_check("sequence { stop }").expect("valid");
        let program = Program::new(&tree, Profile::paper());
        let mut r = Robot::new(&program, 0, 1);
        // Out-of-range leaf index.
        unsafe {
            assert_eq!(btc_action_tick(&mut r, &program, 9), STATUS_FAILURE);
            assert_eq!(btc_condition_tick(&mut r, &program, 9), STATUS_FAILURE);
        }
    }

    #[test]
    fn status_bytes_are_fixed() {
        assert_eq!((STATUS_SUCCESS, STATUS_FAILURE, STATUS_RUNNING), (0, 1, 2));
        assert_eq!(symbols().len(), 7);
    }
}
