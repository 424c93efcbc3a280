//! The definition of sensing: what every robot's sensors read, computed plainly from the
//! truth ([`Swarm`]) with no memory of earlier ticks — proximity rays against every wall
//! and every other robot, the floor under each ground sensor, range and bearing from
//! every robot in range, lost by the counter-based draw and occluded by any other robot's
//! body. No grid, no memos, no masks, no blocker hints, no kept hits or floor colours.
//!
//! [`World::sense`](crate::World::sense) is the fast form of this definition and must give
//! its readings bit for bit: the tests run real runs (several trees, swarms below and
//! above the mask limit of 64 robots, both noise models) and compare the two at every
//! tick. The reference is quadratic in the swarm (cubic for occlusion): for tests only.

use crate::arena::{Arena, ROBOT_RADIUS};
use crate::noise::NoiseModel;
use crate::rng::{loss_threshold, pair_lost, stream, stream_key, Purpose};
use crate::world::{
    add_uniform, proximity_value, ray_disc, Swarm, GROUND_OFFSETS, PROX_ANGLES_DEG, PROX_RANGE,
    PROX_RING, RAB_RANGE,
};
use bt_runtime::{RabPacket, RawSensors};
use rand_chacha::ChaCha8Rng;

/// The sensing of one world by definition, with its own copy of the world's random
/// streams (sensor noise per robot, the message-loss key), which it advances as a world
/// does: call [`Reference::sense`] once per tick, with the tick's number.
pub struct Reference {
    arena: Arena,
    noise: NoiseModel,
    sensor: Vec<ChaCha8Rng>,
    loss_key: u64,
    loss_threshold: u64,
}

impl Reference {
    /// The reference of a world made by `World::new(arena, noise, seed, poses)` for
    /// `robots` robots.
    pub fn new(arena: Arena, noise: NoiseModel, seed: u64, robots: usize) -> Reference {
        Reference {
            arena,
            noise,
            sensor: (0..robots)
                .map(|i| stream(seed, Purpose::SensorNoise, i as u64))
                .collect(),
            loss_key: stream_key(seed, Purpose::RabLoss, 0),
            loss_threshold: loss_threshold(noise.rab_loss),
        }
    }

    /// Every robot's readings at tick `tick` (all sensors on) from the truth `s`.
    pub fn sense(
        &mut self,
        s: &Swarm,
        tick: u32,
        floor: &dyn Fn(f64, f64) -> f64,
    ) -> Vec<RawSensors> {
        let n = s.len();
        (0..n)
            .map(|i| {
                let (sn, c) = s.theta[i].sin_cos();
                let mut clean = [0.0; 11];
                for (k, a) in PROX_ANGLES_DEG.iter().enumerate() {
                    let (dc, ds) = (a.to_radians().cos(), a.to_radians().sin());
                    let (ux, uy) = (c * dc - sn * ds, sn * dc + c * ds);
                    let (ox, oy) = (s.x[i] + PROX_RING * ux, s.y[i] + PROX_RING * uy);
                    let mut best = f64::INFINITY;
                    for j in (0..n).filter(|&j| j != i) {
                        if let Some(t) =
                            ray_disc(ox, oy, ux, uy, s.x[j], s.y[j], ROBOT_RADIUS, PROX_RANGE)
                        {
                            best = best.min(t);
                        }
                    }
                    if let Some(t) = self.arena.ray_to_walls(ox, oy, ux, uy, PROX_RANGE) {
                        best = best.min(t);
                    }
                    clean[k] = proximity_value(best);
                }
                for (k, &(ox, oy)) in GROUND_OFFSETS.iter().enumerate() {
                    clean[8 + k] = floor(s.x[i] + c * ox - sn * oy, s.y[i] + sn * ox + c * oy);
                }
                let rng = &mut self.sensor[i];
                let mut out = RawSensors::default();
                for (p, &v) in out.proximity.iter_mut().zip(&clean[..8]) {
                    *p = add_uniform(v, self.noise.proximity, rng);
                }
                for (g, &v) in out.ground.iter_mut().zip(&clean[8..]) {
                    *g = add_uniform(v, self.noise.ground, rng);
                }
                out.packets = (0..n)
                    .filter(|&from| from != i)
                    .filter_map(|from| self.message(s, tick, from, i, sn, c))
                    .collect();
                out
            })
            .collect()
    }

