//! Interpolation tables built once per vehicle and read inside the time-step loop without allocating.
//!
//! Axes are strictly increasing `Vec<f64>`; look-ups clamp to the axis ends (no extrapolation), so a
//! query outside the table returns the edge value. An evenly spaced axis is located in O(1); an
//! uneven one through a bucket index built once (one bucket per smallest cell), then at most a
//! step or two of forward scan. The components describe themselves with these tables; the time-step
//! loop reads the evenly spaced copies of `uniform`, resampled from them when a vehicle is built.

mod uniform;

pub use uniform::{Grid, GridCurves, GridTable2};

use crate::error::{Error, Result};

/// A strictly increasing axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    pts: Vec<f64>,
    /// `1 / (pts[i+1] − pts[i])` per cell.
    inv_dx: Vec<f64>,
    /// `Some(1/h)` when the points are evenly spaced by `h` (to 1e-9 relative), for an O(1) look-up.
    inv_step: Option<f64>,
    /// Uneven axes: for each of `bucket.len()` equal slices of the range, the cell holding its start.
    bucket: Vec<u32>,
    /// Buckets per unit of x.
    inv_bucket: f64,
}

impl Axis {
    /// Builds an axis, refusing fewer than two points, non-finite or non-increasing values.
    pub fn new(name: &str, pts: Vec<f64>) -> Result<Self> {
        if pts.len() < 2 {
            return Err(Error::Table {
                table: name.to_string(),
                reason: format!("axis needs at least 2 points, got {}", pts.len()),
            });
        }
        for (i, w) in pts.windows(2).enumerate() {
            if !(w[0].is_finite() && w[1].is_finite()) || w[1] <= w[0] {
                return Err(Error::Table {
                    table: name.to_string(),
                    reason: format!(
                        "axis must be finite and strictly increasing (points {} and {}: {} then {})",
                        i,
                        i + 1,
                        w[0],
                        w[1]
                    ),
                });
            }
        }
        let h = (pts[pts.len() - 1] - pts[0]) / (pts.len() - 1) as f64;
        let uniform = pts
            .iter()
            .enumerate()
            .all(|(i, &p)| (p - (pts[0] + h * i as f64)).abs() <= 1e-9 * h.abs().max(1.0));
        let inv_step = uniform.then_some(1.0 / h);
        let inv_dx = pts.windows(2).map(|w| 1.0 / (w[1] - w[0])).collect();
        let (bucket, inv_bucket) = if uniform {
            (Vec::new(), 0.0)
        } else {
            // One bucket per smallest cell (at most 4096), so the scan takes at most one step.
            let span = pts[pts.len() - 1] - pts[0];
            let min_dx = pts
                .windows(2)
                .map(|w| w[1] - w[0])
                .fold(f64::INFINITY, f64::min);
            let nb = ((span / min_dx).ceil() as usize).clamp(pts.len(), 4096);
            let b = (0..nb)
                .map(|j| {
                    let x = pts[0] + span * j as f64 / nb as f64;
                    (pts.partition_point(|&v| v <= x).max(1) - 1).min(pts.len() - 2) as u32
                })
                .collect();
            (b, nb as f64 / span)
        };
        Ok(Self {
            pts,
            inv_dx,
            inv_step,
            bucket,
            inv_bucket,
        })
    }

    /// The axis points.
    pub fn points(&self) -> &[f64] {
        &self.pts
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.pts.len()
    }

    /// Always false: an axis has at least two points.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// First point.
    pub fn first(&self) -> f64 {
        self.pts[0]
    }

    /// Last point.
    pub fn last(&self) -> f64 {
        self.pts[self.pts.len() - 1]
    }

