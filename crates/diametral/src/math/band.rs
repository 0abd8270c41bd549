//! Square band matrices: storage, products and the solution of `A x = b` by Gaussian
//! elimination with partial pivoting, in memory and time linear in the order.
//!
//! Used by the leg-mass schedule's fixed point ([`crate::motion::run_legs`]), whose Jacobian
//! over the Phase II durations of K cycles is banded (a cycle's duration depends only on the
//! durations of the cycles within N - 2 of it): with a dense K x K matrix and its O(K^3)
//! elimination a 10,000-cycle run had not finished after 600 s and 1.6 GB. Hand-written
//! (~100 lines, no allocation beyond the matrix): the band solvers of the linear-algebra
//! crates come with a LAPACK binding, a heavy dependency for one small system.
//!
//! Layout: row `i` holds columns `i - lower ..= i + lower + upper` (`width` entries; the
//! extra `lower` diagonals above the band take the fill-in of the row exchanges, which with
//! partial pivoting stays within `lower + upper` diagonals above the main one).

/// An `n` x `n` matrix whose entries (i, j) are zero unless `-lower <= j - i <= upper`.
#[derive(Debug, Clone, PartialEq)]
pub struct BandMatrix {
    n: usize,
    lower: usize,
    upper: usize,
    /// Row-major, `n * width` entries; entry (i, j) at `i * width + (j + lower - i)`.
    data: Vec<f64>,
}

impl BandMatrix {
    /// The zero matrix of order `n` with `lower` sub- and `upper` superdiagonals.
    pub fn zeros(n: usize, lower: usize, upper: usize) -> Self {
        Self {
            n,
            lower,
            upper,
            data: vec![0.0; n * (2 * lower + upper + 1)],
        }
    }

    fn width(&self) -> usize {
        2 * self.lower + self.upper + 1
    }

    /// The order n.
    pub fn order(&self) -> usize {
        self.n
    }

    /// The columns of row `i` inside the band.
    pub fn band_of(&self, i: usize) -> std::ops::RangeInclusive<usize> {
        i.saturating_sub(self.lower)..=(i + self.upper).min(self.n.saturating_sub(1))
    }

    /// Whether (i, j) lies in the storage (the band and the fill-in diagonals).
    fn stored(&self, i: usize, j: usize) -> bool {
        j + self.lower >= i && j <= i + self.lower + self.upper && i < self.n && j < self.n
    }

    fn index(&self, i: usize, j: usize) -> usize {
        i * self.width() + (j + self.lower - i)
    }

