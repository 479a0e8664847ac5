//! Evenly spaced tables for the time-step loop, resampled once per vehicle from the tables the
//! components are described with.
//!
//! Locating a point on an evenly spaced grid is one subtraction, one multiplication and one
//! conversion, with no search. A component's own axis is often uneven (the engine's speed axis has
//! idle as a node, the gearbox torque axis is dense at low torque, the converter's speed-ratio axis
//! is dense near coupling), so [`Grid::covering`] looks for the coarsest even grid whose nodes include
//! every point of the axis. Linear interpolation on such a grid reproduces the original
//! piecewise-linear table exactly (to rounding), because every kink of the original lies on a node.
//! Only when no such grid of at most `max_cells` cells exists is the table sampled on `max_cells`
//! cells, which cuts each kink by at most a quarter of a cell times the change of slope there
//! ([`Grid::exact`] tells which case applies; the tests of the components bound the difference).

use super::{Axis, Table1, Table2};
use crate::error::{Error, Result};

/// Largest distance (in cells) of an axis point from its grid node for the grid to count as exact.
const ON_NODE_TOLERANCE: f64 = 1e-7;

/// `1.5 · 2^52`: a number `r` in `[−2^51, 2^51)` added to it is rounded to an integer, which the low
/// mantissa bits of the sum then hold (the sum stays in `[2^52, 2^53)`, where the spacing is 1).
const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;

/// The cell of `u` ∈ [0, cells] and the fraction within it: `i = round(u − ½)` (the floor of `u`,
/// or `u − 1` when `u` is a whole number, the fraction then being 1; at `u = cells` perhaps `cells`
/// with fraction 0, which is why every table carries one cell of padding), read off the mantissa of
/// `u − ½ + ROUND_MAGIC` instead of a saturating float-to-integer conversion.
#[inline(always)]
fn cell_of(u: f64) -> (usize, f64) {
    let t = (u - 0.5) + ROUND_MAGIC;
    let i = (t.to_bits() - ROUND_MAGIC.to_bits()) as usize;
    (i, u - (t - ROUND_MAGIC))
}

/// An evenly spaced axis: `cells` cells of width `h` from `x0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    x0: f64,
    h: f64,
    inv_h: f64,
    cells: usize,
    cells_f: f64,
    exact: bool,
}

impl Grid {
    /// A grid of `cells` cells over `[x0, x1]`.
    pub fn new(name: &str, x0: f64, x1: f64, cells: usize) -> Result<Self> {
        if !(x0.is_finite() && x1.is_finite() && x1 > x0 && cells >= 1) {
            return Err(Error::Table {
                table: name.to_string(),
                reason: format!("grid needs finite x0 < x1 and a cell, got [{x0}, {x1}] / {cells}"),
            });
        }
        let h = (x1 - x0) / cells as f64;
        Ok(Self {
            x0,
            h,
            inv_h: 1.0 / h,
            cells,
            cells_f: cells as f64,
            exact: true,
        })
    }

    /// The coarsest grid over `axis` whose nodes include all its points (to 1e-7 of a cell) with at
    /// most `max_cells` cells; when there is none, `max_cells` cells (not [`Self::exact`]).
    pub fn covering(name: &str, axis: &Axis, max_cells: usize) -> Result<Self> {
        let p = axis.points();
        let (x0, x1) = (axis.first(), axis.last());
        let span = x1 - x0;
        let fewest = p.len() - 1;
        let max_cells = max_cells.max(fewest);
        for m in fewest..=max_cells {
            let h = span / m as f64;
            let on_nodes = p.iter().all(|&x| {
                let u = (x - x0) / h;
                (u - u.round()).abs() <= ON_NODE_TOLERANCE
            });
            if on_nodes {
                return Self::new(name, x0, x1, m);
            }
        }
        let mut g = Self::new(name, x0, x1, max_cells)?;
        g.exact = false;
        Ok(g)
    }

    /// True when every point of the axis the grid was built for is a node.
    pub fn exact(&self) -> bool {
        self.exact
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.cells
    }

    /// Node `k` (0 ..= cells).
    pub fn node(&self, k: usize) -> f64 {
        self.x0 + self.h * k as f64
    }

    /// First node.
    pub fn first(&self) -> f64 {
        self.x0
    }

    /// Last node.
    pub fn last(&self) -> f64 {
        self.node(self.cells)
    }

    /// One over the cell width.
    #[inline(always)]
    pub fn inv_step(&self) -> f64 {
        self.inv_h
    }