    /// Lower cell index `i` and fraction `f` in [0, 1] with `x ≈ pts[i] + f (pts[i+1] - pts[i])`, clamped.
    #[inline(always)]
    pub fn locate(&self, x: f64) -> (usize, f64) {
        let p = &self.pts;
        let n = p.len();
        if x.is_nan() || x <= p[0] {
            return (0, 0.0);
        }
        if x >= p[n - 1] {
            return (n - 2, 1.0);
        }
        let i = match self.inv_step {
            Some(inv) => (((x - p[0]) * inv) as usize).min(n - 2),
            None => {
                // The bucket gives the cell of the bucket's start (≤ x); scan forward to the cell
                // with p[i] ≤ x < p[i+1].
                let j = (((x - p[0]) * self.inv_bucket) as usize).min(self.bucket.len() - 1);
                let mut i = self.bucket[j] as usize;
                while i + 2 < n && p[i + 1] <= x {
                    i += 1;
                }
                i
            }
        };
        (i, (x - p[i]) * self.inv_dx[i])
    }
}

/// A 1-D table `y(x)`, linear between points, clamped at the ends.
#[derive(Debug, Clone, PartialEq)]
pub struct Table1 {
    x: Axis,
    y: Vec<f64>,
}

impl Table1 {
    /// Builds the table; `y` must have one finite value per axis point.
    pub fn new(name: &str, x: Vec<f64>, y: Vec<f64>) -> Result<Self> {
        let x = Axis::new(name, x)?;
        check_values(name, &y, x.len())?;
        Ok(Self { x, y })
    }

    /// Interpolated value at `x`.
    #[inline]
    pub fn at(&self, x: f64) -> f64 {
        let (i, f) = self.x.locate(x);
        self.at_located(i, f)
    }

    /// Value and slope `dy/dx` at `x` (slope 0 outside the axis, where the table is clamped).
    #[inline]
    pub fn value_and_slope(&self, x: f64) -> (f64, f64) {
        let (i, f) = self.x.locate(x);
        let dy = self.y[i + 1] - self.y[i];
        let inside = x > self.x.first() && x < self.x.last();
        let slope = if inside { dy * self.x.inv_dx[i] } else { 0.0 };
        (self.y[i] + f * dy, slope)
    }

    /// Value at a location found on this table's axis (or an identical one) by [`Axis::locate`].
    #[inline]
    pub fn at_located(&self, i: usize, f: f64) -> f64 {
        self.y[i] + f * (self.y[i + 1] - self.y[i])
    }

    /// The axis.
    pub fn axis(&self) -> &Axis {
        &self.x
    }

    /// The values.
    pub fn values(&self) -> &[f64] {
        &self.y
    }
}

/// A 2-D table `z(x, y)` stored row-major (`z[ix * ny + iy]`), bilinear, clamped.
#[derive(Debug, Clone, PartialEq)]
pub struct Table2 {
    x: Axis,
    y: Axis,
    z: Vec<f64>,
}

impl Table2 {
    /// Builds the table; `z` must hold `x.len() * y.len()` finite values, row-major over `x`.
    pub fn new(name: &str, x: Vec<f64>, y: Vec<f64>, z: Vec<f64>) -> Result<Self> {
        let x = Axis::new(name, x)?;
        let y = Axis::new(name, y)?;
        check_values(name, &z, x.len() * y.len())?;
        Ok(Self { x, y, z })
    }

    /// Bilinear value at `(x, y)`.
    #[inline]
    pub fn at(&self, x: f64, y: f64) -> f64 {
        let (i, fx) = self.x.locate(x);
        self.at_x_located(i, fx, y)
    }

    /// Bilinear value with `x` already located on this table's first axis (or an identical one).
    #[inline]
    pub fn at_x_located(&self, i: usize, fx: f64, y: f64) -> f64 {
        let (j, fy) = self.y.locate(y);
        self.at_located(i, fx, j, fy)
    }

    /// Bilinear value with both coordinates located on this table's axes by [`Axis::locate`].
    #[inline]
    pub fn at_located(&self, i: usize, fx: f64, j: usize, fy: f64) -> f64 {
        let ny = self.y.len();
        let z00 = self.z[i * ny + j];
        let z01 = self.z[i * ny + j + 1];
        let z10 = self.z[(i + 1) * ny + j];
        let z11 = self.z[(i + 1) * ny + j + 1];
        let a = z00 + fy * (z01 - z00);
        let b = z10 + fy * (z11 - z10);
        a + fx * (b - a)
    }

