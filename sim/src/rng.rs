//! Random streams: one seed per run, split deterministically per robot and purpose.
//!
//! Every stream is a `ChaCha8Rng` seeded with SplitMix64(run seed, purpose, robot), so a
//! robot's wheel noise does not depend on how many proximity readings another robot drew,
//! and adding a purpose never shifts the others. Message loss is *counter-based* instead
//! (a hash of run seed, tick, sender and receiver): its outcome does not depend on the order
//! in which the neighbour grid visits the pairs, so the grid's layout can change without
//! changing a single bit of a run.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// SplitMix64's finaliser: a fast, well-mixed 64-bit hash.
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// What a stream is used for. The discriminant is part of the stream's key.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Purpose {
    /// Initial poses of the whole swarm.
    Placement = 1,
    /// Proximity and ground noise of one robot.
    SensorNoise = 2,
    /// Wheel noise of one robot.
    WheelNoise = 3,
    /// The controller's own stream (module draws), handed to `Robot::new`.
    Control = 4,
    /// Key of the counter-based message-loss hash.
    RabLoss = 5,
}

/// The 64-bit key of stream (seed, purpose, robot).
#[inline]
pub fn stream_key(seed: u64, purpose: Purpose, robot: u64) -> u64 {
    mix64(mix64(mix64(seed) ^ (purpose as u64).wrapping_mul(0xD6E8_FEB8_6659_FD93)) ^ robot)
}

/// The ChaCha8 stream (seed, purpose, robot).
pub fn stream(seed: u64, purpose: Purpose, robot: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(stream_key(seed, purpose, robot))
}

/// Counter-based Bernoulli(p) for one message: true when the packet from `sender` to
/// `receiver` in `tick` is dropped. `threshold` is `loss_threshold(p)`.
#[inline]
pub fn message_lost(key: u64, tick: u32, sender: u32, receiver: u32, threshold: u64) -> bool {
    let h = mix64(key ^ mix64(((tick as u64) << 32) ^ ((sender as u64) << 16) ^ receiver as u64));
    h < threshold
}

/// The hash threshold below which a message counts as lost, for drop probability `p`.
pub fn loss_threshold(p: f64) -> u64 {
    if p <= 0.0 {
        0
    } else if p >= 1.0 {
        u64::MAX
    } else {
        (p * 18_446_744_073_709_551_616.0) as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn streams_differ_by_purpose_and_robot() {
        let a: u64 = stream(7, Purpose::WheelNoise, 0).random();
        let b: u64 = stream(7, Purpose::WheelNoise, 1).random();
        let c: u64 = stream(7, Purpose::SensorNoise, 0).random();
        let a2: u64 = stream(7, Purpose::WheelNoise, 0).random();
        assert_eq!(a, a2);
        assert_ne!(a, b);
        assert_ne!(a, c);
    }

    #[test]
    fn message_loss_rate_matches_p() {
        let key = stream_key(3, Purpose::RabLoss, 0);
        let th = loss_threshold(0.85);
        let mut lost = 0u32;
        let n = 200_000u32;
        for i in 0..n {
            if message_lost(key, i / 400, (i / 20) % 20, i % 20, th) {
                lost += 1;
            }
        }
        let rate = lost as f64 / n as f64;
        assert!((rate - 0.85).abs() < 0.005, "rate {rate}");
        assert!(!message_lost(key, 1, 2, 3, loss_threshold(0.0)));
        assert!(message_lost(key, 1, 2, 3, loss_threshold(1.0)));
    }
}