    /// Cell `i` and fraction `f` ∈ [0, 1] of `x`, clamped to the grid (NaN gives the first node).
    /// `i` is at most `cells`, the padding cell, and then `f` is 0.
    #[inline(always)]
    pub fn locate(&self, x: f64) -> (usize, f64) {
        let u = (x - self.x0) * self.inv_h;
        // Branch-free clamp to [0, cells] (the comparisons are false for NaN, which gives 0).
        let u = if u > 0.0 { u } else { 0.0 };
        let u = if u < self.cells_f { u } else { self.cells_f };
        cell_of(u)
    }

    /// [`Self::locate`] and whether `x` lies strictly inside the grid (where the slope of a table is
    /// its cell's; outside, the clamped table is flat).
    #[inline(always)]
    pub fn locate_inside(&self, x: f64) -> (usize, f64, bool) {
        let u = (x - self.x0) * self.inv_h;
        let inside = u > 0.0 && u < self.cells_f;
        let (i, f) = self.locate(x);
        (i, f, inside)
    }
}

/// `K` curves over one even grid, each cell holding (value at its start, rise over the cell), so that
/// one look-up of the grid reads all of them; a flat padding cell follows the last node.
#[derive(Debug, Clone, PartialEq)]
pub struct GridCurves<const K: usize> {
    grid: Grid,
    cells: Vec<[[f64; 2]; K]>,
}

impl<const K: usize> GridCurves<K> {
    /// Samples `K` tables that share one axis on the grid covering it (at most `max_cells` cells).
    pub fn resample(name: &str, tables: [&Table1; K], max_cells: usize) -> Result<Self> {
        let axis = tables
            .first()
            .map(|t| t.axis())
            .ok_or_else(|| Error::Table {
                table: name.to_string(),
                reason: "no curve to resample".into(),
            })?;
        if tables.iter().any(|t| t.axis() != axis) {
            return Err(Error::Table {
                table: name.to_string(),
                reason: "curves sampled together must share their axis".into(),
            });
        }
        let grid = Grid::covering(name, axis, max_cells)?;
        Ok(Self::sample(grid, |k, x| tables[k].at(x)))
    }

    /// Samples `f(curve, x)` at the nodes of `grid`.
    pub fn sample(grid: Grid, f: impl Fn(usize, f64) -> f64) -> Self {
        let node_values: Vec<[f64; K]> = (0..=grid.cells)
            .map(|n| {
                let x = grid.node(n);
                std::array::from_fn(|k| f(k, x))
            })
            .collect();
        let last = node_values[grid.cells];
        let cells = node_values
            .windows(2)
            .map(|w| std::array::from_fn(|k| [w[0][k], w[1][k] - w[0][k]]))
            .chain([std::array::from_fn(|k| [last[k], 0.0])])
            .collect();
        Self { grid, cells }
    }

    /// The grid.
    #[inline(always)]
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The `K` values at a location found on [`Self::grid`].
    #[inline(always)]
    pub fn at_located(&self, i: usize, f: f64) -> [f64; K] {
        let c = &self.cells[i];
        std::array::from_fn(|k| c[k][0] + f * c[k][1])
    }

    /// The `K` values at `x`.
    #[inline(always)]
    pub fn at(&self, x: f64) -> [f64; K] {
        let (i, f) = self.grid.locate(x);
        self.at_located(i, f)
    }

    /// The `K` values and slopes `dy/dx` at `x`; slopes are 0 outside the grid (the curves are
    /// clamped there).
    #[inline(always)]
    pub fn value_and_slope(&self, x: f64) -> ([f64; K], [f64; K]) {
        let (i, f, inside) = self.grid.locate_inside(x);
        let c = &self.cells[i];
        let s = if inside { self.grid.inv_h } else { 0.0 };
        (
            std::array::from_fn(|k| c[k][0] + f * c[k][1]),
            std::array::from_fn(|k| c[k][1] * s),
        )
    }
}

/// A 2-D table `z(x, y)` over two even grids, row-major over `x`, bilinear and clamped; the last
/// node of each axis is repeated once as padding.
#[derive(Debug, Clone, PartialEq)]
pub struct GridTable2 {
    x: Grid,
    y: Grid,
    /// Row length: the nodes of `y` and the padding.
    ny: usize,
    z: Vec<f64>,
}

