//! The dodecagonal arena and the e-puck's body constants.
//!
//! The `.argos` scenario builds the arena from 12 boxes 0.66 × 0.01 × 0.08 m whose centres
//! sit at 1.231 m from the origin at 0°, 30°, …, oriented tangentially. What the robots meet
//! is the *inner face* of those boxes, at apothem 1.231 − 0.005 = 1.226 m: the wall's
//! thickness does matter (5 mm is a seventh of a robot radius, and the proximity curve is
//! steep). A regular dodecagon of apothem 1.226 m has sides of 2·1.226·tan 15° = 0.657 m,
//! shorter than the 0.66 m boxes, so the inner faces close the polygon with no gaps and the
//! free space is exactly the convex dodecagon of apothem [`INNER_APOTHEM`].

/// Robot body radius (m), e-puck.
pub const ROBOT_RADIUS: f64 = 0.035;
/// Distance between the wheels (m).
pub const INTERWHEEL: f64 = 0.053;
/// Apothem of the wall boxes' centres (m).
pub const WALL_APOTHEM: f64 = 1.231;
/// Thickness of the wall boxes (m).
pub const WALL_THICKNESS: f64 = 0.01;
/// Apothem of the walls' inner faces: the boundary of the free space (m).
pub const INNER_APOTHEM: f64 = WALL_APOTHEM - WALL_THICKNESS / 2.0;
/// A robot centre is inside the arena when its distance to every wall line is at least
/// one radius: apothem of the centres' feasible polygon (m).
pub const CENTRE_APOTHEM: f64 = INNER_APOTHEM - ROBOT_RADIUS;
/// Number of walls.
pub const WALLS: usize = 12;

/// Outward unit normals of the 12 walls, at 0°, 30°, … 330°.
pub const WALL_NORMALS: [(f64, f64); WALLS] = {
    // cos/sin of k·30° written out: const fn trigonometry is not available.
    const C: f64 = 0.866_025_403_784_438_6; // cos 30°
    [
        (1.0, 0.0),
        (C, 0.5),
        (0.5, C),
        (0.0, 1.0),
        (-0.5, C),
        (-C, 0.5),
        (-1.0, 0.0),
        (-C, -0.5),
        (-0.5, -C),
        (0.0, -1.0),
        (0.5, -C),
        (C, -0.5),
    ]
};

/// The arena's geometry. [`Arena::standard`] is the paper's; [`Arena::scaled`] multiplies
/// the apothem (benchmarks at constant density with more robots).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arena {
    /// Apothem of the walls' inner faces (m).
    pub inner_apothem: f64,
    /// Apothem of the polygon robot centres must stay in: `inner_apothem − ROBOT_RADIUS`.
    pub centre_apothem: f64,
}

impl Arena {
    /// The dodecagon of the missions: inner apothem 1.226 m.
    pub const fn standard() -> Arena {
        Arena {
            inner_apothem: INNER_APOTHEM,
            centre_apothem: CENTRE_APOTHEM,
        }
    }

    /// The standard arena with every length from the origin multiplied by `k`.
    pub fn scaled(k: f64) -> Arena {
        Arena {
            inner_apothem: INNER_APOTHEM * k,
            centre_apothem: INNER_APOTHEM * k - ROBOT_RADIUS,
        }
    }

    /// Radius of the circle through the inner corners.
    pub fn circumradius(&self) -> f64 {
        self.inner_apothem / 15f64.to_radians().cos()
    }

    /// Free floor area (m²): ½ · perimeter · apothem.
    pub fn area(&self) -> f64 {
        12.0 * self.inner_apothem * self.inner_apothem * 15f64.to_radians().tan()
    }

    /// Largest signed distance of `(x, y)` past the centres' feasible polygon, over the
    /// walls (≤ 0 when a robot centred there is fully inside).
    #[inline]
    pub fn wall_excess(&self, x: f64, y: f64) -> f64 {
        let mut worst = f64::NEG_INFINITY;
        for &(nx, ny) in WALL_NORMALS.iter() {
            worst = worst.max(x * nx + y * ny - self.centre_apothem);
        }
        worst
    }

    /// True when a robot centred at `(x, y)` lies fully inside the arena (touching allowed).
    #[inline]
    pub fn robot_inside(&self, x: f64, y: f64) -> bool {
        // Quick accept: inside the inscribed circle of the feasible polygon.
        if x * x + y * y <= self.centre_apothem * self.centre_apothem {
            return true;
        }
        self.wall_excess(x, y) <= 0.0
    }

