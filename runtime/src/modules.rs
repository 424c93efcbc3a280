//! The 14 Cedrata modules (automode-code-spec §4), as functions over the robot's view, the
//! leaf's own state and the robot's RNG.
//!
//! An action leaf runs, in this fixed order, `Failed()` → FAILURE, else `Succeeded()` →
//! SUCCESS, else `ControlStep()` → RUNNING ([`action_tick`]); some `Failed`/`Succeeded`
//! have side effects (emit_signal, acknowledgement), reproduced here. Module state is never
//! reset by the tree: it persists across ticks, also while the leaf is not ticked.
//!
//! # Random draws (the contract every engine must keep)
//! The robot's RNG is consumed only here, and only by:
//! - [`bernoulli`]`(p)`: exactly one `rng.random::<f64>()` when 0 < p < 1, success iff the
//!   draw is `< p`; **no draw** when p ≤ 0 (failure) or p ≥ 1 (success), so a condition that
//!   static analysis proves constant consumes nothing and can be folded away.
//!   - `black_floor`/`grey_floor`/`white_floor`: `bernoulli(beta)` only when the floor
//!     matches (no draw otherwise);
//!   - `fixed_probability`: `bernoulli(beta)`;
//!   - `neighborhood_count`/`inverted_neighborhood_count`: `bernoulli(q)` / `bernoulli(1−q)`.
//! - `exploration`: one `rng.random_range(0..tau)` (`Uniform{0..tau−1}`) on the tick where
//!   it switches from WALK to TURN, nothing otherwise.
//!
//! No other module draws. AutoMoDe's Exploration and Stop also draw `Bernoulli(p)` with
//! `p = 0` every tick for their success test; btc has no `p` and draws nothing for it.
//!
//! Where the paper's text and the original code differ, the code is followed in both
//! profiles except for the named [`Profile`] switches: exploration turns
//! `max(1, Uniform{0..tau−1})` ticks (paper: `{0..tau}`); grouping and meeting avoid
//! obstacles with gain 6, isolation with 5 (paper: 5 for all); the attraction is
//! Σ α/(1+range) over the buffered messages (paper: α·r).

use crate::program::Module;
use crate::robot::Status;
use crate::view::{Vec2, View};
use crate::Profile;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// Obstacle-avoidance gain of grouping and meeting (AutoMoDe code; the paper says 5).
pub const ATTRACTION_AVOIDANCE_GAIN: f64 = 6.0;
/// Obstacle-avoidance gain of isolation.
pub const REPULSION_AVOIDANCE_GAIN: f64 = 5.0;
/// A direction vector shorter than this is replaced by straight ahead.
pub const MIN_DIRECTION_LENGTH: f64 = 0.1;
/// Floor thresholds on the filtered reading (0, 0.5, 1).
pub const BLACK_FLOOR_MAX: f64 = 0.01;
pub const GREY_FLOOR_ABOVE: f64 = 0.1;
pub const GREY_FLOOR_BELOW: f64 = 0.95;
pub const WHITE_FLOOR_MIN: f64 = 0.95;

/// Per-leaf mutable state. One layout for every module (fields unused by a module stay
/// at zero), so the robot holds a flat array and a leaf can never see a state of the
/// wrong kind.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LeafState {
    /// Exploration: TURN (true) or WALK (false).
    pub turning: bool,
    /// Exploration: turn direction, left (CCW) when true.
    pub turn_left: bool,
    /// Exploration: remaining turn ticks.
    pub steps: i64,
    /// Acknowledgement: ticks waited (a `u8` that wraps under `integer_truncation`).
    pub wait: u32,
}

/// The wheels and signal a tick writes (the DAO's actuator side).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Output {
    pub left: f64,
    pub right: f64,
    pub signal: u8,
}

impl Output {
    fn stop(&mut self) {
        self.left = 0.0;
        self.right = 0.0;
    }
    /// Sets the signal of this tick; 7 (`any`) is refused as in AutoMoDe.
    fn emit(&mut self, signal: u8) {
        if signal < 7 {
            self.signal = signal;
        }
    }
}

/// `Bernoulli(p)`, with the draw rule of the module documentation.
#[inline]
pub fn bernoulli(rng: &mut ChaCha8Rng, p: f64) -> bool {
    if p >= 1.0 {
        true
    } else if p > 0.0 {
        rng.random::<f64>() < p
    } else {
        false // p ≤ 0 or NaN
    }
}

