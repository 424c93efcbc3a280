//! Profiles: the paper's semantics, or the original AutoMoDe code's quirks.
//!
//! Each quirk of automode-code-spec §8 that changes behaviour is one named switch here, read
//! where it applies; there are no scattered `if automode` tests. `paper` implements the
//! paper's text; `automode` reproduces the original C++ code so that results can be compared
//! with the ARGoS toolchain.

/// A set of named behaviour switches. Build one with [`Profile::paper`] or
/// [`Profile::automode`], or change single switches to study one quirk.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Profile {
    /// The profile's name, for logs and JSON output.
    pub name: &'static str,
    /// Wheel top speed in cm/s (paper RM2.2: 16; AutoMoDe code: 12).
    pub max_wheel_speed_cm_s: f64,
    /// Quirk 1: `selector*` returns success when every child fails (`SelectorStar.cpp`).
    pub selector_star_all_fail_succeeds: bool,
    /// Quirk 2: neighbour-count conditions compute `xi - n` in unsigned arithmetic, so the
    /// probability is 0 (`neighborhood_count`) or 1 (inverted) whenever `n > xi`.
    pub unsigned_neighbour_count: bool,
    /// Quirk 3: meeting's success test and the centres of mass use the length of the sum of
    /// the vectors to the matching messages, not their mean.
    pub unaveraged_centre_of_mass: bool,
    /// Quirk 5: `alpha`, `dmin`, `nmin`, `nmax` and `tmax` are truncated to integers, and the
    /// acknowledgement wait counter is a `u8` that wraps at 256.
    pub integer_truncation: bool,
    /// Quirk 6: the aggregated proximity vector uses the control interface's fixed sensor
    /// angles (≈17°, 50°, 90°, 150°, 210°, 270°, 310°, 343°) instead of the true ray angles
    /// (11.25° + 45°·i).
    pub control_interface_proximity_angles: bool,
    /// Quirk 10: STOP's "moving" test needs both |Δx| and |Δy| above 5 mm, and its objective
    /// is `48000 − cost` (GiandujaStopLoopFunc) instead of `100000 − cost` with a Euclidean
    /// 5 mm test.
    pub stop_axis_moving_test: bool,
}

impl Profile {
    /// The paper's text (default).
    pub const fn paper() -> Profile {
        Profile {
            name: "paper",
            max_wheel_speed_cm_s: 16.0,
            selector_star_all_fail_succeeds: false,
            unsigned_neighbour_count: false,
            unaveraged_centre_of_mass: false,
            integer_truncation: false,
            control_interface_proximity_angles: false,
            stop_axis_moving_test: false,
        }
    }

    /// The original AutoMoDe-Cedrata code, quirks included.
    pub const fn automode() -> Profile {
        Profile {
            name: "automode",
            max_wheel_speed_cm_s: 12.0,
            selector_star_all_fail_succeeds: true,
            unsigned_neighbour_count: true,
            unaveraged_centre_of_mass: true,
            integer_truncation: true,
            control_interface_proximity_angles: true,
            stop_axis_moving_test: true,
        }
    }

    /// Looks a profile up by name (`paper`, `automode`).
    pub fn from_name(name: &str) -> Option<Profile> {
        match name {
            "paper" => Some(Profile::paper()),
            "automode" => Some(Profile::automode()),
            _ => None,
        }
    }

    pub const NAMES: [&'static str; 2] = ["paper", "automode"];
}

impl Default for Profile {
    fn default() -> Profile {
        Profile::paper()
    }
}
