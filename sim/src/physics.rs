//! Contact dynamics: the velocity-level solver of chipmunk 6 as ARGoS dynamics2d drives it
//! for e-pucks, plus the projection that keeps the no-overlap invariant.
//!
//! Each robot is a disc body (0.4 kg, moment of inertia `cpMomentForCircle(m, 0, 2r)`,
//! `dynamics2d_epuck_model.cpp`) dragged by two force-limited velocity constraints towards
//! an infinite-mass control body whose velocity is the wheels' target (a pivot joint,
//! 1.5 N, and a gear joint, 1.5 N·m, both without position correction,
//! `dynamics2d_velocity_control.cpp`). Contacts are inelastic (e = 0) with Coulomb friction
//! μ = product of the shapes' coefficients. A sub-step follows `cpSpaceStep`: integrate the
//! positions with the velocities of the last solve, find the contacts, warm-start them and
//! the joints with their accumulated impulses, then run [`SOLVER_ITERATIONS`] sequential
//! impulse iterations (every contact, then every joint).
//!
//! What btc does differently: chipmunk's collision slop (0.1 m, never changed by ARGoS) is
//! larger than any e-puck overlap, so chipmunk never corrects penetration; it only stops
//! the approach once bodies overlap, and overlaps persist. btc keeps bodies apart instead:
//! a contact is built as soon as a pair could touch within the sub-step (a speculative
//! contact: the normal constraint lets the gap close but not invert), so the same impulses
//! act one sub-step earlier without the overlap, and the residual that a finite number of
//! iterations leaves is projected away after the move (`World::integrate_and_collide`).

// Struct-of-arrays solve indexes several arrays by robot: range loops are the clear form.
#![allow(clippy::needless_range_loop)]

use crate::arena::{ROBOT_RADIUS, WALLS, WALL_NORMALS};

/// Control period (s): 10 ticks per second.
pub const TICK: f64 = 0.1;
/// Physics sub-steps per tick (ARGoS dynamics2d `iterations` = 10: `cpSpaceStep` is
/// called 10 times per tick with dt = 10 ms).
pub const SUBSTEPS: usize = 10;
/// Sequential-impulse iterations per sub-step (`cpSpace.iterations`, set by ARGoS to the
/// same `iterations` attribute).
pub const SOLVER_ITERATIONS: usize = 10;
/// Projection passes for the residual overlap after a sub-step's move.
pub const CONTACT_PASSES: usize = 20;
/// E-puck mass (kg).
pub const MASS: f64 = 0.4;
/// Moment of inertia (kg·m²): ARGoS passes the diameter as the outer radius of
/// `cpMomentForCircle(m, 0, 2r)`, i.e. m·(2r)²/2.
pub const MOMENT: f64 = MASS * 0.5 * (2.0 * ROBOT_RADIUS) * (2.0 * ROBOT_RADIUS);
/// Force limit of the pivot joint that drags the body (N).
pub const MAX_FORCE: f64 = 1.5;
/// Torque limit of the gear joint that turns the body (N·m).
pub const MAX_TORQUE: f64 = 1.5;
/// Largest body acceleration from the drive alone (m/s²).
pub const MAX_ACCEL: f64 = MAX_FORCE / MASS;
/// Coulomb friction robot–wall: chipmunk multiplies the shapes' coefficients, e-puck 0.7
/// (`dynamics2d_epuck_model.cpp`) × static box 0.1 (`dynamics2d_box_model.cpp`).
pub const WALL_FRICTION: f64 = 0.7 * 0.1;
/// Coulomb friction robot–robot: 0.7 × 0.7.
pub const ROBOT_FRICTION: f64 = 0.7 * 0.7;
/// Projections aim this far beyond contact (m; 10 µm) so that the residuals of a finite
/// number of passes stay outside the bodies.
pub const SKIN: f64 = 1e-5;
/// Tolerance of the no-overlap invariant (m): centres closer than 2r − this overlap.
pub const OVERLAP_TOL: f64 = 1e-9;

/// An iteration ends the solve early once no impulse changed by more than this (N·s: a
/// velocity change of 0.25 mm/s, 0.2 % of the top speed); chipmunk always runs all 10.
/// Over 200 seeds of the jammed calibration pair (group-nc on stop), 1e-4, 1e-5 and 1e-6
/// give means within 100 points of each other (standard error of each: 52).
pub const CONVERGED: f64 = 1e-4;

/// A body in the solve: velocity, spin and a counter of its velocity changes (a constraint
/// whose bodies did not change since it was last solved would apply nothing). The bodies
/// live in [`Physics`] for a whole tick, so a sub-step neither copies them in nor out.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Body {
    pub(crate) vx: f64,
    pub(crate) vy: f64,
    pub(crate) w: f64,
    version: u32,
}

impl Body {
    /// Exactly +0 velocity and spin (bit patterns, not values: a −0 is not at rest).
    #[inline]
    fn at_rest(&self) -> bool {
        (self.vx.to_bits() | self.vy.to_bits() | self.w.to_bits()) == 0
    }
}

