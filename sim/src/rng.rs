//! Random streams: one seed per run, split deterministically per robot and purpose.
//!
//! Every stream is a `ChaCha8Rng` seeded with SplitMix64(run seed, purpose, robot), so a
//! robot's wheel noise does not depend on how many proximity readings another robot drew,
//! and adding a purpose never shifts the others. Message loss is *counter-based* instead
//! (a hash of run seed, tick and the pair of robots): its outcome does not depend on the
//! order in which the neighbour grid visits the pairs, so the grid's layout can change
//! without changing a single bit of a run. One SplitMix64 hash decides both messages of a
//! pair: its low 32 bits the message from the lower id to the higher, its high 32 bits the
//! other. That is one mix per pair instead of two per directed pair, a quarter of the
//! hashing; the tests check the rates and the independence of the two directions and of
//! consecutive ticks.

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

/// Counter-based Bernoulli(p) for the two messages between robots `i < j` in `tick`:
/// `(i → j lost, j → i lost)`. `threshold` is `loss_threshold(p)`.
///
/// One SplitMix64 finaliser of (run key, tick, i, j) gives 64 well-mixed bits; each half
/// is a 32-bit uniform, compared with p·2³² (p is quantised to 2⁻³², far below any
/// measurable effect). Ids are below 2¹⁶ (packets carry `u16` senders), so the counter
/// (tick, i, j) is unique.
#[inline]
pub fn pair_lost(key: u64, tick: u32, i: u32, j: u32, threshold: u64) -> (bool, bool) {
    let counter = ((tick as u64) << 32) | (((i as u64) << 16) ^ j as u64);
    let h = mix64(key ^ counter);
    (
        u64::from(h as u32) < threshold,
        u64::from((h >> 32) as u32) < threshold,
    )
}

/// The 32-bit hash threshold below which a message counts as lost, for drop probability
/// `p`: 0 never drops, 2³² always does.
pub fn loss_threshold(p: f64) -> u64 {
    if p <= 0.0 {
        0
    } else if p >= 1.0 {
        1 << 32
    } else {
        (p * 4_294_967_296.0) as u64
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

    /// Both directions drop at rate p, independently of each other and of the previous
    /// tick, for the paper's 0.85 (design) and 0.90 (pseudo-reality).
    #[test]
    fn message_loss_rates_and_independence() {
        for (p, seed) in [(0.85, 3), (0.90, 4)] {
            let key = stream_key(seed, Purpose::RabLoss, 0);
            let th = loss_threshold(p);
            let (mut lost, mut both_kept, mut kept_twice, mut n) = (0u64, 0u64, 0u64, 0u64);
            for tick in 1..=500u32 {
                for i in 0..20u32 {
                    for j in i + 1..20 {
                        let (a, b) = pair_lost(key, tick, i, j, th);
                        let (a_next, _) = pair_lost(key, tick + 1, i, j, th);
                        lost += u64::from(a) + u64::from(b);
                        both_kept += u64::from(!a && !b);
                        kept_twice += u64::from(!a && !a_next);
                        n += 1;
                    }
                }
            }
            let n = n as f64;
            let rate = lost as f64 / (2.0 * n);
            // 190 000 messages: the standard error of the rate is below 0.001.
            assert!((rate - p).abs() < 0.004, "p {p}: rate {rate}");
            let q = (1.0 - p) * (1.0 - p);
            let both = both_kept as f64 / n;
            let twice = kept_twice as f64 / n;
            assert!(
                (both - q).abs() < 0.003,
                "p {p}: both kept {both}, want {q}"
            );
            assert!(
                (twice - q).abs() < 0.003,
                "p {p}: kept twice {twice}, want {q}"
            );
        }
        let key = stream_key(3, Purpose::RabLoss, 0);
        assert_eq!(pair_lost(key, 1, 2, 3, loss_threshold(0.0)), (false, false));
        assert_eq!(pair_lost(key, 1, 2, 3, loss_threshold(1.0)), (true, true));
    }
}
