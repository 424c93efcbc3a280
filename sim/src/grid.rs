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
    /// Scratch of [`Grid::build`]'s counting sort (kept: a tick allocates nothing).
    fill: Vec<u32>,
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
            fill: Vec::new(),
        }
    }

    /// The cell coordinate of `v`: ⌊(v − origin)/cell⌋ clamped to the grid. For a quotient
    /// of at least 1 the truncating cast is the floor, and anything below 1 (or NaN) is
    /// cell 0, so no `floor` call is needed.
    #[inline]
    fn coord(&self, v: f64) -> usize {
        let c = (v - self.origin) / self.cell;
        if c >= 1.0 {
            (c as usize).min(self.side - 1)
        } else {
            0
        }
    }

    /// Sorts the robots into cells.
    pub fn build(&mut self, x: &[f64], y: &[f64]) {
        let n = x.len();
        self.cell_of.clear();
        self.start.iter_mut().for_each(|s| *s = 0);
        for (&xi, &yi) in x.iter().zip(y) {
            let c = self.coord(yi) * self.side + self.coord(xi);
            self.cell_of.push(c as u32);
            self.start[c + 1] += 1;
        }
        for c in 0..self.side * self.side {
            self.start[c + 1] += self.start[c];
        }
        self.order.resize(n, 0);
        self.fill.clear();
        self.fill.extend_from_slice(&self.start);
        for (i, &c) in self.cell_of.iter().enumerate() {
            let slot = &mut self.fill[c as usize];
            self.order[*slot as usize] = i as u32;
            *slot += 1;
        }
    }

    /// Calls `f(i, j, d²)` once for every unordered pair closer than `max_dist`, with
    /// `i < j`. The visiting order depends only on the poses.
    ///
    /// Each pair is seen once: for every robot of cell (cx, cy), the later robots of its
    /// own cell, then the cells (cx + 1, cy), (cx − 1, cy + 1), (cx, cy + 1), (cx + 1,
    /// cy + 1). Cells are stored row by row, so the first two groups are one contiguous
    /// run of `order` and the last three another.
    ///
    /// Out of line (its callers' code stays as compact as it was before the inlined form
    /// existed); see [`Grid::for_each_pair_inlined`].
    #[inline(never)]
    pub fn for_each_pair(&self, x: &[f64], y: &[f64], max_dist: f64, f: impl FnMut(u32, u32, f64)) {
        self.for_each_pair_inlined(x, y, max_dist, f);
    }

    /// [`Grid::for_each_pair`], inlined into its caller: a closure that keeps state
    /// across pairs (counters, buffers) then lives in the caller's registers instead of
    /// being reloaded through a pointer for every pair.
    #[inline(always)]
    pub(crate) fn for_each_pair_inlined(
        &self,
        x: &[f64],
        y: &[f64],
        max_dist: f64,
        mut f: impl FnMut(u32, u32, f64),
    ) {
        let lim2 = max_dist * max_dist;
        let side = self.side;
        let at = |c: usize| self.start[c] as usize;
        for cy in 0..side {
            for cx in 0..side {
                let c = cy * side + cx;
                let (first, last) = (at(c), at(c + 1));
                if first == last {
                    continue;
                }
                let row_end = if cx + 1 < side { at(c + 2) } else { last };
                let above = if cy + 1 < side {
                    let lo = c + side - usize::from(cx > 0);
                    let hi = c + side + usize::from(cx + 1 < side);
                    &self.order[at(lo)..at(hi + 1)]
                } else {
                    &[]
                };
                for a in first..last {
                    let i = self.order[a];
                    let (xi, yi) = (x[i as usize], y[i as usize]);
                    let mut visit = |j: u32| {
                        let d2 = (x[j as usize] - xi).powi(2) + (y[j as usize] - yi).powi(2);
                        if d2 < lim2 {
                            f(i.min(j), i.max(j), d2);
                        }
                    };
                    // One loop over both runs: `visit` (and `f`) has a single call site, so
                    // it is inlined even when `f` is large (the sensing's pair pass).
                    for run in [&self.order[a + 1..row_end], above] {
                        for &j in run {
                            visit(j);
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
                let c = (ny * side + nx) as usize;
                for &k in &self.order[self.start[c] as usize..self.start[c + 1] as usize] {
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

    /// The visiting order of the cell-by-cell neighbour scan (own cell's later robots,
    /// then the 4 forward cells), which the contact list and hence the physics depend on.
    fn reference_order(g: &Grid, x: &[f64], y: &[f64], lim: f64) -> Vec<(u32, u32, u64)> {
        let side = g.side as isize;
        let cell = |c: usize| &g.order[g.start[c] as usize..g.start[c + 1] as usize];
        let mut out = Vec::new();
        for cy in 0..side {
            for cx in 0..side {
                let here = cell((cy * side + cx) as usize);
                for (a, &i) in here.iter().enumerate() {
                    let (xi, yi) = (x[i as usize], y[i as usize]);
                    let mut others: Vec<u32> = here[a + 1..].to_vec();
                    for (dx, dy) in [(1, 0), (-1, 1), (0, 1), (1, 1)] {
                        let (nx, ny) = (cx + dx, cy + dy);
                        if nx >= 0 && ny >= 0 && nx < side && ny < side {
                            others.extend_from_slice(cell((ny * side + nx) as usize));
                        }
                    }
                    for j in others {
                        let d2 = (x[j as usize] - xi).powi(2) + (y[j as usize] - yi).powi(2);
                        if d2 < lim * lim {
                            out.push((i.min(j), i.max(j), d2.to_bits()));
                        }
                    }
                }
            }
        }
        out
    }

    #[test]
    fn pairs_come_in_the_cell_scan_order() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
        for (n, extent) in [(20, 1.3), (300, 3.2), (7, 0.4)] {
            let x: Vec<f64> = (0..n).map(|_| rng.random_range(-extent..extent)).collect();
            let y: Vec<f64> = (0..n).map(|_| rng.random_range(-extent..extent)).collect();
            let mut g = Grid::new(extent, 0.75);
            g.build(&x, &y);
            let mut got = Vec::new();
            g.for_each_pair(&x, &y, 0.735, |i, j, d2| got.push((i, j, d2.to_bits())));
            let want = reference_order(&g, &x, &y, 0.735);
            assert!(!want.is_empty());
            assert_eq!(got, want, "n = {n}");
        }
    }
}