/// One contact of a sub-step between bodies `a` and `b` (b = n: the static walls): normal
/// from a to b, offsets of the contact point from the centres along the normal, effective
/// masses, the approach speed the normal constraint still allows (the speculative gap over
/// dt), friction, the accumulated impulses and the body versions it last saw.
#[derive(Clone, Copy, Debug)]
struct Contact {
    key: u64,
    /// Position of the contact's source in this sub-step's scan: the index of the pair, or
    /// `pairs.len() + WALLS·i + k` for wall k of robot i. Increases along the contact list,
    /// so two sub-steps over the same pair list match their contacts in one merge walk.
    slot: u32,
    a: u32,
    b: u32,
    nx: f64,
    ny: f64,
    r1: f64,
    r2: f64,
    /// Inverse mass and inverse moment of body b (0 for the walls).
    inv_mb: f64,
    inv_ib: f64,
    n_mass: f64,
    t_mass: f64,
    allow: f64,
    mu: f64,
    jn: f64,
    jt: f64,
    seen_a: u32,
    seen_b: u32,
}

impl Contact {
    /// +0 impulses between bodies at rest: a solve of the contact is then exactly the
    /// identity (the relative velocity is ±0, the gap `allow` ≥ +0 never pulls, so both
    /// impulses stay +0 and every velocity change is +0 − ±0 = +0), so it is skipped.
    #[inline]
    fn at_rest(&self, a: &Body, b: &Body) -> bool {
        (self.jn.to_bits() | self.jt.to_bits()) == 0 && a.at_rest() && b.at_rest()
    }
}

/// A robot's drive: the control body's velocity and spin, the accumulated impulses of the
/// pivot and gear joints, and the body version the joints last saw.
#[derive(Clone, Copy, Debug, Default)]
struct Drive {
    tx: f64,
    ty: f64,
    tw: f64,
    /// All three targets are zero (the wheels are stopped).
    idle: bool,
    px: f64,
    py: f64,
    gear: f64,
    seen: u32,
}

impl Drive {
    /// A robot alone: no joint impulse to warm-start and, unless the body already goes at
    /// the targets, the one iteration in which its joints converge (the drive's force
    /// limit). From +0 impulses at the targets (a free robot once it got there, or one at
    /// rest with its wheels stopped) that iteration is exactly the identity: every impulse
    /// is +0 (+0 + c·(±0) = +0), so every velocity gets +0 added (and none is −0).
    #[inline]
    fn alone(&mut self, b: &mut Body, jmax: f64, tmax: f64) {
        (self.px, self.py, self.gear) = (0.0, 0.0, 0.0);
        if !(b.vx == self.tx && b.vy == self.ty && b.w == self.tw) {
            drive(b, self, jmax, tmax);
        }
    }

    /// Zero targets, +0 joint impulses and body `b` at rest: an iteration of the joints
    /// is then exactly the identity (every impulse and velocity change is +0, and
    /// +0 + ±0 = +0), so it is skipped.
    #[inline]
    fn at_rest(&self, b: &Body) -> bool {
        self.idle
            && (self.px.to_bits() | self.py.to_bits() | self.gear.to_bits()) == 0
            && b.at_rest()
    }
}

/// The solver's state across sub-steps and ticks: the bodies (within a tick), the joints'
/// accumulated impulses (warm start, as `applyCachedImpulse`) and the previous sub-step's
/// contacts with their impulses.
#[derive(Debug, Default)]
pub(crate) struct Physics {
    /// Per robot, then the ground (index n: infinite mass, never moves, version 0).
    bodies: Vec<Body>,
    drive: Vec<Drive>,
    contacts: Vec<Contact>,
    /// The previous sub-step's contacts (their final impulses), in scan order.
    prev: Vec<Contact>,
    /// Robots with a contact in this sub-step, in index order.
    active: Vec<u32>,
    /// Contact candidates found by the projection ([`crate::World`]'s `project`).
    pub(crate) cand: Candidates,
    /// Per robot, whether it sleeps through this tick ([`Physics::doze`]).
    pub(crate) asleep: Vec<bool>,
    /// Scratch of [`Physics::doze`]: the pairs of two robots that may sleep.
    drowsy: Vec<(u32, u32)>,
    /// Tests only: no group ever sleeps, so a run can be compared bit for bit with the
    /// plain solve.
    #[cfg(test)]
    pub(crate) insomnia: bool,
}

/// Contact candidates, as found by the first projection pass of a sub-step: the pairs
/// (indices) whose centres are closer than [`contact_reach`] and the robots whose centres
/// lie beyond [`rim_radius`], in scan order. `valid` only when that pass moved nothing, so
/// they were found at the poses the solve sees; the solve consumes them.
#[derive(Debug, Default)]
pub(crate) struct Candidates {
    pub(crate) pairs: Vec<u32>,
    pub(crate) rim: Vec<u32>,
    pub(crate) valid: bool,
    /// Collect in the next projection (its previous first pass moved nothing).
    pub(crate) collect: bool,
}

/// A pair's centre offset from robot a to robot b (a < b) and its square length.
#[derive(Clone, Copy, Debug)]
struct PairOffset {
    a: u32,
    b: u32,
    dx: f64,
    dy: f64,
    d2: f64,
}

/// Centre distance below which a pair gets a contact (the speculative `margin` of gap).
#[inline]
pub(crate) fn contact_reach(margin: f64) -> f64 {
    2.0 * ROBOT_RADIUS + margin
}

/// Centre radius (of the arena's centre apothem `ca`) within which no wall is within
/// `margin` of a robot, whatever its direction.
#[inline]
pub(crate) fn rim_radius(ca: f64, margin: f64) -> f64 {
    ca - margin
}

impl Physics {
    pub(crate) fn new(n: usize) -> Physics {
        Physics {
            bodies: vec![Body::default(); n + 1],
            drive: vec![Drive::default(); n],
            ..Physics::default()
        }
    }