    /// Entry (i, j) (zero outside the band).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        if self.stored(i, j) {
            self.data[self.index(i, j)]
        } else {
            0.0
        }
    }

    /// Sets entry (i, j), which must lie in the band.
    pub fn set(&mut self, i: usize, j: usize, v: f64) {
        assert!(
            self.band_of(i).contains(&j),
            "({i}, {j}) outside the band of a {}-diagonal band matrix",
            self.lower + self.upper + 1
        );
        let k = self.index(i, j);
        self.data[k] = v;
    }

    /// Row `i` of the band times `x`: sum over the band of row i of A(i, j) x(j).
    pub fn row_dot(&self, i: usize, x: &[f64]) -> f64 {
        self.band_of(i).map(|j| self.get(i, j) * x[j]).sum()
    }

    /// The solution of `A x = b` by Gaussian elimination with partial pivoting (`None` if a
    /// pivot is zero or the solution is not finite).
    pub fn solve(&self, b: &[f64]) -> Option<Vec<f64>> {
        let n = self.n;
        assert_eq!(b.len(), n, "right-hand side of the wrong length");
        let mut a = self.clone();
        let mut b = b.to_vec();
        let reach = self.lower + self.upper;
        for col in 0..n {
            let last_row = (col + self.lower).min(n - 1);
            let piv = (col..=last_row)
                .max_by(|&i, &j| a.get(i, col).abs().total_cmp(&a.get(j, col).abs()))?;
            let p = a.get(piv, col);
            if p == 0.0 || !p.is_finite() {
                return None;
            }
            let last_col = (col + reach).min(n - 1);
            if piv != col {
                // Both rows' nonzeros lie in columns col..=last_col, inside both windows.
                for j in col..=last_col {
                    let (u, v) = (a.index(col, j), a.index(piv, j));
                    a.data.swap(u, v);
                }
                b.swap(col, piv);
            }
            for r in col + 1..=last_row {
                let f = a.get(r, col) / a.get(col, col);
                if f != 0.0 {
                    for j in col..=last_col {
                        let y = a.get(col, j);
                        let k = a.index(r, j);
                        a.data[k] -= f * y;
                    }
                    b[r] -= f * b[col];
                }
            }
        }
        let mut x = vec![0.0; n];
        for i in (0..n).rev() {
            let last_col = (i + reach).min(n - 1);
            let s: f64 = (i + 1..=last_col).map(|j| a.get(i, j) * x[j]).sum();
            x[i] = (b[i] - s) / a.get(i, i);
        }
        x.iter().all(|v| v.is_finite()).then_some(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::math::lcg::Lcg;

    /// Random band systems built from a known solution, with small diagonals so that the
    /// pivoting exchanges rows (and some zero leading entries): the solution recovered.
    #[test]
    fn band_solve_recovers_known_solutions() {
        let mut lcg = Lcg(7);
        for (n, lower, upper) in [
            (1, 0, 0),
            (5, 1, 1),
            (9, 2, 1),
            (40, 1, 1),
            (33, 3, 3),
            (12, 4, 2),
        ] {
            for trial in 0..5 {
                let mut a = BandMatrix::zeros(n, lower, upper);
                for i in 0..n {
                    for j in a.band_of(i) {
                        let v = lcg.signed();
                        // Tiny diagonals, or zero ones at every third row: the elimination
                        // must exchange rows.
                        let zero = if i % 3 == 0 { 0.0 } else { 1.0 };
                        let v = if i == j {
                            v * [1.0, 1e-3, zero][trial % 3]
                        } else {
                            v
                        };
                        a.set(i, j, v);
                    }
                }
                let x: Vec<f64> = (0..n).map(|_| lcg.signed()).collect();
                let b: Vec<f64> = (0..n).map(|i| a.row_dot(i, &x)).collect();
                let Some(s) = a.solve(&b) else {
                    // A random band matrix is singular only by accident: count it a failure
                    // unless it is 1 x 1 with a zero entry.
                    assert!(n == 1 && a.get(0, 0) == 0.0, "n {n} trial {trial}");
                    continue;
                };
                let worst = s
                    .iter()
                    .zip(&x)
                    .map(|(u, v)| (u - v).abs())
                    .fold(0.0, f64::max);
                assert!(
                    worst < 1e-9,
                    "n {n} ({lower}, {upper}) trial {trial}: {worst:e}"
                );
            }
        }
    }

    #[test]
    fn a_singular_band_matrix_has_no_solution() {
        let mut a = BandMatrix::zeros(3, 1, 1);
        for (i, j, v) in [
            (0, 0, 1.0),
            (0, 1, 2.0),
            (1, 0, 2.0),
            (1, 1, 4.0),
            (2, 2, 1.0),
        ] {
            a.set(i, j, v);
        }
        assert!(a.solve(&[1.0, 1.0, 1.0]).is_none());
    }

    #[test]
    fn entries_outside_the_band_are_zero_and_cannot_be_set() {
        let mut a = BandMatrix::zeros(6, 1, 2);
        a.set(3, 2, 1.5);
        a.set(3, 5, -2.0);
        assert_eq!(a.get(3, 2), 1.5);
        assert_eq!(a.get(3, 5), -2.0);
        assert_eq!(a.get(3, 0), 0.0);
        assert_eq!(a.get(0, 5), 0.0);
        assert_eq!(a.band_of(0), 0..=2);
        assert_eq!(a.band_of(5), 4..=5);
        assert!(std::panic::catch_unwind(move || a.set(3, 1, 1.0)).is_err());
    }
}
