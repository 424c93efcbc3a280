//! Noise models of the paper's Table 3 (DESIGN.md §5, automode-code-spec §6.3).

/// Noise levels of one simulated world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NoiseModel {
    /// `design` or `pseudo-reality`, for logs and JSON.
    pub name: &'static str,
    /// Proximity: additive uniform ±level per sensor per tick, then clamped to [0, 1].
    pub proximity: f64,
    /// Ground: additive uniform ±level per sensor per tick, then clamped to [0, 1].
    pub ground: f64,
    /// Light: kept for completeness; every mission lamp has intensity 0, so it is unused.
    pub light: f64,
    /// Range-and-bearing: probability that a packet is dropped, per packet per tick.
    pub rab_loss: f64,
    /// Wheels: multiplicative Gaussian, v·(1 + N(0, level)) per wheel per tick.
    pub wheels: f64,
}

impl NoiseModel {
    /// The model automatic design runs in (the `.argos` files of the original code).
    pub const fn design() -> NoiseModel {
        NoiseModel {
            name: "design",
            proximity: 0.05,
            ground: 0.05,
            light: 0.05,
            rab_loss: 0.85,
            wheels: 0.05,
        }
    }

    /// The harsher model used to estimate the reality gap.
    pub const fn pseudo_reality() -> NoiseModel {
        NoiseModel {
            name: "pseudo-reality",
            proximity: 0.05,
            ground: 0.05,
            light: 0.90,
            rab_loss: 0.90,
            wheels: 0.15,
        }
    }

    /// A noiseless world with perfect communication, for tests on constructed geometries.
    pub const fn none() -> NoiseModel {
        NoiseModel {
            name: "none",
            proximity: 0.0,
            ground: 0.0,
            light: 0.0,
            rab_loss: 0.0,
            wheels: 0.0,
        }
    }

    /// The names accepted by [`NoiseModel::from_name`].
    pub const NAMES: [&'static str; 2] = ["design", "pseudo-reality"];

    /// Looks a model up by name (`design`, `pseudo-reality`, `none`).
    pub fn from_name(name: &str) -> Option<NoiseModel> {
        match name {
            "design" => Some(NoiseModel::design()),
            "pseudo-reality" => Some(NoiseModel::pseudo_reality()),
            "none" => Some(NoiseModel::none()),
            _ => None,
        }
    }
}

impl Default for NoiseModel {
    fn default() -> NoiseModel {
        NoiseModel::design()
    }
}