    /// The robots' bodies (index n, the ground, excluded): velocities and spins.
    #[inline]
    pub(crate) fn bodies(&self) -> &[Body] {
        &self.bodies[..self.drive.len()]
    }

    /// Take the robots' velocities at the start of a tick (the world's are the truth
    /// between ticks) and the tick's targets `(vx, vy, ω)` of their control bodies.
    /// `+ 0.0` turns a −0 that a caller wrote into `World::vx`/`vy` into +0 and changes no
    /// other value: the solver's skips of zero impulses rely on no velocity being −0
    /// (the simulator itself only ever adds to velocities that start at +0).
    pub(crate) fn load(&mut self, vx: &[f64], vy: &[f64], targets: &[(f64, f64, f64)]) {
        let robots = self.bodies.iter_mut().zip(self.drive.iter_mut());
        for ((b, d), ((&vx, &vy), &t)) in robots.zip(vx.iter().zip(vy).zip(targets)) {
            (b.vx, b.vy) = (vx + 0.0, vy + 0.0);
            (d.tx, d.ty, d.tw) = t;
            d.idle = d.tx == 0.0 && d.ty == 0.0 && d.tw == 0.0;
        }
    }

    /// Mark the robots that sleep through this tick ([`Physics::asleep`]): the groups,
    /// connected by `pairs`, in which every robot is at rest with its wheels stopped and
    /// zero joint impulses, within the `rim` radius, no pair of them overlaps and every
    /// contact they had at the end of the last tick has zero impulses. Such a group is a
    /// fixed point of a sub-step: the move adds +0, the projection finds nothing to fix,
    /// and no constraint links it to another robot; its joints and contacts only ever add
    /// ±0 to its bodies, so leaving its pairs out of the projection and the solve changes
    /// no bit until `pairs` is rebuilt.
    ///
    /// Zero, not +0: a body's velocity is never −0 (it starts at +0 and only ever has
    /// values added or subtracted, and in round-to-nearest x ± y is −0 only if x is), so
    /// adding ±0 leaves it unchanged, and an impulse's zero sign reaches nothing else (a
    /// nonzero change overwrites it, and the normal impulse is clamped to +0). Dropping a
    /// sleeping contact, which would keep a zero impulse of either sign, is then exact as
    /// well. True when any pair is asleep. (The tests are negated so that a NaN wakes.)
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    pub(crate) fn doze(&mut self, x: &[f64], y: &[f64], pairs: &[(u32, u32)], rim: f64) -> bool {
        #[cfg(test)]
        if self.insomnia {
            return false;
        }
        let n = x.len();
        // Of length n (as `asleep` below), so that one bounds check covers them all.
        let y = &y[..n];
        // First the robots alone (most ticks of a moving swarm end here).
        let asleep = &mut self.asleep;
        asleep.clear();
        let robots = self.bodies.iter().zip(&self.drive);
        asleep.extend(robots.zip(x.iter().zip(y)).map(|((b, d), (&xi, &yi))| {
            let still = d.idle
                && d.px == 0.0
                && d.py == 0.0
                && d.gear == 0.0
                && b.vx == 0.0
                && b.vy == 0.0
                && b.w == 0.0;
            still && xi * xi + yi * yi <= rim * rim
        }));
        if !asleep.iter().any(|&a| a) {
            return false;
        }
        let asleep = &mut asleep[..n];
        for c in &self.contacts {
            if !(c.jn == 0.0 && c.jt == 0.0) {
                asleep[c.a as usize] = false;
                if let Some(b) = asleep.get_mut(c.b as usize) {
                    *b = false;
                }
            }
        }
        // A robot awake wakes its pair partners, until no pair links an awake robot to a
        // sleeping one: what sleeps then are the groups wholly at rest. The pairs of two
        // robots awake need no second look.
        let min_d = 2.0 * ROBOT_RADIUS;
        let drowsy = &mut self.drowsy;
        drowsy.clear();
        for &(i, j) in pairs {
            let (a, b) = (i as usize, j as usize);
            let (dx, dy) = (x[b] - x[a], y[b] - y[a]);
            if !(dx * dx + dy * dy >= min_d * min_d) || asleep[a] != asleep[b] {
                (asleep[a], asleep[b]) = (false, false);
            } else if asleep[a] {
                drowsy.push((i, j));
            }
        }
        let mut woke = true;
        while woke {
            woke = false;
            for &(i, j) in drowsy.iter() {
                let (i, j) = (i as usize, j as usize);
                if asleep[i] != asleep[j] {
                    (asleep[i], asleep[j]) = (false, false);
                    woke = true;
                }
            }
        }
        pairs.iter().any(|&(i, _)| asleep[i as usize])
    }

    /// Give the robots' velocities back at the end of a tick.
    pub(crate) fn store(&self, vx: &mut [f64], vy: &mut [f64]) {
        for (b, (vx, vy)) in self.bodies.iter().zip(vx.iter_mut().zip(vy)) {
            (*vx, *vy) = (b.vx, b.vy);
        }
    }

