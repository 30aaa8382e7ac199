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
    /// A layout description ([`Layout::from_spec`]) is none of the known forms.
    #[error("{message}")]
    Spec { message: String },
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
        // The first non-finite position, and among the finite ones before it the coincident
        // pair (a < b) with the smallest b, then a: what a check of each turbine against all
        // earlier ones in index order reports first. A sweep along x finds the pairs in
        // O(N log N), so that a farm of many thousand turbines is checked at once.
        let bad = (0..x.len()).find(|&i| !x[i].is_finite() || !y[i].is_finite());
        let finite = bad.unwrap_or(x.len());
        let mut order: Vec<usize> = (0..finite).collect();
        order.sort_by(|&i, &j| x[i].total_cmp(&x[j]));
        let mut first: Option<(usize, usize)> = None;
        for (k, &i) in order.iter().enumerate() {
            for &j in order[k + 1..]
                .iter()
                .take_while(|&&j| x[j] - x[i] < MIN_SEPARATION_M)
            {
                if (x[i] - x[j]).hypot(y[i] - y[j]) < MIN_SEPARATION_M {
                    let pair = (i.min(j), i.max(j));
                    if first.is_none_or(|(a, b)| (pair.1, pair.0) < (b, a)) {
                        first = Some(pair);
                    }
                }
            }
        }
        if let Some((a, b)) = first {
            return Err(LayoutError::Coincident {
                a,
                b,
                x: x[b],
                y: y[b],
            });
        }
        if let Some(i) = bad {
            return Err(LayoutError::NonFinite {
                index: i,
                x: x[i],
                y: y[i],
            });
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

    /// A layout from its description, for turbines of rotor diameter `d` (m): `paper` (two
    /// turbines 7 D apart), `NXxNY` (a grid at 7 D × 5 D, e.g. `3x3`), `NXxNY@SXxSY` (a grid
    /// with its spacings in D, e.g. `4x2@6x4`), or the path of a CSV file ([`Layout::load_csv`]).
    /// The one parser of the command line and the Python bindings.
    pub fn from_spec(spec: &str, d: f64) -> Result<Self, LayoutError> {
        let bad = |message: String| LayoutError::Spec { message };
        if spec == "paper" {
            return Ok(Self::paper(d));
        }
        let (grid, spacing) = match spec.split_once('@') {
            Some((g, s)) => (g, Some(s)),
            None => (spec, None),
        };
        if let Some((a, b)) = grid.split_once('x') {
            if let (Ok(nx), Ok(ny)) = (a.parse::<usize>(), b.parse::<usize>()) {
                if nx == 0 || ny == 0 {
                    return Err(bad(format!(
                        "{spec}: a grid needs at least one turbine per side"
                    )));
                }
                let (sx, sy) = match spacing {
                    None => (7.0, 5.0),
                    Some(s) => match s
                        .split_once('x')
                        .map(|(x, y)| (x.parse::<f64>(), y.parse::<f64>()))
                    {
                        Some((Ok(x), Ok(y)))
                            if x.is_finite() && y.is_finite() && x > 0.0 && y > 0.0 =>
                        {
                            (x, y)
                        }
                        _ => return Err(bad(format!(
                            "{spec}: the spacings after `@` must be two positive numbers of rotor diameters, like `@7x5`"
                        ))),
                    },
                };
                return Self::grid(nx, ny, sx * d, sy * d);
            }
        }
        let path = Path::new(spec);
        if !path.is_file() {
            return Err(bad(format!(
                "`{spec}` is neither `paper`, a grid like `3x3` or `3x3@7x5`, nor a CSV file"
            )));
        }
        Self::load_csv(path)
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

    /// Centre of the bounding box (m), the rotation centre DYNAMIKS uses
    /// (docs/physics.md#dwm-frames-and-inflow).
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
    /// about the bounding-box centre (docs/physics.md#dwm-frames-and-inflow); the identity for
    /// wd = 270.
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

    /// The check as first written: each turbine against all earlier ones, in index order.
    fn quadratic_check(x: &[f64], y: &[f64]) -> Result<(), LayoutError> {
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
        Ok(())
    }

    proptest::proptest! {
        #[test]
        fn sweep_reports_what_the_pairwise_check_reports(
            pts in proptest::collection::vec((0u8..12, 0u8..12, 0u8..40), 1..30)
        ) {
            // Coordinates on a 0.7 m lattice, so that close pairs are common; a few NaNs.
            let x: Vec<f64> = pts.iter().map(|p| if p.2 == 0 { f64::NAN } else { p.0 as f64 * 0.7 }).collect();
            let y: Vec<f64> = pts.iter().map(|p| p.1 as f64 * 0.7).collect();
            let expected = quadratic_check(&x, &y);
            let got = Layout::new(x, y).map(|_| ());
            // NaN fields never compare equal: compare the variants' indices.
            proptest::prop_assert_eq!(format!("{:?}", got.err().map(|e| e.to_string())),
                format!("{:?}", expected.err().map(|e| e.to_string())));
        }
    }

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
        // docs/physics.md#dwm-frames-and-inflow: for wd = 273, WT2 sits at y = +14.65 m and WT1
        // at −14.65 m.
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
