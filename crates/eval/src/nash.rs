//! Nash equilibria of two-player zero-sum matrix games, for the Nash-weighted zoo
//! ([`super::Method::Nash`], PSRO-style meta-games on the gauntlet matrix).
//!
//! The row player maximises and the column player minimises xᵀAy over mixtures x, y. The
//! equilibrium is the solution of a linear program (von Neumann): after an affine map of A to
//! B = 1 + (A − min A)/(max A − min A), whose entries lie in [1, 2] so that the game's value
//! is positive, the column player's problem is
//!
//! ```text
//! maximise Σ_j u_j   subject to  B u ≤ 1,  u ≥ 0
//! ```
//!
//! with value 1/Σu and column mixture y = u/Σu; the row player's mixture is the LP's dual
//! (x = w/Σw, w the simplex multipliers of the m constraints, read off the final tableau's
//! objective row at the slack columns). One dense tableau simplex with Bland's rule (smallest
//! index enters, ties in the ratio test leave by smallest basic index) solves both sides; Bland's
//! rule cannot cycle, so it ends in finitely many pivots even on degenerate games. The answer
//! is exact up to rounding: [`Equilibrium::exploitability`] is the certificate, and the tests
//! hold it to ≤ 1e-9 (relative to the payoff range) on random games.
//!
//! When a game has several equilibria the solver returns one vertex of the equilibrium set,
//! the same one for the same matrix (no randomness).
//!
//! ```
//! use eval::nash::solve;
//! // Matching pennies: both players mix 50/50, value 0.
//! let eq = solve(&[vec![1.0, -1.0], vec![-1.0, 1.0]]).unwrap();
//! assert!((eq.row[0] - 0.5).abs() < 1e-12 && (eq.col[0] - 0.5).abs() < 1e-12);
//! assert!(eq.value.abs() < 1e-12);
//! ```

use std::fmt;

/// A Nash equilibrium of a zero-sum matrix game.
#[derive(Debug, Clone, PartialEq)]
pub struct Equilibrium {
    /// The maximising row player's mixture (non-negative, sums to 1).
    pub row: Vec<f64>,
    /// The minimising column player's mixture (non-negative, sums to 1).
    pub col: Vec<f64>,
    /// The game's value xᵀAy at the equilibrium.
    pub value: f64,
}

impl Equilibrium {
    /// How far either player gains by deviating: max_i (Ay)_i − min_j (xᵀA)_j, the sum of
    /// both players' best-response improvements (NashConv). Zero exactly at an equilibrium.
    pub fn exploitability(&self, payoff: &[Vec<f64>]) -> f64 {
        exploitability(payoff, &self.row, &self.col)
    }
}

/// max_i (A y)_i − min_j (xᵀ A)_j for mixtures `row` = x and `col` = y: how much the row player
/// gains by a best response to y plus how much the column player gains by one to x.
pub fn exploitability(payoff: &[Vec<f64>], row: &[f64], col: &[f64]) -> f64 {
    let best_row = payoff
        .iter()
        .map(|r| r.iter().zip(col).map(|(a, y)| a * y).sum::<f64>())
        .fold(f64::NEG_INFINITY, f64::max);
    let n = payoff.first().map_or(0, Vec::len);
    let best_col = (0..n)
        .map(|j| payoff.iter().zip(row).map(|(r, x)| r[j] * x).sum::<f64>())
        .fold(f64::INFINITY, f64::min);
    best_row - best_col
}

/// Why a game cannot be solved.
#[derive(Debug, Clone, PartialEq)]
pub enum NashError {
    /// No rows or no columns.
    Empty,
    /// Rows of different lengths.
    Ragged {
        /// The row that differs.
        row: usize,
    },
    /// A NaN or infinite payoff.
    NotFinite {
        /// Its row.
        row: usize,
        /// Its column.
        col: usize,
    },
    /// The simplex did not finish in its pivot budget (cannot happen with Bland's rule; kept
    /// as a guard against numerical trouble).
    NoConvergence,
}