    /// First axis.
    pub fn x_axis(&self) -> &Axis {
        &self.x
    }

    /// Second axis.
    pub fn y_axis(&self) -> &Axis {
        &self.y
    }

    /// Values, row-major over the first axis.
    pub fn values(&self) -> &[f64] {
        &self.z
    }
}

/// A stack of 2-D tables indexed by a discrete layer (e.g. gear number), each over the same axes.
#[derive(Debug, Clone, PartialEq)]
pub struct Table3 {
    layers: Vec<Table2>,
}

impl Table3 {
    /// Builds from one `Table2` per layer; refuses an empty stack.
    pub fn new(name: &str, layers: Vec<Table2>) -> Result<Self> {
        if layers.is_empty() {
            return Err(Error::Table {
                table: name.to_string(),
                reason: "needs at least one layer".to_string(),
            });
        }
        Ok(Self { layers })
    }

    /// Value in layer `k` (clamped to the last layer) at `(x, y)`.
    #[inline]
    pub fn at(&self, k: usize, x: f64, y: f64) -> f64 {
        let k = k.min(self.layers.len() - 1);
        self.layers[k].at(x, y)
    }

    /// Number of layers.
    pub fn layers(&self) -> usize {
        self.layers.len()
    }

    /// One layer.
    pub fn layer(&self, k: usize) -> &Table2 {
        &self.layers[k]
    }
}

fn check_values(name: &str, v: &[f64], expected: usize) -> Result<()> {
    if v.len() != expected {
        return Err(Error::Table {
            table: name.to_string(),
            reason: format!("expected {expected} values, got {}", v.len()),
        });
    }
    if let Some(i) = v.iter().position(|z| !z.is_finite()) {
        return Err(Error::Table {
            table: name.to_string(),
            reason: format!("value {i} is not finite ({})", v[i]),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{Axis, Table1, Table2};

    #[test]
    fn linear_and_clamped() {
        let t = Table1::new("t", vec![0.0, 1.0, 3.0], vec![0.0, 10.0, 30.0]).unwrap();
        assert_eq!(t.at(-1.0), 0.0);
        assert_eq!(t.at(0.5), 5.0);
        assert_eq!(t.at(2.0), 20.0);
        assert_eq!(t.at(9.0), 30.0);
    }

    #[test]
    fn bilinear_reproduces_a_plane() {
        // z = 2x + 3y is reproduced exactly by bilinear interpolation.
        let xs = vec![0.0, 1.0, 2.5];
        let ys = vec![-1.0, 0.0, 4.0];
        let mut z = Vec::new();
        for &x in &xs {
            for &y in &ys {
                z.push(2.0 * x + 3.0 * y);
            }
        }
        let t = Table2::new("p", xs, ys, z).unwrap();
        for &(x, y) in &[(0.3, 0.2), (1.7, 3.9), (2.5, -1.0), (0.0, 0.0)] {
            assert!((t.at(x, y) - (2.0 * x + 3.0 * y)).abs() < 1e-12);
        }
    }

    #[test]
    fn uniform_and_irregular_axes_agree() {
        let xs: Vec<f64> = (0..11).map(|i| i as f64 * 0.5).collect();
        let ys: Vec<f64> = xs.iter().map(|x| x * x).collect();
        let u = Table1::new("u", xs.clone(), ys.clone()).unwrap();
        let mut xs2 = xs.clone();
        xs2[3] += 1e-6; // breaks uniformity, so the binary search is used
        let b = Table1::new("b", xs2, ys).unwrap();
        for k in 0..200 {
            let x = -0.3 + k as f64 * 0.029;
            assert!((u.at(x) - b.at(x)).abs() < 1e-4, "x = {x}");
        }
    }

    #[test]
    fn refuses_bad_axes() {
        assert!(Axis::new("a", vec![1.0]).is_err());
        assert!(Axis::new("a", vec![1.0, 1.0]).is_err());
        assert!(Axis::new("a", vec![0.0, f64::NAN]).is_err());
        assert!(Table1::new("a", vec![0.0, 1.0], vec![1.0]).is_err());
    }
}