impl GridTable2 {
    /// Samples `table` on grids covering its axes; the first axis may be given (so that a table
    /// shares the grid of curves over the same axis).
    pub fn resample(
        name: &str,
        table: &Table2,
        x: Option<Grid>,
        max_cells: (usize, usize),
    ) -> Result<Self> {
        let x = match x {
            Some(g) => g,
            None => Grid::covering(name, table.x_axis(), max_cells.0)?,
        };
        let y = Grid::covering(name, table.y_axis(), max_cells.1)?;
        // Locate each grid line on the table's axes once, not each node.
        let yl: Vec<(usize, f64)> = (0..=y.cells)
            .map(|j| table.y_axis().locate(y.node(j)))
            .collect();
        let ny = y.cells + 2;
        let mut z = Vec::with_capacity((x.cells + 2) * ny);
        for i in 0..=x.cells {
            let (ti, fx) = table.x_axis().locate(x.node(i));
            z.extend(yl.iter().map(|&(tj, fy)| table.at_located(ti, fx, tj, fy)));
            z.push(z[z.len() - 1]);
        }
        z.extend_from_within(z.len() - ny..);
        Ok(Self { x, y, ny, z })
    }

    /// Samples `f(x, y)` at the nodes of the two grids.
    pub fn sample(x: Grid, y: Grid, f: impl Fn(f64, f64) -> f64) -> Self {
        let ny = y.cells + 2;
        let mut z = Vec::with_capacity((x.cells + 2) * ny);
        for i in 0..=x.cells {
            let xi = x.node(i);
            z.extend((0..=y.cells).map(|j| f(xi, y.node(j))));
            z.push(z[z.len() - 1]);
        }
        z.extend_from_within(z.len() - ny..);
        Self { x, y, ny, z }
    }

    /// The smallest and largest node values (the bounds of every interpolated value).
    pub fn value_range(&self) -> (f64, f64) {
        self.z
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            })
    }

    /// First grid.
    pub fn x_grid(&self) -> &Grid {
        &self.x
    }

    /// Second grid.
    pub fn y_grid(&self) -> &Grid {
        &self.y
    }

    /// Bilinear value at `(x, y)`.
    #[inline(always)]
    pub fn at(&self, x: f64, y: f64) -> f64 {
        let (i, fx) = self.x.locate(x);
        self.at_x_located(i, fx, y)
    }

    /// Bilinear value with `x` already located on [`Self::x_grid`].
    #[inline(always)]
    pub fn at_x_located(&self, i: usize, fx: f64, y: f64) -> f64 {
        let (j, fy) = self.y.locate(y);
        let k = i * self.ny + j;
        let r0 = &self.z[k..k + 2];
        let r1 = &self.z[k + self.ny..k + self.ny + 2];
        let a = r0[0] + fy * (r0[1] - r0[0]);
        let b = r1[0] + fy * (r1[1] - r1[0]);
        a + fx * (b - a)
    }
}

#[cfg(test)]
mod tests {
    use super::{Grid, GridCurves, GridTable2};
    use crate::interp::{Axis, Table1, Table2};

    #[test]
    fn an_axis_on_a_common_step_is_covered_exactly() {
        // 500, 650, 750, 1000, 1250 … 6500: every point is a multiple of 50 from 500.
        let mut pts = vec![500.0, 650.0, 750.0];
        pts.extend((4..=26).map(|k| k as f64 * 250.0));
        let a = Axis::new("speed", pts).unwrap();
        let g = Grid::covering("speed", &a, 512).unwrap();
        assert!(g.exact());
        assert_eq!(g.cells(), 120);
        assert!((g.node(3) - 650.0).abs() < 1e-9);
    }

    #[test]
    fn exact_resampling_reproduces_the_table() {
        let xs = vec![
            0.0, 0.2, 0.4, 0.6, 0.7, 0.8, 0.85, 0.9, 0.95, 0.98, 0.995, 1.0,
        ];
        let ys: Vec<f64> = xs.iter().map(|x: &f64| (3.0 * x).sin() + x * x).collect();
        let t = Table1::new("t", xs, ys).unwrap();
        let u = GridCurves::resample("t", [&t], 512).unwrap();
        assert!(u.grid().exact());
        assert_eq!(u.grid().cells(), 200);
        for k in 0..=10_000 {
            let x = -0.1 + 1.2 * k as f64 / 10_000.0;
            assert!((u.at(x)[0] - t.at(x)).abs() < 1e-12, "x = {x}");
            let (v, s) = u.value_and_slope(x);
            let (v0, s0) = t.value_and_slope(x);
            assert!((v[0] - v0).abs() < 1e-12);
            // Slopes agree except on a node, where either neighbouring cell is right.
            let on_node = ((x - 0.0) / 0.005 - ((x - 0.0) / 0.005).round()).abs() < 1e-6;
            assert!(
                on_node || (s[0] - s0).abs() < 1e-6 * s0.abs().max(1.0),
                "x = {x}"
            );
        }
    }