    /// The packet robot `r` (heading sine and cosine `sn`, `c`) receives from robot `from`,
    /// if any: in range, not lost, not occluded by a third robot.
    fn message(
        &self,
        s: &Swarm,
        tick: u32,
        from: usize,
        r: usize,
        sn: f64,
        c: f64,
    ) -> Option<RabPacket> {
        let (dx, dy) = (s.x[from] - s.x[r], s.y[from] - s.y[r]);
        let d = (dx * dx + dy * dy).sqrt();
        if d >= RAB_RANGE {
            return None;
        }
        // One draw per unordered pair and tick, its halves the two directions (lower id
        // first).
        let (lo, hi) = (from.min(r) as u32, from.max(r) as u32);
        let (lo_to_hi, hi_to_lo) = pair_lost(self.loss_key, tick, lo, hi, self.loss_threshold);
        if if from < r { lo_to_hi } else { hi_to_lo } {
            return None;
        }
        // Another robot's disc meeting the open segment from the sender to the receiver.
        let (ex, ey) = (s.x[r] - s.x[from], s.y[r] - s.y[from]);
        let len2 = ex * ex + ey * ey;
        let blocked = (0..s.len()).any(|k| {
            let t = ((s.x[k] - s.x[from]) * ex + (s.y[k] - s.y[from]) * ey) / len2;
            let px = s.x[from] + t * ex - s.x[k];
            let py = s.y[from] + t * ey - s.y[k];
            t > 0.0 && t < 1.0 && px * px + py * py < ROBOT_RADIUS * ROBOT_RADIUS
        });
        if blocked {
            return None;
        }
        let (lx, ly) = (c * dx + sn * dy, -sn * dx + c * dy);
        Some(RabPacket {
            sender: from as u16,
            range_cm: 100.0 * d - 2.0 * 100.0 * ROBOT_RADIUS,
            bearing: ly.atan2(lx),
            signal: s.signal[from],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::{simulate, Observer, RunConfig, TreeController};
    use crate::{MissionKind, World};
    use bt_runtime::{Actuators, Interpreter, Profile, Program};

    /// Compares the world's readings with the definition's after every tick.
    struct Against {
        seed: u64,
        mission: MissionKind,
        reference: Option<Reference>,
        /// Ticks compared, proximity readings above zero, packets, robots that moved.
        ticks: u32,
        seen: usize,
        packets: usize,
    }

    /// A robot's readings as bits: the 11 values, then (sender, signal, range, bearing)
    /// per packet.
    type Bits = (Vec<u64>, Vec<(u16, u8, u64, u64)>);

    fn bits(r: &RawSensors) -> Bits {
        let values = r
            .proximity
            .iter()
            .chain(&r.ground)
            .map(|v| v.to_bits())
            .collect();
        let packets = r
            .packets
            .iter()
            .map(|p| {
                (
                    p.sender,
                    p.signal,
                    p.range_cm.to_bits(),
                    p.bearing.to_bits(),
                )
            })
            .collect();
        (values, packets)
    }

    impl Observer for Against {
        fn start(&mut self, w: &World) {
            self.reference = Some(Reference::new(w.arena, w.noise, self.seed, w.len()));
        }
        fn tick(&mut self, tick: u32, w: &World, _: &[Actuators], _: f64) {
            let mission = self.mission.mission();
            let floor = |x: f64, y: f64| mission.floor(x, y);
            let want = self
                .reference
                .as_mut()
                .expect("started")
                .sense(&w.truth, tick, &floor);
            for (i, (got, want)) in w.perception.sensors.iter().zip(&want).enumerate() {
                assert_eq!(bits(got), bits(want), "tick {tick}, robot {i}");
            }
            self.ticks += 1;
            self.seen += want
                .iter()
                .flat_map(|r| r.proximity)
                .filter(|&p| p > 0.1)
                .count();
            self.packets += want.iter().map(|r| r.packets.len()).sum::<usize>();
        }
    }

    fn example(name: &str) -> Program {
        let path = format!("{}/../examples/{name}.bt", env!("CARGO_MANIFEST_DIR"));
        let src = std::fs::read_to_string(&path).expect("example tree");
        let tree = bt_grammar::parse_and_check(&src).expect("valid example tree");
        Program::new(&tree, Profile::automode())
    }

    /// The cached sensing of real runs is the definition, bit for bit, at every tick:
    /// five example trees, swarms of 20 and 80 robots (neighbour masks up to 64, lists
    /// above), both noise models, both missions.
    #[test]
    fn cached_sensing_is_the_definition_over_real_runs() {
        let trees = [
            "marker-aggregation",
            "stop",
            "dispersion",
            "grouping-aggregation",
            "handshake",
        ];
        for (t, name) in trees.iter().enumerate() {
            let program = example(name);
            for robots in [20, 80] {
                for noise in [NoiseModel::design(), NoiseModel::pseudo_reality()] {
                    let mission = if t % 2 == 0 {
                        MissionKind::MarkerAggregation
                    } else {
                        MissionKind::Stop
                    };
                    let seed = 11 + t as u64;
                    let mut cfg = RunConfig::new(mission, seed);
                    cfg.robots = robots;
                    cfg.ticks = 400;
                    cfg.noise = noise;
                    let engine = Interpreter::new(program.clone());
                    let mut c = TreeController::new(&engine, seed, robots);
                    let mut check = Against {
                        seed,
                        mission,
                        reference: None,
                        ticks: 0,
                        seen: 0,
                        packets: 0,
                    };
                    simulate(&cfg, &mut c, &mut check).expect("placement");
                    assert_eq!(check.ticks, 400);
                    assert!(check.seen > 100, "{name}, {robots}: robots see each other");
                    assert!(check.packets > 1000, "{name}, {robots}: messages arrive");
                }
            }
        }
    }
}