impl fmt::Display for NashError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            NashError::Empty => write!(f, "the payoff matrix has no rows or no columns"),
            NashError::Ragged { row } => write!(f, "payoff row {row} has a different length"),
            NashError::NotFinite { row, col } => {
                write!(f, "payoff ({row}, {col}) is not finite")
            }
            NashError::NoConvergence => write!(f, "the simplex did not converge"),
        }
    }
}

impl std::error::Error for NashError {}

/// Pivot and sign tolerance of the tableau (entries of B lie in [1, 2]).
const EPS: f64 = 1e-12;

/// A Nash equilibrium of the zero-sum game `payoff` (rows maximise, columns minimise); see the
/// module docs for the method.
pub fn solve(payoff: &[Vec<f64>]) -> Result<Equilibrium, NashError> {
    let m = payoff.len();
    let n = payoff.first().map_or(0, Vec::len);
    if m == 0 || n == 0 {
        return Err(NashError::Empty);
    }
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (i, r) in payoff.iter().enumerate() {
        if r.len() != n {
            return Err(NashError::Ragged { row: i });
        }
        for (j, &a) in r.iter().enumerate() {
            if !a.is_finite() {
                return Err(NashError::NotFinite { row: i, col: j });
            }
            lo = lo.min(a);
            hi = hi.max(a);
        }
    }
    let range = hi - lo;
    if range == 0.0 {
        // Every strategy is an equilibrium: both mix uniformly.
        return Ok(Equilibrium {
            row: vec![1.0 / m as f64; m],
            col: vec![1.0 / n as f64; n],
            value: lo,
        });
    }
    // Tableau: m constraint rows [B | I | 1], objective row [−1 … −1 | 0 … 0 | 0].
    let width = n + m + 1;
    let mut t = vec![0.0; (m + 1) * width];
    for i in 0..m {
        for j in 0..n {
            t[i * width + j] = 1.0 + (payoff[i][j] - lo) / range;
        }
        t[i * width + n + i] = 1.0;
        t[i * width + n + m] = 1.0;
    }
    for j in 0..n {
        t[m * width + j] = -1.0;
    }
    let mut basis: Vec<usize> = (n..n + m).collect();
    let mut pivots = 0;
    let budget = 1000 + 100 * (m + n) * (m + n);
    // Bland: the first column with a negative reduced cost enters.
    while let Some(e) = (0..n + m).find(|&j| t[m * width + j] < -EPS) {
        // Ratio test; ties leave by the smallest basic variable (Bland).
        let mut leave: Option<(usize, f64)> = None;
        for i in 0..m {
            let a = t[i * width + e];
            if a > EPS {
                let ratio = t[i * width + n + m] / a;
                leave = match leave {
                    None => Some((i, ratio)),
                    Some((k, r)) => {
                        let tie = (ratio - r).abs() <= EPS * r.abs().max(1.0);
                        if (tie && basis[i] < basis[k]) || (!tie && ratio < r) {
                            Some((i, ratio))
                        } else {
                            Some((k, r))
                        }
                    }
                };
            }
        }
        // B > 0 keeps the column problem bounded: every column has a positive entry.
        let (l, _) = leave.ok_or(NashError::NoConvergence)?;
        pivot(&mut t, width, m, l, e);
        basis[l] = e;
        pivots += 1;
        if pivots > budget {
            return Err(NashError::NoConvergence);
        }
    }
    let mut u = vec![0.0; n];
    for (i, &b) in basis.iter().enumerate() {
        if b < n {
            u[b] = t[i * width + n + m];
        }
    }
    let mut w: Vec<f64> = (0..m).map(|i| t[m * width + n + i]).collect();
    // Entries within the tolerance of zero are zero (a strategy outside the support).
    for v in u.iter_mut().chain(w.iter_mut()) {
        if *v < EPS {
            *v = 0.0;
        }
    }
    let (su, sw) = (u.iter().sum::<f64>(), w.iter().sum::<f64>());
    if !(su > 0.0 && sw > 0.0) {
        return Err(NashError::NoConvergence);
    }
    let col: Vec<f64> = u.iter().map(|v| v / su).collect();
    let row: Vec<f64> = w.iter().map(|v| v / sw).collect();
    let value = row
        .iter()
        .zip(payoff)
        .map(|(x, r)| x * r.iter().zip(&col).map(|(a, y)| a * y).sum::<f64>())
        .sum();
    Ok(Equilibrium { row, col, value })
}