/// `WheelsFromVector(v)`: full speed on the outer wheel, cos(angle) (at least −0.5) on the
/// inner one, then scaled so the faster wheel runs at `max_speed`.
pub fn wheels_from_vector(v: Vec2, max_speed: f64) -> (f64, f64) {
    let mut a = v.angle();
    if a < 0.0 {
        a += 2.0 * PI;
    }
    let (left, right) = if a > 0.0 && a < PI {
        ((a.cos()).max(-0.5), 1.0)
    } else {
        (1.0, (a.cos()).max(-0.5))
    };
    let scale = max_speed / left.abs().max(right.abs());
    (left * scale, right * scale)
}

/// Steers along `d`, straight ahead when |d| < 0.1.
fn steer(out: &mut Output, d: Vec2, max_speed: f64) {
    let d = if d.length() < MIN_DIRECTION_LENGTH {
        Vec2::new(1.0, 0.0)
    } else {
        d
    };
    let (l, r) = wheels_from_vector(d, max_speed);
    out.left = l;
    out.right = r;
}

/// The logistic probability 1/(1+exp(η(ξ−n))) of the neighbour-count conditions. Under
/// `unsigned_neighbour_count` ξ−n is computed in `u32` as the original code does (quirk 2).
pub fn neighbour_probability(eta: f64, xi: u32, n: u32, profile: &Profile) -> f64 {
    let diff = if profile.unsigned_neighbour_count {
        xi.wrapping_sub(n) as f64
    } else {
        xi as f64 - n as f64
    };
    1.0 / (1.0 + (eta * diff).exp())
}

/// Whether the filtered floor reading is what a floor condition asks for.
#[inline]
pub fn floor_matches(module: &Module, ground: f64) -> bool {
    match module {
        Module::BlackFloor { .. } => ground <= BLACK_FLOOR_MAX,
        Module::GreyFloor { .. } => ground > GREY_FLOOR_ABOVE && ground < GREY_FLOOR_BELOW,
        Module::WhiteFloor { .. } => ground >= WHITE_FLOOR_MIN,
        _ => false,
    }
}

/// Verifies a condition module. Actions given here return `false` (not reachable).
pub fn condition(module: &Module, view: &View, rng: &mut ChaCha8Rng, profile: &Profile) -> bool {
    match *module {
        Module::BlackFloor { beta } | Module::GreyFloor { beta } | Module::WhiteFloor { beta } => {
            floor_matches(module, view.ground()) && bernoulli(rng, beta)
        }
        Module::NeighborhoodCount { eta, xi } => {
            let q = neighbour_probability(eta, xi, view.neighbours(), profile);
            bernoulli(rng, q)
        }
        Module::InvertedNeighborhoodCount { eta, xi } => {
            let q = neighbour_probability(eta, xi, view.neighbours(), profile);
            bernoulli(rng, 1.0 - q)
        }
        Module::FixedProbability { beta } => bernoulli(rng, beta),
        Module::ReceivingSignal { signal } => view.signal_matching_count(signal) > 0,
        _ => false,
    }
}

/// Ticks an action module: Failed → FAILURE, Succeeded → SUCCESS, else ControlStep →
/// RUNNING. Conditions given here return FAILURE (not reachable).
pub fn action(
    module: &Module,
    state: &mut LeafState,
    view: &View,
    out: &mut Output,
    rng: &mut ChaCha8Rng,
    profile: &Profile,
) -> Status {
    let v = profile.max_wheel_speed_cm_s;
    match *module {
        Module::Exploration { tau } => {
            exploration_step(tau, state, view, out, rng, v);
            Status::Running
        }
        Module::Stop => {
            out.stop();
            Status::Running
        }
        Module::Grouping { nmin, nmax, alpha } => {
            let n = view.neighbours();
            if n < nmin {
                Status::Failure
            } else if n > nmax {
                Status::Success
            } else {
                let r = view.attraction_to_neighbours(alpha);
                let d = r - view.proximity().scale(ATTRACTION_AVOIDANCE_GAIN);
                steer(out, d, v);
                Status::Running
            }
        }
        Module::Isolation { nmin, nmax, alpha } => {
            let n = view.neighbours();
            if n > nmax {
                Status::Failure
            } else if n < nmin {
                Status::Success
            } else {
                let r = view.attraction_to_neighbours(alpha);
                let d = -r - view.proximity().scale(REPULSION_AVOIDANCE_GAIN);
                steer(out, d, v);
                Status::Running
            }
        }
        Module::Meeting {
            signal,
            dmin,
            alpha,
        } => {
            if view.signal_matching_count(signal) == 0 {
                return Status::Failure;
            }
            let averaged = !profile.unaveraged_centre_of_mass;
            if view
                .signal_matching_centre_of_mass(signal, averaged)
                .length()
                <= dmin
            {
                return Status::Success;
            }
            let a = view.attraction_to_signal_matching(alpha, signal);
            if a.length() == 0.0 {
                out.stop();
            } else {
                steer(
                    out,
                    a - view.proximity().scale(ATTRACTION_AVOIDANCE_GAIN),
                    v,
                );
            }
            Status::Running
        }
        Module::Acknowledgement { signal, tmax } => {
            if state.wait > tmax {
                state.wait = 0;
                return Status::Failure;
            }
            // Succeeded() emits first, then looks for the answer.
            out.emit(signal);
            if view.signal_matching_count(signal) > 0 {
                state.wait = 0;
                return Status::Success;
            }
            out.emit(signal);
            out.stop();
            state.wait = if profile.integer_truncation {
                (state.wait as u8).wrapping_add(1) as u32
            } else {
                state.wait.saturating_add(1)
            };
            Status::Running
        }
        Module::EmitSignal { signal } => {
            // Succeeded() is always true and runs ControlStep first.
            out.emit(signal);
            out.stop();
            Status::Success
        }
        _ => Status::Failure,
    }
}