    /// The 12 corners of the walls' inner faces, counter-clockwise from the corner at
    /// −15°: what a replay viewer draws as the arena outline.
    pub fn wall_vertices(&self) -> Vec<(f64, f64)> {
        let r = self.circumradius();
        (0..WALLS)
            .map(|k| {
                let a = (k as f64 * 30.0 - 15.0).to_radians();
                (r * a.cos(), r * a.sin())
            })
            .collect()
    }

    /// Distance along a ray from `(ox, oy)` in unit direction `(ux, uy)` to the first wall
    /// face, if it is at most `max_len`. A ray that starts inside a wall box does not see
    /// that wall (chipmunk's segment query ignores shapes containing the segment's start).
    #[inline]
    pub fn ray_to_walls(&self, ox: f64, oy: f64, ux: f64, uy: f64, max_len: f64) -> Option<f64> {
        self.ray_to_walls_among(&WALL_NORMALS, ox, oy, ux, uy, max_len)
    }

    /// [`Arena::ray_to_walls`] against the walls with the given outward normals only: the
    /// same result whenever `normals` holds every wall the ray can reach within `max_len`
    /// (see [`Arena::walls_within`]).
    #[inline]
    pub fn ray_to_walls_among(
        &self,
        normals: &[(f64, f64)],
        ox: f64,
        oy: f64,
        ux: f64,
        uy: f64,
        max_len: f64,
    ) -> Option<f64> {
        let a = self.inner_apothem;
        let mut best = f64::INFINITY;
        for &(nx, ny) in normals {
            let un = ux * nx + uy * ny;
            if un <= 0.0 {
                continue;
            }
            let s = ox * nx + oy * ny;
            if s > a {
                continue;
            }
            let t = (a - s) / un;
            if t < best {
                best = t;
            }
        }
        (best <= max_len).then_some(best)
    }

    /// The outward normals of the walls whose inner face is within `reach` of the point
    /// (plus 1 µm against rounding), into `out`; returns how many. A ray from a start
    /// within `reach − len` of the point and of length `len` can only meet these walls.
    #[inline]
    pub fn walls_within(&self, x: f64, y: f64, reach: f64, out: &mut [(f64, f64); 12]) -> usize {
        let mut m = 0;
        for &(nx, ny) in WALL_NORMALS.iter() {
            if self.inner_apothem - (x * nx + y * ny) <= reach + 1e-6 {
                out[m] = (nx, ny);
                m += 1;
            }
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inner_faces_close_the_polygon() {
        let side = 2.0 * INNER_APOTHEM * 15f64.to_radians().tan();
        assert!(
            side < 0.66,
            "the 0.66 m boxes overlap at the corners: {side}"
        );
        let v = Arena::standard().wall_vertices();
        assert_eq!(v.len(), 12);
        for k in 0..12 {
            let (a, b) = (v[k], v[(k + 1) % 12]);
            let len = ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt();
            assert!((len - side).abs() < 1e-12);
        }
    }

    #[test]
    fn inside_test_matches_the_apothem() {
        let a = Arena::standard();
        assert!(a.robot_inside(CENTRE_APOTHEM, 0.0));
        assert!(!a.robot_inside(CENTRE_APOTHEM + 1e-6, 0.0));
        // Towards a corner (15°) the polygon reaches further than the apothem.
        let r = CENTRE_APOTHEM / 15f64.to_radians().cos();
        let t = 15f64.to_radians();
        assert!(a.robot_inside((r - 1e-9) * t.cos(), (r - 1e-9) * t.sin()));
        assert!(!a.robot_inside((r + 1e-6) * t.cos(), (r + 1e-6) * t.sin()));
    }

    #[test]
    fn ray_hits_the_inner_face() {
        let a = Arena::standard();
        let d = a.ray_to_walls(1.2, 0.0, 1.0, 0.0, 0.05).unwrap();
        assert!((d - 0.026).abs() < 1e-12);
        assert!(a.ray_to_walls(1.0, 0.0, 1.0, 0.0, 0.05).is_none());
        assert!(a.ray_to_walls(1.2, 0.0, -1.0, 0.0, 0.05).is_none());
        // Starting inside the wall box: that wall is not seen.
        assert!(a.ray_to_walls(1.227, 0.0, 1.0, 0.0, 0.05).is_none());
        assert!((a.area() - 4.833).abs() < 0.001, "{}", a.area());
    }
}
