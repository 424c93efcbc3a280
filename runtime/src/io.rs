//! The robot's control interface: what a controller may read and write each tick.
//!
//! This is the boundary between the world (`swarm-sim`, the truth) and the robot
//! (`bt-runtime`, its view), as ARGoS separates entities from the control interface. The
//! simulator fills a [`RawSensors`] per robot per tick (noise already applied, as a real
//! sensor would deliver it) and reads back [`Actuators`]. Everything the reference model
//! derives from raw readings (aggregated proximity, the 5-tick ground filter, the 11-tick
//! message buffer, the neighbour count) happens in the runtime.

/// Number of proximity sensors on an e-puck.
pub const PROXIMITY_SENSORS: usize = 8;
/// Number of ground sensors.
pub const GROUND_SENSORS: usize = 3;

/// One range-and-bearing packet received this tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RabPacket {
    /// The sender's robot id (byte 0 of the payload).
    pub sender: u16,
    /// Range in cm as reported by the e-puck RAB: centre distance in cm minus 7.
    pub range_cm: f64,
    /// Bearing of the sender in the receiver's frame, radians in (−π, π], CCW positive.
    pub bearing: f64,
    /// The signal the sender emitted during its last tick (0 = none, 1..=6).
    pub signal: u8,
}

/// Raw sensor readings of one robot for one tick.
#[derive(Clone, Debug, Default)]
pub struct RawSensors {
    /// Proximity values in [0, 1], sensor i at ray angle 11.25° + 45°·i (robot frame, CCW).
    pub proximity: [f64; PROXIMITY_SENSORS],
    /// Ground values in [0, 1] (0 black, ~0.5 grey, 1 white) at offsets (3 cm, −0.9 cm),
    /// (3 cm, 0), (3 cm, +0.9 cm).
    pub ground: [f64; GROUND_SENSORS],
    /// Packets received this tick, after loss and occlusion.
    pub packets: Vec<RabPacket>,
}

/// What the controller sets for one tick.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Actuators {
    /// Left and right wheel speed in cm/s (before wheel noise).
    pub left_cm_s: f64,
    pub right_cm_s: f64,
    /// Signal broadcast with the next packet (0 = none, 1..=6).
    pub signal: u8,
}
