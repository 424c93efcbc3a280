//! Uniform grid for neighbour queries: O(n) per tick at constant density.
//!
//! Cells are at least as large as the longest query (range-and-bearing 0.7 m plus a body
//! radius for occluders), so every partner of a robot lies in its own cell or one of the 8
//! around it. The grid is a counting sort of robot indices by cell, rebuilt every tick.

pub struct Grid {
    origin: f64,
    cell: f64,
    side: usize,
    /// `start[c]..start[c + 1]` indexes `order` for cell c.
    start: Vec<u32>,
    order: Vec<u32>,
    cell_of: Vec<u32>,
}

impl Grid {
    /// A grid covering the square [−extent, extent]² with cells of at least `cell` m.
    pub fn new(extent: f64, cell: f64) -> Grid {
        let side = ((2.0 * extent / cell).floor() as usize).max(1);
        Grid {
            origin: -extent,
            cell: (2.0 * extent / side as f64).max(cell),
            side,
            start: vec![0; side * side + 1],
            order: Vec::new(),
            cell_of: Vec::new(),
        }
    }

    #[inline]
    fn coord(&self, v: f64) -> usize {
        let c = ((v - self.origin) / self.cell).floor();
        if c <= 0.0 {
            0
        } else {
            (c as usize).min(self.side - 1)
        }
    }

    /// Sorts the robots into cells.
    pub fn build(&mut self, x: &[f64], y: &[f64]) {
        let n = x.len();
        self.cell_of.clear();
        self.start.iter_mut().for_each(|s| *s = 0);
        for i in 0..n {
            let c = self.coord(y[i]) * self.side + self.coord(x[i]);
            self.cell_of.push(c as u32);
            self.start[c + 1] += 1;
        }
        for c in 0..self.side * self.side {
            self.start[c + 1] += self.start[c];
        }
        self.order.resize(n, 0);
        let mut fill = self.start.clone();
        for i in 0..n {
            let c = self.cell_of[i] as usize;
            self.order[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
    }

    #[inline]
    fn cell(&self, c: usize) -> &[u32] {
        &self.order[self.start[c] as usize..self.start[c + 1] as usize]
    }

    /// Calls `f(i, j, d²)` once for every unordered pair closer than `max_dist`, with
    /// `i < j`. The visiting order depends only on the poses.
    pub fn for_each_pair(
        &self,
        x: &[f64],
        y: &[f64],
        max_dist: f64,
        mut f: impl FnMut(u32, u32, f64),
    ) {
        let lim2 = max_dist * max_dist;
        let side = self.side as isize;
        // Each pair once: own cell (later entries only), then 4 of the 8 neighbours.
        const FORWARD: [(isize, isize); 4] = [(1, 0), (-1, 1), (0, 1), (1, 1)];
        for cy in 0..side {
            for cx in 0..side {
                let here = self.cell((cy * side + cx) as usize);
                for (a, &i) in here.iter().enumerate() {
                    let (xi, yi) = (x[i as usize], y[i as usize]);
                    for &j in &here[a + 1..] {
                        let d2 = (x[j as usize] - xi).powi(2) + (y[j as usize] - yi).powi(2);
                        if d2 < lim2 {
                            f(i.min(j), i.max(j), d2);
                        }
                    }
                    for (dx, dy) in FORWARD {
                        let (nx, ny) = (cx + dx, cy + dy);
                        if nx < 0 || ny < 0 || nx >= side || ny >= side {
                            continue;
                        }
                        for &j in self.cell((ny * side + nx) as usize) {
                            let d2 = (x[j as usize] - xi).powi(2) + (y[j as usize] - yi).powi(2);
                            if d2 < lim2 {
                                f(i.min(j), i.max(j), d2);
                            }
                        }
                    }
                }
            }
        }
    }

    /// Calls `f(k)` for every robot in the 3 × 3 cells around the point.
    pub fn for_each_near(&self, px: f64, py: f64, mut f: impl FnMut(usize)) {
        let (cx, cy) = (self.coord(px) as isize, self.coord(py) as isize);
        let side = self.side as isize;
        for ny in (cy - 1).max(0)..=(cy + 1).min(side - 1) {
            for nx in (cx - 1).max(0)..=(cx + 1).min(side - 1) {
                for &k in self.cell((ny * side + nx) as usize) {
                    f(k as usize);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn pairs_match_brute_force() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let n = 300;
        let x: Vec<f64> = (0..n).map(|_| rng.random_range(-3.0..3.0)).collect();
        let y: Vec<f64> = (0..n).map(|_| rng.random_range(-3.0..3.0)).collect();
        let mut g = Grid::new(3.2, 0.75);
        g.build(&x, &y);
        let mut got = Vec::new();
        g.for_each_pair(&x, &y, 0.7, |i, j, _| got.push((i, j)));
        got.sort();
        let mut want = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                if (x[i] - x[j]).powi(2) + (y[i] - y[j]).powi(2) < 0.49 {
                    want.push((i as u32, j as u32));
                }
            }
        }
        assert_eq!(got, want);
    }
}
