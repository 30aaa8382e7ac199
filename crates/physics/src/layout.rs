//! Farm layouts: turbine positions in the ground frame (east x, north y, metres).
//!
//! A layout is any set of distinct points: a row, a grid, or arbitrary coordinates read from a
//! CSV file. Both wake models rotate it into their own wind-aligned frame.

use std::path::Path;

/// Errors building a [`Layout`].
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum LayoutError {
    /// No turbines at all.
    #[error("layout is empty: give at least one turbine")]
    Empty,
    /// x and y lists differ in length.
    #[error("layout has {x} x positions but {y} y positions")]
    LengthMismatch { x: usize, y: usize },
    /// A coordinate is NaN or infinite.
    #[error("turbine {index} has a non-finite position ({x}, {y})")]
    NonFinite { index: usize, x: f64, y: f64 },
    /// Two turbines (closer than 1 m) share one spot.
    #[error("turbines {a} and {b} stand in the same spot ({x} m, {y} m)")]
    Coincident { a: usize, b: usize, x: f64, y: f64 },
    /// A layout file could not be read or parsed.
    #[error("layout file {path}: {message}")]
    File { path: String, message: String },
}

/// Turbine positions (m) in the ground frame: x to the east, y to the north.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    x: Vec<f64>,
    y: Vec<f64>,
}

/// Minimum distance (m) between two turbines for them to count as distinct.
const MIN_SEPARATION_M: f64 = 1.0;

impl Layout {
    /// A layout from explicit coordinates, rejecting empty, mismatched, non-finite or
    /// coincident positions.
    pub fn new(x: Vec<f64>, y: Vec<f64>) -> Result<Self, LayoutError> {
        if x.len() != y.len() {
            return Err(LayoutError::LengthMismatch {
                x: x.len(),
                y: y.len(),
            });
        }
        if x.is_empty() {
            return Err(LayoutError::Empty);
        }
        for i in 0..x.len() {
            if !x[i].is_finite() || !y[i].is_finite() {
                return Err(LayoutError::NonFinite {
                    index: i,
                    x: x[i],
                    y: y[i],
                });
            }
            for j in 0..i {
                if (x[i] - x[j]).hypot(y[i] - y[j]) < MIN_SEPARATION_M {
                    return Err(LayoutError::Coincident {
                        a: j,
                        b: i,
                        x: x[i],
                        y: y[i],
                    });
                }
            }
        }
        Ok(Self { x, y })
    }

    /// `n` turbines in a west–east row, `spacing` metres apart, the first at the origin
    /// (for wd 270 the first is the most upstream).
    pub fn row(n: usize, spacing: f64) -> Result<Self, LayoutError> {
        Self::new((0..n).map(|i| i as f64 * spacing).collect(), vec![0.0; n])
    }

