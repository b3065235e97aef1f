//! Gaussian elimination with partial pivoting that skips structural zeros.
//!
//! The Newton–Euler matrix of a linkage has at most six non-zeros per column (two bodies,
//! three rows each) in 3(N − 1) rows, so updating only the non-zero columns of each pivot
//! row makes the factorisation several times cheaper than a dense LU of the same size.

/// A square system, row-major, factorised in place; allocation-free after construction.
#[derive(Debug, Clone)]
pub(crate) struct Elimination {
    n: usize,
    a: Vec<f64>,
    perm: Vec<usize>,
    /// Non-zero columns right of the diagonal of each pivot row (U's pattern), flat.
    nz: Vec<usize>,
    /// Where each pivot row's columns start in `nz` (n + 1 entries after a solve).
    starts: Vec<usize>,
}

/// What the factorisation found: largest / smallest |pivot| (∞ for a zero pivot) and the
/// original row of the smallest pivot.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Pivots {
    pub(crate) ratio: f64,
    pub(crate) weakest_row: usize,
}

impl Elimination {
    pub(crate) fn new(n: usize) -> Self {
        Self {
            n,
            a: vec![0.0; n * n],
            perm: (0..n).collect(),
            nz: Vec::with_capacity(n * n),
            starts: Vec::with_capacity(n + 1),
        }
    }

    pub(crate) fn clear(&mut self) {
        self.a.iter_mut().for_each(|x| *x = 0.0);
    }

    #[inline]
    pub(crate) fn add(&mut self, row: usize, col: usize, value: f64) {
        self.a[row * self.n + col] += value;
    }

    /// Eliminates with partial pivoting and solves A·x = b in one pass: the row operations
    /// are applied to `b` as they are made, then back substitution runs over the non-zero
    /// columns of each pivot row only. `b` becomes x (when the pivots are all non-zero; the
    /// caller checks the ratio first and must not use `b` otherwise).
    #[allow(clippy::needless_range_loop)] // row indices address `a` and `b` together
    pub(crate) fn factor_solve(&mut self, b: &mut [f64]) -> Pivots {
        let n = self.n;
        for (i, p) in self.perm.iter_mut().enumerate() {
            *p = i;
        }
        self.nz.clear();
        self.starts.clear();
        let (mut max_piv, mut min_piv, mut weakest) = (0.0f64, f64::INFINITY, 0usize);
        for k in 0..n {
            let mut p = k;
            let mut best = self.a[k * n + k].abs();
            for r in k + 1..n {
                let v = self.a[r * n + k].abs();
                if v > best {
                    best = v;
                    p = r;
                }
            }
            if p != k {
                let (lo, hi) = self.a.split_at_mut(p * n);
                lo[k * n..k * n + n].swap_with_slice(&mut hi[..n]);
                self.perm.swap(k, p);
                b.swap(k, p);
            }
            max_piv = max_piv.max(best);
            if best < min_piv {
                min_piv = best;
                weakest = self.perm[k];
            }
            let first = self.nz.len();
            self.starts.push(first);
            if best == 0.0 {
                continue;
            }
            for c in k + 1..n {
                if self.a[k * n + c] != 0.0 {
                    self.nz.push(c);
                }
            }
            let inv = 1.0 / self.a[k * n + k];
            let bk = b[k];
            for r in k + 1..n {
                let f = self.a[r * n + k];
                if f != 0.0 {
                    let f = f * inv;
                    for &c in &self.nz[first..] {
                        self.a[r * n + c] -= f * self.a[k * n + c];
                    }
                    b[r] -= f * bk;
                }
            }
        }
        self.starts.push(self.nz.len());
        let ratio = if min_piv > 0.0 {
            max_piv / min_piv
        } else {
            f64::INFINITY
        };
        if ratio.is_finite() {
            for k in (0..n).rev() {
                let mut s = b[k];
                for &c in &self.nz[self.starts[k]..self.starts[k + 1]] {
                    s -= self.a[k * n + c] * b[c];
                }
                b[k] = s / self.a[k * n + k];
            }
        }
        Pivots {
            ratio,
            weakest_row: weakest,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_sparse_permuted_system_and_flags_a_singular_one() {
        let m = [
            [0.0, 2.0, 0.0, 1.0],
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, 3.0, 1.0],
            [4.0, 0.0, 1.0, 0.0],
        ];
        let mut e = Elimination::new(4);
        for (r, row) in m.iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                e.add(r, c, *v);
            }
        }
        let x = [1.0, -2.0, 0.5, 3.0];
        let mut b: Vec<f64> = m
            .iter()
            .map(|row| row.iter().zip(x).map(|(a, b)| a * b).sum())
            .collect();
        assert!(e.factor_solve(&mut b).ratio.is_finite());
        for i in 0..4 {
            assert!((b[i] - x[i]).abs() < 1e-14, "{i}: {}", b[i]);
        }
        e.clear();
        e.add(0, 0, 1.0);
        e.add(1, 0, 2.0);
        e.add(0, 1, 1.0);
        e.add(1, 1, 2.0);
        e.add(2, 2, 1.0);
        e.add(3, 3, 1.0);
        let mut b = [1.0; 4];
        assert!(e.factor_solve(&mut b).ratio.is_infinite());
    }
}