    /// The velocity solve of one sub-step at the current (valid) poses: joints towards the
    /// tick's targets ([`Physics::load`]) and the contacts of `pairs` and the walls (`ca`:
    /// the centres' apothem). A contact is built when the gap is below `margin`
    /// (speculative: its normal constraint lets the gap close within dt but not invert).
    /// `same_pairs`: `pairs` is the list of the previous sub-step, so contacts are matched
    /// by slot, not by key.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn solve(
        &mut self,
        x: &[f64],
        y: &[f64],
        pairs: &[(u32, u32)],
        same_pairs: bool,
        ca: f64,
        dt: f64,
        margin: f64,
    ) {
        let n = x.len();
        std::mem::swap(&mut self.prev, &mut self.contacts);
        self.find_contacts(x, y, pairs, ca, dt, margin);
        let jmax = MAX_FORCE * dt;
        let tmax = MAX_TORQUE * dt;
        if self.contacts.is_empty() {
            // Every robot alone; nothing to warm-start next time.
            for (b, d) in self.bodies[..n].iter_mut().zip(self.drive.iter_mut()) {
                d.alone(b, jmax, tmax);
            }
            return;
        }
        // Version 1 marks the robots in contact (the ground, marked with them to spare a
        // test per contact, is reset to 0); nothing else reads the versions of the
        // others, whose drive is solved once below.
        for b in &mut self.bodies[..n] {
            b.version = 0;
        }
        for c in &self.contacts {
            self.bodies[c.a as usize].version = 1;
            self.bodies[c.b as usize].version = 1;
        }
        self.bodies[n].version = 0;
        self.warm_start(same_pairs);
        self.active.clear();
        let mut resting = false;
        let robots = self.bodies[..n].iter_mut().zip(self.drive.iter_mut());
        for (i, (b, d)) in robots.enumerate() {
            if b.version == 1 {
                b.vx += d.px / MASS;
                b.vy += d.py / MASS;
                b.w += d.gear / MOMENT;
                d.seen = 0;
                resting |= b.at_rest();
                self.active.push(i as u32);
            } else {
                d.alone(b, jmax, tmax);
            }
        }
        // Look for constraints at rest only where a body in contact is (in a jam none is,
        // and the tests would be wasted).
        if resting {
            self.iterate::<true>(jmax, tmax);
        } else {
            self.iterate::<false>(jmax, tmax);
        }
    }

    /// Warm start: a contact that existed in the previous sub-step starts from its
    /// accumulated impulses (a first contact does not, `cpArbiterApplyCachedImpulse`),
    /// applied in contact order. Over the same pair list both contact lists are in slot
    /// order, so one merge walk finds them; otherwise the previous ones are sorted by key.
    fn warm_start(&mut self, same_pairs: bool) {
        let bodies = &mut self.bodies;
        if same_pairs {
            let mut k = 0;
            for c in &mut self.contacts {
                while k < self.prev.len() && self.prev[k].slot < c.slot {
                    k += 1;
                }
                if k < self.prev.len() && self.prev[k].slot == c.slot {
                    (c.jn, c.jt) = (self.prev[k].jn, self.prev[k].jt);
                    apply(bodies, c, c.jn, c.jt);
                }
            }
        } else {
            self.prev.sort_unstable_by_key(|e| e.key);
            for c in &mut self.contacts {
                if let Ok(p) = self.prev.binary_search_by_key(&c.key, |e| e.key) {
                    (c.jn, c.jt) = (self.prev[p].jn, self.prev[p].jt);
                    apply(bodies, c, c.jn, c.jt);
                }
            }
        }
    }

    /// The contacts of this sub-step: pairs and walls whose gap is below `margin`. When
    /// the projection's first pass moved nothing, it already found the candidates
    /// ([`Candidates`]) at these very poses, so only they are looked at.
    fn find_contacts(
        &mut self,
        x: &[f64],
        y: &[f64],
        pairs: &[(u32, u32)],
        ca: f64,
        dt: f64,
        margin: f64,
    ) {
        let n = x.len();
        // Of length n, so that one bounds check covers both.
        let y = &y[..n];
        let reach = contact_reach(margin);
        self.contacts.clear();
        let mut cand = std::mem::take(&mut self.cand);
        if cand.valid {
            for &p in &cand.pairs {
                let o = Self::pair_offset(x, y, pairs, p as usize);
                self.pair_contact(o, p as usize, dt);
            }
            for &i in &cand.rim {
                self.wall_contacts(
                    x[i as usize],
                    y[i as usize],
                    i as usize,
                    n,
                    pairs.len(),
                    ca,
                    dt,
                    margin,
                );
            }
        } else {
            for p in 0..pairs.len() {
                let o = Self::pair_offset(x, y, pairs, p);
                if o.d2 < reach * reach {
                    self.pair_contact(o, p, dt);
                }
            }
            let quick = rim_radius(ca, margin);
            for i in 0..n {
                let (px, py) = (x[i], y[i]);
                if px * px + py * py <= quick * quick {
                    continue;
                }
                self.wall_contacts(px, py, i, n, pairs.len(), ca, dt, margin);
            }
        }
        cand.valid = false;
        self.cand = cand;
    }

    /// Pair `p`'s centre offset (lower index to higher) and squared distance.
    #[inline(always)]
    fn pair_offset(x: &[f64], y: &[f64], pairs: &[(u32, u32)], p: usize) -> PairOffset {
        let (i, j) = pairs[p];
        let (a, b) = if i < j { (i, j) } else { (j, i) };
        let (ia, ib) = (a as usize, b as usize);
        let dx = x[ib] - x[ia];
        let dy = y[ib] - y[ia];
        PairOffset {
            a,
            b,
            dx,
            dy,
            d2: dx * dx + dy * dy,
        }
    }

    /// The contact of pair `p`, whose gap is below the speculative margin.
    fn pair_contact(&mut self, o: PairOffset, p: usize, dt: f64) {
        let min_d = 2.0 * ROBOT_RADIUS;
        let PairOffset { a, b, dx, dy, d2 } = o;
        let d = d2.sqrt();
        let (nx, ny) = if d > 0.0 {
            (dx / d, dy / d)
        } else {
            (1.0, 0.0)
        };
        // Contact point halfway between the centres (equal radii): r1 = −r2 = d/2.
        let r = 0.5 * d;
        self.contacts.push(Contact {
            key: (u64::from(a) << 32) | u64::from(b),
            slot: p as u32,
            a,
            b,
            nx,
            ny,
            r1: r,
            r2: -r,
            inv_mb: 1.0 / MASS,
            inv_ib: 1.0 / MOMENT,
            n_mass: 0.5 * MASS,
            t_mass: 1.0 / (2.0 / MASS + 2.0 * r * r / MOMENT),
            allow: (d - min_d).max(0.0) / dt,
            mu: ROBOT_FRICTION,
            jn: 0.0,
            jt: 0.0,
            seen_a: 0,
            seen_b: 0,
        });
    }

    /// The contacts of robot `i` (centre `px`, `py`) with the walls within `margin`; `np`
    /// pairs come before the walls in slot order.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    fn wall_contacts(
        &mut self,
        px: f64,
        py: f64,
        i: usize,
        n: usize,
        np: usize,
        ca: f64,
        dt: f64,
        margin: f64,
    ) {
        for (k, &(nx, ny)) in WALL_NORMALS.iter().enumerate() {
            let s = px * nx + py * ny - ca; // > 0: past the wall
            if s <= -margin {
                continue;
            }
            // Contact point on the rim towards the wall, moved by half any penetration
            // as in chipmunk's circle–polygon contact.
            let r = ROBOT_RADIUS - 0.5 * s.max(0.0);
            self.contacts.push(Contact {
                key: (u64::from(i as u32) << 32) | (u64::from(u32::MAX) - k as u64),
                slot: (np + WALLS * i + k) as u32,
                a: i as u32,
                b: n as u32,
                nx,
                ny,
                r1: r,
                r2: 0.0,
                inv_mb: 0.0,
                inv_ib: 0.0,
                n_mass: MASS,
                t_mass: 1.0 / (1.0 / MASS + r * r / MOMENT),
                allow: (-s).max(0.0) / dt,
                mu: WALL_FRICTION,
                jn: 0.0,
                jt: 0.0,
                seen_a: 0,
                seen_b: 0,
            });
        }
    }

    /// [`SOLVER_ITERATIONS`] sequential-impulse iterations: every contact (normal, then
    /// Coulomb friction bounded by μ times the accumulated normal impulse), then the joints
    /// of the robots in contact. A constraint whose bodies did not change since its last
    /// solve is skipped (it would apply nothing), and the solve ends once an iteration
    /// changes nothing by more than [`CONVERGED`].
    /// `REST`: skip the constraints at rest ([`Contact::at_rest`], [`Drive::at_rest`]).
    fn iterate<const REST: bool>(&mut self, jmax: f64, tmax: f64) {
        // One body per drive and the ground: a drive's bounds check covers its body.
        let drives = &mut self.drive[..];
        let bodies = &mut self.bodies[..=drives.len()];
        for _ in 0..SOLVER_ITERATIONS {
            let mut any = false;
            for c in &mut self.contacts {
                let (a, b) = (c.a as usize, c.b as usize);
                let (ba, bb) = (&bodies[a], &bodies[b]);
                if ba.version == c.seen_a && bb.version == c.seen_b {
                    continue;
                }
                let (ba, bb) = (*ba, *bb);
                if REST && c.at_rest(&ba, &bb) {
                    (c.seen_a, c.seen_b) = (ba.version, bb.version);
                    continue;
                }
                let (tx, ty) = (-c.ny, c.nx);
                // Relative velocity of the contact points, b minus a; the offsets are along
                // n, so ω × r is along the tangent.
                let spin = bb.w * c.r2 - ba.w * c.r1;
                let rvx = bb.vx - ba.vx + tx * spin;
                let rvy = bb.vy - ba.vy + ty * spin;
                let vn = rvx * c.nx + rvy * c.ny;
                let vt = rvx * tx + rvy * ty;
                let (jn_old, jt_old) = (c.jn, c.jt);
                let jn = jn_old - (vn + c.allow) * c.n_mass;
                c.jn = if jn > 0.0 { jn } else { 0.0 };
                let jt_max = c.mu * c.jn;
                c.jt = within(jt_old - vt * c.t_mass, jt_max);
                let (djn, djt) = (c.jn - jn_old, c.jt - jt_old);
                apply(bodies, c, djn, djt);
                if djn.abs() > CONVERGED || djt.abs() > CONVERGED {
                    any = true;
                    bodies[a].version += 1;
                    if c.inv_mb > 0.0 {
                        bodies[b].version += 1;
                    }
                }
                c.seen_a = bodies[a].version;
                c.seen_b = bodies[b].version;
            }
            for &i in &self.active {
                let d = &mut drives[i as usize];
                let b = &mut bodies[i as usize];
                if d.seen == b.version {
                    continue;
                }
                if REST && d.at_rest(b) {
                    d.seen = b.version;
                    continue;
                }
                if drive(b, d, jmax, tmax) > CONVERGED {
                    any = true;
                    b.version += 1;
                }
                d.seen = b.version;
            }
            if !any {
                break;
            }
        }
    }
}