    /// An `nx` (west–east) × `ny` (south–north) grid with spacings `dx`, `dy` (m), ordered
    /// row by row from the south-west corner, as WindGym's `generate_square_grid`.
    pub fn grid(nx: usize, ny: usize, dx: f64, dy: f64) -> Result<Self, LayoutError> {
        let mut x = Vec::with_capacity(nx * ny);
        let mut y = Vec::with_capacity(nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                x.push(i as f64 * dx);
                y.push(j as f64 * dy);
            }
        }
        Self::new(x, y)
    }

    /// The paper's farm: two turbines 7 D apart in a west–east row.
    pub fn paper(diameter: f64) -> Self {
        Self::row(2, 7.0 * diameter).expect("two distinct points")
    }

    /// Read a CSV with columns `x,y` (m), one turbine per row.
    pub fn load_csv(path: impl AsRef<Path>) -> Result<Self, LayoutError> {
        let path = path.as_ref();
        let shown = path.display().to_string();
        let file_err = |message: String| LayoutError::File {
            path: shown.clone(),
            message,
        };
        let mut rdr = csv::Reader::from_path(path).map_err(|e| file_err(e.to_string()))?;
        let headers = rdr.headers().map_err(|e| file_err(e.to_string()))?.clone();
        let col = |n: &str| {
            headers
                .iter()
                .position(|h| h.trim() == n)
                .ok_or_else(|| file_err(format!("missing column `{n}`")))
        };
        let (ix, iy) = (col("x")?, col("y")?);
        let (mut x, mut y) = (vec![], vec![]);
        for (row, rec) in rdr.records().enumerate() {
            let rec = rec.map_err(|e| file_err(e.to_string()))?;
            let get = |i: usize| -> Result<f64, LayoutError> {
                rec.get(i)
                    .and_then(|s| s.trim().parse().ok())
                    .ok_or_else(|| file_err(format!("row {}: bad number", row + 1)))
            };
            x.push(get(ix)?);
            y.push(get(iy)?);
        }
        Self::new(x, y)
    }

    /// Number of turbines.
    pub fn len(&self) -> usize {
        self.x.len()
    }
    /// Always false: a layout has at least one turbine.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }
    /// East coordinates (m).
    pub fn x(&self) -> &[f64] {
        &self.x
    }
    /// North coordinates (m).
    pub fn y(&self) -> &[f64] {
        &self.y
    }

    /// Centre of the bounding box (m), the rotation centre DYNAMIKS uses (physics-spec §1.2).
    pub fn bbox_centre(&self) -> (f64, f64) {
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for i in 0..self.len() {
            x0 = x0.min(self.x[i]);
            x1 = x1.max(self.x[i]);
            y0 = y0.min(self.y[i]);
            y1 = y1.max(self.y[i]);
        }
        (0.5 * (x0 + x1), 0.5 * (y0 + y1))
    }

    /// Positions in a wind-aligned frame for meteorological wind direction `wd_deg`: the wind
    /// blows along +x and +y is to the left looking downstream. Rotation by θ = wd − 270°
    /// about the bounding-box centre (physics-spec §1.2); the identity for wd = 270.
    pub fn wind_frame(&self, wd_deg: f64) -> (Vec<f64>, Vec<f64>) {
        let (ce, cn) = self.bbox_centre();
        let th = (wd_deg - 270.0).to_radians();
        let (s, c) = th.sin_cos();
        let mut xs = Vec::with_capacity(self.len());
        let mut ys = Vec::with_capacity(self.len());
        for i in 0..self.len() {
            let (de, dn) = (self.x[i] - ce, self.y[i] - cn);
            xs.push(c * de - s * dn + ce);
            ys.push(c * dn + s * de + cn);
        }
        (xs, ys)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coincident_turbines_are_rejected() {
        let e = Layout::new(vec![0.0, 100.0, 0.2], vec![0.0, 0.0, 0.0]).unwrap_err();
        assert_eq!(
            e,
            LayoutError::Coincident {
                a: 0,
                b: 2,
                x: 0.2,
                y: 0.0
            }
        );
        assert!(e.to_string().contains("same spot"));
    }

    #[test]
    fn wind_frame_matches_spec_at_273() {
        // physics-spec §1.2: for wd = 273, WT2 sits at y = +14.65 m and WT1 at −14.65 m.
        let l = Layout::paper(80.0);
        let (_, y) = l.wind_frame(273.0);
        assert!((y[0] + 14.654).abs() < 0.01, "{y:?}");
        assert!((y[1] - 14.654).abs() < 0.01, "{y:?}");
        let (x, y) = l.wind_frame(270.0);
        assert_eq!((x[1], y[1]), (560.0, 0.0));
    }

    #[test]
    fn grid_order() {
        let g = Layout::grid(2, 2, 560.0, 400.0).unwrap();
        assert_eq!(g.x(), &[0.0, 560.0, 0.0, 560.0]);
        assert_eq!(g.y(), &[0.0, 0.0, 400.0, 400.0]);
    }
}