    #[test]
    fn an_uneven_axis_without_common_step_is_sampled_finely_with_a_bounded_error() {
        // Square-root spacing: no even grid of ≤ 256 cells holds every point.
        let xs: Vec<f64> = (0..12).map(|k| (k as f64 / 11.0).sqrt()).collect();
        let ys: Vec<f64> = xs.iter().map(|x| (4.0 * x).exp()).collect();
        let t = Table1::new("t", xs.clone(), ys.clone()).unwrap();
        let u = GridCurves::resample("t", [&t], 256).unwrap();
        assert!(!u.grid().exact());
        // Bound: a quarter cell times the largest change of slope at a kink.
        let slopes: Vec<f64> = xs
            .windows(2)
            .zip(ys.windows(2))
            .map(|(x, y)| (y[1] - y[0]) / (x[1] - x[0]))
            .collect();
        let jump = slopes
            .windows(2)
            .map(|s| (s[1] - s[0]).abs())
            .fold(0.0, f64::max);
        let bound = 0.25 * (1.0 / 256.0) * jump;
        let mut worst: f64 = 0.0;
        for k in 0..=20_000 {
            let x = k as f64 / 20_000.0;
            worst = worst.max((u.at(x)[0] - t.at(x)).abs());
        }
        assert!(worst <= bound + 1e-12, "error {worst} over bound {bound}");
        assert!(worst > 0.0);
    }

    #[test]
    fn bilinear_on_grids_matches_the_uneven_table() {
        let xs: Vec<f64> = vec![0.0, 1.0, 1.5, 3.0];
        let ys: Vec<f64> = vec![-2.0, -0.5, 0.0, 0.5, 2.0];
        let mut z = Vec::new();
        for &x in &xs {
            for &y in &ys {
                z.push((x * 1.3).cos() * y.abs() + x);
            }
        }
        let t = Table2::new("p", xs, ys, z).unwrap();
        let u = GridTable2::resample("p", &t, None, (512, 512)).unwrap();
        assert!(u.x_grid().exact() && u.y_grid().exact());
        for a in 0..=60 {
            for b in 0..=80 {
                let (x, y) = (-0.5 + a as f64 * 0.06, -2.5 + b as f64 * 0.0625);
                assert!((u.at(x, y) - t.at(x, y)).abs() < 1e-12, "({x}, {y})");
            }
        }
    }

    #[test]
    fn cells_are_floors_with_fractions_in_the_unit_interval() {
        let g = Grid::new("g", 0.0, 7.0, 7).unwrap();
        for k in 1..70_000 {
            let x = k as f64 * 1e-4;
            let (i, f) = g.locate(x);
            let fl = x.floor() as usize;
            assert!(i == fl || (i + 1 == fl && f == 1.0), "x = {x}: cell {i}");
            assert!((0.0..=1.0).contains(&f));
            assert!((i as f64 + f - x).abs() < 1e-12);
        }
        assert_eq!(g.locate(1e-300), (0, 1e-300));
        let (i, f) = g.locate(7.0 - 1e-15);
        assert_eq!(i, 6);
        assert!(f > 0.99);
    }

    #[test]
    fn locate_clamps_and_refuses_nan() {
        let g = Grid::new("g", 1.0, 3.0, 4).unwrap();
        assert_eq!(g.locate(0.0), (0, 0.0));
        assert_eq!(g.locate(f64::NAN), (0, 0.0));
        // Past the end: the last cell at its end or the padding cell at its start.
        assert!(matches!(g.locate(9.0), (3, 1.0) | (4, 0.0)));
        let t = Table1::new("t", vec![1.0, 2.0, 3.0], vec![5.0, -1.0, 2.0]).unwrap();
        let c = GridCurves::resample("t", [&t], 8).unwrap();
        assert_eq!(c.at(9.0), [2.0]);
        assert_eq!(c.at(3.0), [2.0]);
        assert_eq!(c.value_and_slope(9.0).1, [0.0]);
        let t2 = Table2::new(
            "t2",
            vec![1.0, 3.0],
            vec![0.0, 1.0],
            vec![1.0, 2.0, 3.0, 4.0],
        )
        .unwrap();
        let g2 = GridTable2::resample("t2", &t2, None, (8, 8)).unwrap();
        assert_eq!(g2.at(5.0, 5.0), 4.0);
        assert_eq!(g2.at(-5.0, 5.0), 2.0);
        assert_eq!(g2.at(5.0, -5.0), 3.0);
        let (i, f) = g.locate(2.25);
        assert_eq!(i, 2);
        assert!((f - 0.5).abs() < 1e-12);
        assert!(Grid::new("g", 1.0, 1.0, 4).is_err());
    }
}