/// One iteration of a robot's pivot joint (force-limited: its accumulated impulse is
/// clamped to `jmax` in length) and gear joint (clamped to `tmax`), both pure velocity
/// constraints towards the control body; returns the largest impulse change.
#[inline]
fn drive(b: &mut Body, d: &mut Drive, jmax: f64, tmax: f64) -> f64 {
    let (ox, oy) = (d.px, d.py);
    let (mut jx, mut jy) = (ox + MASS * (d.tx - b.vx), oy + MASS * (d.ty - b.vy));
    let len2 = jx * jx + jy * jy;
    if len2 > jmax * jmax {
        let k = jmax / len2.sqrt();
        jx *= k;
        jy *= k;
    }
    b.vx += (jx - ox) / MASS;
    b.vy += (jy - oy) / MASS;
    (d.px, d.py) = (jx, jy);
    let og = d.gear;
    d.gear = within(og + MOMENT * (d.tw - b.w), tmax);
    b.w += (d.gear - og) / MOMENT;
    let (cx, cy, cg) = ((jx - ox).abs(), (jy - oy).abs(), (d.gear - og).abs());
    if cx > cy && cx > cg {
        cx
    } else if cy > cg {
        cy
    } else {
        cg
    }
}

/// `v` clamped to [−m, m] (m ≥ 0), without `f64::clamp`'s argument check.
#[inline]
fn within(v: f64, m: f64) -> f64 {
    if v > m {
        m
    } else if v < -m {
        -m
    } else {
        v
    }
}