/// Exploration's ControlStep: WALK straight until an obstacle is in front, then TURN on the
/// spot away from it for max(1, Uniform{0..tau−1}) ticks.
fn exploration_step(
    tau: u32,
    state: &mut LeafState,
    view: &View,
    out: &mut Output,
    rng: &mut ChaCha8Rng,
    v: f64,
) {
    if state.turning {
        state.steps -= 1;
        if state.turn_left {
            out.left = -v;
            out.right = v;
        } else {
            out.left = v;
            out.right = -v;
        }
        if state.steps <= 0 {
            state.turning = false;
        }
    } else {
        out.left = v;
        out.right = v;
        if view.obstacle_in_front() {
            state.turning = true;
            state.steps = rng.random_range(0..tau.max(1)) as i64;
            // Obstacle on the right (angle < 0): turn left.
            state.turn_left = view.proximity_angle() < 0.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn wheels_from_vector_turns_toward_the_target() {
        let (l, r) = wheels_from_vector(Vec2::new(1.0, 0.0), 12.0);
        assert_eq!((l, r), (12.0, 12.0));
        // Target on the left at 90°: right wheel full, left wheel cos 90° = 0.
        let (l, r) = wheels_from_vector(Vec2::polar(1.0, PI / 2.0), 16.0);
        assert!(l.abs() < 1e-9 && r == 16.0);
        // Target on the right at −60°: left full, right cos 60° = 0.5.
        let (l, r) = wheels_from_vector(Vec2::polar(1.0, -PI / 3.0), 12.0);
        assert!(l == 12.0 && (r - 6.0).abs() < 1e-9);
        // Behind: the inner wheel is limited to −0.5.
        let (l, r) = wheels_from_vector(Vec2::polar(1.0, 0.9 * PI), 12.0);
        assert!(r == 12.0 && (l + 6.0).abs() < 1e-9);
        // Exactly behind (π) is not in the open interval (0, π): left is the outer wheel.
        let (l, r) = wheels_from_vector(Vec2::new(-1.0, 0.0), 12.0);
        assert!(l == 12.0 && (r + 6.0).abs() < 1e-9);
    }

    #[test]
    fn bernoulli_draws_only_when_uncertain() {
        let mut a = ChaCha8Rng::seed_from_u64(9);
        let mut b = ChaCha8Rng::seed_from_u64(9);
        assert!(bernoulli(&mut a, 1.0));
        assert!(!bernoulli(&mut a, 0.0));
        assert!(!bernoulli(&mut a, f64::NAN));
        // `a` consumed nothing: both streams are still aligned.
        assert_eq!(a.random::<u64>(), b.random::<u64>());
        let hits = (0..10_000).filter(|_| bernoulli(&mut a, 0.3)).count();
        assert!((2_800..3_200).contains(&hits), "{hits}");
    }

    #[test]
    fn neighbour_probability_signed_and_unsigned() {
        let paper = Profile::paper();
        let automode = Profile::automode();
        assert_eq!(neighbour_probability(2.0, 3, 3, &paper), 0.5);
        assert_eq!(neighbour_probability(2.0, 3, 3, &automode), 0.5);
        // n < ξ: identical in both.
        let p = neighbour_probability(1.0, 3, 1, &paper);
        assert!((p - 1.0 / (1.0 + 2f64.exp())).abs() < 1e-12);
        assert_eq!(p, neighbour_probability(1.0, 3, 1, &automode));
        // n > ξ: signed grows above one half; unsigned wraps and gives 0.
        let signed = neighbour_probability(1.0, 3, 5, &paper);
        assert!((signed - 1.0 / (1.0 + (-2f64).exp())).abs() < 1e-12);
        assert_eq!(neighbour_probability(1.0, 3, 5, &automode), 0.0);
        // η = 0 gives one half whatever n, also with the wrap.
        assert_eq!(neighbour_probability(0.0, 3, 5, &automode), 0.5);
    }
}
