//! Which sensors the simulator must deliver: sensing proportional to need.
//!
//! A tree whose reachable modules never read a sensor cannot tell whether the simulator
//! computed it, so the simulator may skip its geometry (ray casting, floor look-ups, the
//! range-and-bearing loss draws, occlusion tests and packets). The mask never changes a
//! result: every random draw lives in a stream of its own purpose, and the one stream two
//! sensors share (proximity and ground noise of a robot) is still advanced by the same
//! number of draws when only one of them is skipped. The compiler derives a finer mask from
//! the reachable modules (`bt_compiler::analysis::sensor_needs`); both read the catalogue's
//! table of what each module reads. [`Sensing::of_program`]
//! is the coarse one from all modules of a program.

use bt_grammar::catalogue::{ModuleId, Reads, CATALOGUE};
use bt_runtime::Program;

/// What the robots' sensors must deliver in a run (default: everything).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Sensing {
    /// The 8 proximity rays (exploration, grouping, isolation, meeting).
    pub proximity: bool,
    /// The 3 ground sensors (floor conditions).
    pub ground: bool,
    /// Range-and-bearing reception: loss draws, occlusion, packets (everything that reads
    /// messages or counts neighbours). Robots still emit; only reception is skipped.
    pub messages: bool,
}

impl Sensing {
    /// Every sensor: what a run needs when nothing is known about the controller.
    pub const ALL: Sensing = Sensing {
        proximity: true,
        ground: true,
        messages: true,
    };

    /// No sensor at all (scripted controllers that ignore their readings).
    pub const NONE: Sensing = Sensing {
        proximity: false,
        ground: false,
        messages: false,
    };

    /// From the three needs of the compiler's analysis: `messages` is needed for the
    /// message buffer and for the neighbour count, both computed from received packets.
    pub const fn new(proximity: bool, ground: bool, messages: bool, neighbour_count: bool) -> Self {
        Sensing {
            proximity,
            ground,
            messages: messages || neighbour_count,
        }
    }

    /// What one module reads: its catalogue entry's [`bt_grammar::catalogue::Reads`], the
    /// one table of module sensing.
    pub const fn of_module(m: ModuleId) -> Sensing {
        Sensing::of_reads(CATALOGUE[m as usize].reads)
    }

    /// The sensors that deliver what `r` reads: `messages` also feeds the neighbour count,
    /// and random draws need no sensor.
    pub const fn of_reads(r: Reads) -> Sensing {
        Sensing::new(r.proximity, r.ground, r.messages, r.neighbour_count)
    }

    /// Everything any module of the program reads, reachable or not (a safe, coarse mask
    /// for callers without the compiler's reachability analysis).
    pub fn of_program(program: &Program) -> Sensing {
        program
            .leaves()
            .iter()
            .fold(Sensing::NONE, |s, l| s.union(Sensing::of_module(l.id)))
    }

    pub const fn union(self, o: Sensing) -> Sensing {
        Sensing {
            proximity: self.proximity || o.proximity,
            ground: self.ground || o.ground,
            messages: self.messages || o.messages,
        }
    }
}

impl Default for Sensing {
    fn default() -> Sensing {
        Sensing::ALL
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bt_runtime::Profile;

    fn of(src: &str) -> Sensing {
        let t = bt_grammar::parse_and_check(src).expect("valid tree");
        Sensing::of_program(&Program::new(&t, Profile::paper()))
    }

    #[test]
    fn program_mask_is_the_union_of_its_modules() {
        assert_eq!(of("sequence { stop }"), Sensing::NONE);
        assert_eq!(
            of("selector { exploration(tau = 5) }"),
            Sensing::new(true, false, false, false)
        );
        assert_eq!(
            of("selector { sequence { black_floor(beta = 1.0) stop } exploration(tau = 5) }"),
            Sensing::new(true, true, false, false)
        );
        assert_eq!(
            of("sequence { neighborhood_count(eta = 1.0, xi = 2) emit_signal(s = 1) }"),
            Sensing::new(false, false, false, true)
        );
        assert_eq!(Sensing::default(), Sensing::ALL);
    }
}