/// Apply a contact impulse (normal `jn`, tangential `jt`) to body a (minus) and b (plus),
/// as chipmunk's `apply_impulses`; the offsets lie along n, so r × J = r·jt. A zero
/// impulse (most warm starts and solves: the speculative contacts that do not touch) is
/// skipped: it would only add ±0 to velocities that are never −0, which changes no bit.
#[inline]
fn apply(bodies: &mut [Body], c: &Contact, jn: f64, jt: f64) {
    if jn == 0.0 && jt == 0.0 {
        return;
    }
    let (tx, ty) = (-c.ny, c.nx);
    let jx = c.nx * jn + tx * jt;
    let jy = c.ny * jn + ty * jt;
    let a = &mut bodies[c.a as usize];
    a.vx -= jx / MASS;
    a.vy -= jy / MASS;
    a.w -= c.r1 * jt / MOMENT;
    let b = &mut bodies[c.b as usize];
    b.vx += jx * c.inv_mb;
    b.vy += jy * c.inv_mb;
    b.w += c.r2 * jt * c.inv_ib;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arena::{Arena, CENTRE_APOTHEM};
    use crate::noise::NoiseModel;
    use crate::World;
    use bt_runtime::Actuators;
    use std::f64::consts::PI;

    fn grey(_: f64, _: f64) -> f64 {
        crate::mission::GREY
    }

    /// One tick with per-robot wheel speeds (cm/s).
    fn tick(w: &mut World, wheels: &[(f64, f64)]) {
        let a: Vec<Actuators> = wheels
            .iter()
            .map(|&(l, r)| Actuators {
                left_cm_s: l,
                right_cm_s: r,
                signal: 0,
            })
            .collect();
        w.act(&a);
        w.integrate_and_collide();
        w.sense(0, &grey);
    }

    fn world(poses: &[(f64, f64, f64)]) -> World {
        World::new(Arena::standard(), NoiseModel::none(), 1, poses)
    }

    #[test]
    fn a_negative_zero_velocity_written_by_a_caller_comes_back_positive() {
        // The zero-impulse skips assume no velocity is −0; `load` makes it so whatever a
        // caller wrote. A free robot and one pushed against another, wheels stopped.
        let mut w = world(&[(0.0, 0.0, 0.0), (0.5, 0.0, 0.0), (0.57, 0.0, PI)]);
        for v in w.truth.vx.iter_mut().chain(w.truth.vy.iter_mut()) {
            *v = -0.0;
        }
        tick(&mut w, &[(0.0, 0.0); 3]);
        for v in w.truth.vx.iter().chain(w.truth.vy.iter()) {
            assert_eq!(v.to_bits(), 0, "velocity {v:?} is not +0");
        }
    }

    #[test]
    fn the_constants_are_dynamics2d_s() {
        assert!((MOMENT - 0.00098).abs() < 1e-15);
        assert!((MAX_ACCEL - 3.75).abs() < 1e-12);
        // The gear joint reaches the fastest turn the wheels ask (24 cm/s apart) within
        // one sub-step.
        const { assert!(MAX_TORQUE * TICK / SUBSTEPS as f64 / MOMENT > 0.24 / 0.053) };
    }

    #[test]
    fn constraints_at_rest_change_no_bit() {
        // The premise of skipping them: solved anyway, a drive and a contact at rest leave
        // every velocity and impulse +0, whatever the signs of the zero targets.
        let (dt, margin) = (TICK / SUBSTEPS as f64, 0.005);
        let mut p = Physics::new(2);
        p.load(&[0.0; 2], &[0.0; 2], &[(0.0, -0.0, 0.0), (-0.0, 0.0, -0.0)]);
        // 1 mm apart, and robot 1 touching the wall x = CENTRE_APOTHEM.
        let x = [CENTRE_APOTHEM - 0.071, CENTRE_APOTHEM];
        p.find_contacts(&x, &[0.0, 0.0], &[(1, 0)], CENTRE_APOTHEM, dt, margin);
        assert_eq!(p.contacts.len(), 2, "a pair and a wall contact");
        for i in 0..2 {
            p.bodies[i].version = 1;
            assert!(p.drive[i].at_rest(&p.bodies[i]));
        }
        for c in &p.contacts {
            assert!(c.at_rest(&p.bodies[c.a as usize], &p.bodies[c.b as usize]));
        }
        p.active = vec![0, 1];
        p.iterate::<false>(MAX_FORCE * dt, MAX_TORQUE * dt);
        for (b, d) in p.bodies.iter().zip(&p.drive) {
            assert_eq!(
                [b.vx, b.vy, b.w, d.px, d.py, d.gear].map(f64::to_bits),
                [0; 6]
            );
        }
        for c in &p.contacts {
            assert_eq!([c.jn, c.jt].map(f64::to_bits), [0; 2]);
        }
        let g = p.bodies[2];
        assert_eq!(
            [g.vx, g.vy, g.w].map(f64::to_bits),
            [0; 3],
            "the ground never moves"
        );
    }

    #[test]
    fn only_groups_wholly_at_rest_fall_asleep() {
        let (dt, margin) = (TICK / SUBSTEPS as f64, 0.005);
        let rim = rim_radius(CENTRE_APOTHEM, margin);
        // Robots 0 and 1 stand 0.5 mm apart, 2 drives far away, 3 stands alone.
        let x = [0.0, 0.0705, 0.5, -0.5];
        let y = [0.0; 4];
        let idle = (0.0, -0.0, 0.0);
        let targets = [idle, idle, (0.1, 0.0, 0.0), idle];
        let mut p = Physics::new(4);
        p.load(&[0.0; 4], &[0.0; 4], &targets);
        assert!(p.doze(&x, &y, &[(0, 1)], rim));
        assert_eq!(p.asleep, [true, true, false, true]);
        // A contact left with a zero impulse of either sign keeps them asleep; one with
        // an impulse, a pair with the driving robot or an overlap wakes the group.
        p.find_contacts(&x, &y, &[(0, 1)], CENTRE_APOTHEM, dt, margin);
        assert_eq!(p.contacts.len(), 1);
        p.contacts[0].jt = -0.0;
        assert!(p.doze(&x, &y, &[(0, 1)], rim));
        p.contacts[0].jn = 1e-9;
        assert!(!p.doze(&x, &y, &[(0, 1)], rim));
        assert_eq!(p.asleep, [false, false, false, true]);
        p.contacts.clear();
        assert!(!p.doze(&x, &y, &[(0, 1), (1, 2)], rim));
        assert!(!p.doze(&[0.0, 0.0695, 0.5, -0.5], &y, &[(0, 1)], rim));
        // Nor does a group at the wall sleep.
        let at_wall = [CENTRE_APOTHEM - 0.0705, CENTRE_APOTHEM, 0.5, -0.5];
        assert!(!p.doze(&at_wall, &y, &[(0, 1)], rim));
    }

    #[test]
    fn a_sleeping_group_stays_put_while_another_robot_drives() {
        // Two robots touching stand still while a third drives past; the standing pair
        // keeps every bit of its poses, and a robot that drives into it wakes it up.
        let mut w = world(&[(0.0, 0.0, 0.0), (0.0705, 0.0, 0.0), (-0.4, 0.3, 0.0)]);
        for _ in 0..20 {
            tick(&mut w, &[(0.0, 0.0), (0.0, 0.0), (12.0, 12.0)]);
        }
        assert_eq!(
            (w.truth.x[0], w.truth.y[0], w.truth.x[1], w.truth.y[1]),
            (0.0, 0.0, 0.0705, 0.0)
        );
        assert!(w.truth.x[2] > -0.2);
        let mut w = world(&[(0.0, 0.0, 0.0), (0.0705, 0.0, 0.0), (-0.2, 0.0, 0.0)]);
        for _ in 0..30 {
            tick(&mut w, &[(0.0, 0.0), (0.0, 0.0), (12.0, 12.0)]);
            assert!(w.valid());
        }
        // The impact moves both (their joints, 3 N together, then hold the 1.5 N push).
        assert!(
            w.truth.x[0] > 1e-3 && w.truth.x[1] > 0.0705 + 5e-4,
            "pushed: {:?}",
            w.truth.x
        );
    }

    #[test]
    fn sleeping_groups_change_no_bit() {
        // A resting pair, a resting cluster of four against which a robot drives, a robot
        // that drives into the resting pair, and two that start and stop at staggered
        // ticks: every pose and velocity must be the same bits with and without sleep.
        let poses = [
            (0.0, 0.0, 0.0),
            (0.0705, 0.0, 0.0),
            (-0.3, 0.0, 0.0),
            (0.5, 0.5, 0.0),
            (0.5705, 0.5, 0.0),
            (0.5, 0.5705, 0.0),
            (0.5705, 0.5705, 0.0),
            (0.3, 0.5, 0.0),
            (-0.5, -0.5, 1.0),
            (-0.5, -0.4, 2.0),
        ];
        let wheels = |t: usize| -> Vec<(f64, f64)> {
            let go = |on: bool| if on { (12.0, 12.0) } else { (0.0, 0.0) };
            vec![
                (0.0, 0.0),
                (0.0, 0.0),
                go(t < 60),
                (0.0, 0.0),
                (0.0, 0.0),
                (0.0, 0.0),
                (0.0, 0.0),
                go(t % 40 < 25),
                go(t % 30 < 10),
                (-12.0 * f64::from(u8::from(t % 20 < 5)), 12.0),
            ]
        };
        let (mut a, mut b) = (world(&poses), world(&poses));
        b.contacts.phys.insomnia = true;
        let mut slept = 0;
        for t in 0..200 {
            tick(&mut a, &wheels(t));
            tick(&mut b, &wheels(t));
            slept += usize::from(a.contacts.phys.asleep.iter().any(|&s| s));
            let bits = |w: &World| -> Vec<u64> {
                [
                    &w.truth.x,
                    &w.truth.y,
                    &w.truth.theta,
                    &w.truth.vx,
                    &w.truth.vy,
                ]
                .iter()
                .flat_map(|v| v.iter().map(|f| f.to_bits()))
                .collect()
            };
            assert_eq!(bits(&a), bits(&b), "tick {t}");
            assert!(a.valid());
        }
        assert!(slept > 50, "groups slept in only {slept} ticks");
    }

    #[test]
    fn a_robot_pushes_a_standing_one_at_half_speed() {
        // A hits B at 12 cm/s; B's wheels are stopped (its joint holds it with 1.5 N). The
        // inelastic impact shares the momentum, then both joints saturate with opposite
        // impulses, so the pair keeps half the impact speed.
        let mut w = world(&[(0.0, 0.0, 0.0), (0.1, 0.0, 0.0)]);
        for _ in 0..5 {
            tick(&mut w, &[(12.0, 12.0), (0.0, 0.0)]);
        }
        let (xa, xb) = (w.truth.x[0], w.truth.x[1]);
        for _ in 0..10 {
            tick(&mut w, &[(12.0, 12.0), (0.0, 0.0)]);
            assert!(w.valid());
        }
        let (da, db) = (w.truth.x[0] - xa, w.truth.x[1] - xb);
        assert!((da - 0.06).abs() < 0.003, "A moved {da} m in 1 s");
        assert!((db - da).abs() < 1e-4, "B moved {db} m, A {da} m");
        assert!(
            (w.truth.x[1] - w.truth.x[0] - 2.0 * ROBOT_RADIUS).abs() < 1e-4,
            "in contact"
        );
        assert!(w.truth.y[0].abs() < 1e-12 && w.truth.y[1].abs() < 1e-12);
    }

    #[test]
    fn a_spinning_robot_drags_the_one_that_presses_on_it() {
        // A presses on B (+x); B spins counter-clockwise in place, so its rim at the
        // contact moves towards −y: friction drags A's front towards −y and B towards +y.
        let mut w = world(&[(0.0, 0.0, 0.0), (0.0705, 0.0, 0.0)]);
        for _ in 0..10 {
            tick(&mut w, &[(12.0, 12.0), (-12.0, 12.0)]);
            assert!(w.valid());
        }
        assert!(
            w.truth.y[0] < -1e-3,
            "A dragged sideways: y = {}",
            w.truth.y[0]
        );
        assert!(
            w.truth.y[1] > 1e-3,
            "B pushed the other way: y = {}",
            w.truth.y[1]
        );
        // Without a normal force there is no friction: B spinning next to a robot that
        // does not press on it leaves that robot where it is.
        let mut w = world(&[(0.0, 0.0, 0.0), (0.0705, 0.0, 0.0)]);
        for _ in 0..10 {
            tick(&mut w, &[(0.0, 0.0), (-12.0, 12.0)]);
        }
        assert_eq!((w.truth.x[0], w.truth.y[0]), (0.0, 0.0));
    }

    #[test]
    fn a_robot_slides_along_a_wall_it_drives_into() {
        // Heading 45° into the wall x = CENTRE_APOTHEM: the wall stops the normal part and
        // its low friction (μ = 0.07) lets the robot slide on at most of the tangential part.
        let mut w = world(&[(CENTRE_APOTHEM - 0.02, 0.0, PI / 4.0)]);
        for _ in 0..10 {
            tick(&mut w, &[(12.0, 12.0)]);
        }
        let y0 = w.truth.y[0];
        for _ in 0..5 {
            tick(&mut w, &[(12.0, 12.0)]);
            assert!(w.arena.wall_excess(w.truth.x[0], w.truth.y[0]) <= OVERLAP_TOL);
        }
        let vt = (w.truth.y[0] - y0) / 0.5;
        let free = 0.12 * (PI / 4.0).sin();
        assert!(vt > 0.7 * free && vt <= free + 1e-9, "slides at {vt} m/s");
        assert!((w.truth.x[0] - CENTRE_APOTHEM).abs() < 1e-4);
    }

    #[test]
    fn a_dense_jam_never_overlaps() {
        // 19 robots packed 1 mm apart in a hexagon near the wall, all driving towards the
        // wall at full speed while turning: the solver's residuals are projected away.
        let mut poses = Vec::new();
        let s = 2.0 * ROBOT_RADIUS + 0.001;
        for q in -2i32..=2 {
            for r in -2i32..=2 {
                if (q + r).abs() > 2 {
                    continue;
                }
                let x = 0.9 + s * (q as f64 + 0.5 * r as f64);
                let y = s * 0.75f64.sqrt() * r as f64;
                poses.push((x, y, 0.3 * q as f64));
            }
        }
        let mut w = world(&poses);
        assert!(w.valid());
        let wheels: Vec<(f64, f64)> = (0..poses.len())
            .map(|i| {
                if i % 3 == 0 {
                    (12.0, 8.0)
                } else {
                    (12.0, 12.0)
                }
            })
            .collect();
        for t in 0..300 {
            tick(&mut w, &wheels);
            assert!(w.valid(), "overlap at tick {t}");
        }
    }
}