/// One Gauss–Jordan pivot on (row `l`, column `e`) of the (m + 1) × `width` tableau `t`.
fn pivot(t: &mut [f64], width: usize, m: usize, l: usize, e: usize) {
    let p = t[l * width + e];
    for v in &mut t[l * width..(l + 1) * width] {
        *v /= p;
    }
    t[l * width + e] = 1.0;
    let pivot_row: Vec<f64> = t[l * width..(l + 1) * width].to_vec();
    for i in (0..=m).filter(|&i| i != l) {
        let f = t[i * width + e];
        if f != 0.0 {
            for (v, &pr) in t[i * width..(i + 1) * width].iter_mut().zip(&pivot_row) {
                *v -= f * pr;
            }
            t[i * width + e] = 0.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
    }

    #[test]
    fn rock_paper_scissors_is_uniform_with_value_zero() {
        let a = vec![
            vec![0.0, -1.0, 1.0],
            vec![1.0, 0.0, -1.0],
            vec![-1.0, 1.0, 0.0],
        ];
        let eq = solve(&a).unwrap();
        let third = [1.0 / 3.0; 3];
        assert!(close(&eq.row, &third, 1e-12), "{eq:?}");
        assert!(close(&eq.col, &third, 1e-12), "{eq:?}");
        assert!(eq.value.abs() < 1e-12);
        assert!(eq.exploitability(&a) < 1e-12);
    }

    #[test]
    fn a_dominated_strategy_gets_no_weight() {
        // Row 2 is strictly dominated by row 0; column 2 by column 1 (the minimiser prefers
        // smaller payoffs). What is left is matching pennies shifted by 1.
        let a = vec![
            vec![2.0, 0.0, 3.0],
            vec![0.0, 2.0, 2.5],
            vec![1.5, -1.0, 2.0],
        ];
        let eq = solve(&a).unwrap();
        assert_eq!(eq.row[2], 0.0, "{eq:?}");
        assert_eq!(eq.col[2], 0.0, "{eq:?}");
        assert!(close(&eq.row, &[0.5, 0.5, 0.0], 1e-12), "{eq:?}");
        assert!(close(&eq.col, &[0.5, 0.5, 0.0], 1e-12), "{eq:?}");
        assert!((eq.value - 1.0).abs() < 1e-12);
    }

    #[test]
    fn two_by_two_mixed_solution_by_hand() {
        // A = [[3, −1], [−2, 1]]: no saddle point. The row player's x makes the column player
        // indifferent: 3x − 2(1 − x) = −x + (1 − x) → x = 3/7; the column player's y:
        // 3y − (1 − y) = −2y + (1 − y) → y = 2/7; value 3·(2/7) − 5/7 = 1/7.
        let a = vec![vec![3.0, -1.0], vec![-2.0, 1.0]];
        let eq = solve(&a).unwrap();
        assert!(close(&eq.row, &[3.0 / 7.0, 4.0 / 7.0], 1e-12), "{eq:?}");
        assert!(close(&eq.col, &[2.0 / 7.0, 5.0 / 7.0], 1e-12), "{eq:?}");
        assert!((eq.value - 1.0 / 7.0).abs() < 1e-12);
    }

    #[test]
    fn a_pure_saddle_point_is_found() {
        // Entry (1, 0) = 2 is the minimum of its row and the maximum of its column.
        let a = vec![
            vec![1.0, 5.0, 1.5],
            vec![2.0, 3.0, 4.0],
            vec![0.0, 6.0, -1.0],
        ];
        let eq = solve(&a).unwrap();
        assert_eq!(eq.row, vec![0.0, 1.0, 0.0]);
        assert_eq!(eq.col, vec![1.0, 0.0, 0.0]);
        assert_eq!(eq.value, 2.0);
    }

    #[test]
    fn rectangular_constant_and_one_by_one_games() {
        // 1 × 3: the row player has no choice; the column player picks the smallest entry.
        let eq = solve(&[vec![0.3, -0.2, 0.1]]).unwrap();
        assert_eq!(
            (eq.row.clone(), eq.col.clone()),
            (vec![1.0], vec![0.0, 1.0, 0.0])
        );
        assert!((eq.value + 0.2).abs() < 1e-15);
        // 3 × 1: the row player picks the largest.
        let eq = solve(&[vec![0.3], vec![-0.2], vec![0.4]]).unwrap();
        assert_eq!(eq.row, vec![0.0, 0.0, 1.0]);
        let eq = solve(&[vec![-0.5, -0.5], vec![-0.5, -0.5]]).unwrap();
        assert_eq!((eq.value, eq.row[0], eq.col[1]), (-0.5, 0.5, 0.5));
        assert_eq!(solve(&[vec![7.0]]).unwrap().value, 7.0);
    }

    #[test]
    fn bad_matrices_are_rejected() {
        assert_eq!(solve(&[]), Err(NashError::Empty));
        assert_eq!(solve(&[vec![]]), Err(NashError::Empty));
        assert_eq!(
            solve(&[vec![1.0, 2.0], vec![1.0]]),
            Err(NashError::Ragged { row: 1 })
        );
        assert_eq!(
            solve(&[vec![1.0, f64::NAN]]),
            Err(NashError::NotFinite { row: 0, col: 1 })
        );
    }

    /// Tolerance on the exploitability, relative to the payoff range (plus the payoffs' own
    /// rounding, a few ulps of their magnitude).
    const TOL: f64 = 1e-9;

    fn check(a: &[Vec<f64>]) -> Result<(), TestCaseError> {
        let eq = solve(a).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let range = a
            .iter()
            .flatten()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
                (l.min(v), h.max(v))
            });
        let scale = range.1 - range.0;
        // Rounding of the payoffs themselves: a few ulps of the largest magnitude.
        let ulps = 1e-14 * range.0.abs().max(range.1.abs());
        for p in [&eq.row, &eq.col] {
            prop_assert!(p.iter().all(|&v| v >= 0.0));
            prop_assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
        let e = eq.exploitability(a);
        prop_assert!(e >= -ulps, "negative exploitability {e}");
        prop_assert!(
            e <= TOL * scale + ulps,
            "exploitability {e} of {eq:?} on {a:?}"
        );
        prop_assert!(eq.value >= range.0 - ulps && eq.value <= range.1 + ulps);
        Ok(())
    }

    fn matrix(values: impl Strategy<Value = f64> + Clone) -> impl Strategy<Value = Vec<Vec<f64>>> {
        (1usize..9, 1usize..9).prop_flat_map(move |(m, n)| {
            prop::collection::vec(prop::collection::vec(values.clone(), n), m)
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(500))]

        #[test]
        fn random_games_are_solved_to_tolerance(a in matrix(-1.0f64..1.0)) {
            check(&a)?;
        }

        /// Small integers make ties and degenerate pivots common (Bland's rule's job).
        #[test]
        fn degenerate_integer_games_are_solved(a in matrix((-2i32..3).prop_map(f64::from))) {
            check(&a)?;
        }

        /// Payoffs on the scale of power gains far from zero and of raw watts.
        #[test]
        fn the_scale_of_the_payoffs_does_not_matter(
            a in matrix(-1.0f64..1.0), scale in prop::sample::select(vec![1e-6, 1e6]), shift in -5.0f64..5.0
        ) {
            let b: Vec<Vec<f64>> = a.iter().map(|r| r.iter().map(|v| v * scale + shift).collect()).collect();
            check(&b)?;
        }
    }
}
