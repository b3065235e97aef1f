//! Small numeric helpers shared by the layers: 2-vectors and an allocation-free dense LU.

/// A plane vector, m (or m per unit of input for coefficients).
pub type Vec2 = nalgebra::Vector2<f64>;

/// Rotates `v` by +90°: k × v = (−v_y, v_x).
#[inline]
pub fn perp(v: Vec2) -> Vec2 {
    Vec2::new(-v.y, v.x)
}

/// Rotates `v` by the angle `phi` (rad, counter-clockwise).
#[inline]
pub fn rotate(phi: f64, v: Vec2) -> Vec2 {
    let (s, c) = phi.sin_cos();
    Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// Rotates `v` given the precomputed (sin φ, cos φ).
#[inline]
pub(crate) fn rotate_sc(sc: (f64, f64), v: Vec2) -> Vec2 {
    let (s, c) = sc;
    Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// Dense square LU factorisation with partial pivoting, in place, allocation-free after
/// construction.
#[derive(Debug, Clone)]
pub(crate) struct DenseLu {
    n: usize,
    /// Row-major n×n matrix, overwritten by L (unit lower, below diagonal) and U.
    pub(crate) a: Vec<f64>,
    perm: Vec<usize>,
}

/// What the factorisation found about the matrix.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Pivots {
    /// Largest |pivot| / smallest |pivot| (∞ when a pivot is exactly zero).
    pub(crate) ratio: f64,
    /// Original row index of the smallest pivot.
    pub(crate) weakest_row: usize,
    /// Sign of the determinant (±1; 0 when a pivot is exactly zero).
    pub(crate) det_sign: f64,
}

impl DenseLu {
    pub(crate) fn new(n: usize) -> Self {
        Self {
            n,
            a: vec![0.0; n * n],
            perm: (0..n).collect(),
        }
    }

    #[inline]
    pub(crate) fn set(&mut self, row: usize, col: usize, value: f64) {
        self.a[row * self.n + col] = value;
    }

    #[inline]
    pub(crate) fn add(&mut self, row: usize, col: usize, value: f64) {
        self.a[row * self.n + col] += value;
    }

    pub(crate) fn clear(&mut self) {
        self.a.iter_mut().for_each(|x| *x = 0.0);
    }

    /// Factorises the matrix in place and reports the pivot ratio (a cheap condition
    /// measure: for a well-scaled matrix it tracks the 1-norm condition number).
    pub(crate) fn factor(&mut self) -> Pivots {
        if self.n == 2 {
            return self.factor2();
        }
        let n = self.n;
        for (i, p) in self.perm.iter_mut().enumerate() {
            *p = i;
        }
        let (mut max_piv, mut min_piv, mut weakest) = (0.0f64, f64::INFINITY, 0usize);
        let mut det_sign = 1.0;
        let a = &mut self.a[..n * n];
        for k in 0..n {
            let mut p = k;
            let mut best = a[k * n + k].abs();
            for r in k + 1..n {
                let v = a[r * n + k].abs();
                if v > best {
                    best = v;
                    p = r;
                }
            }
            if p != k {
                let (top, bottom) = a.split_at_mut(p * n);
                top[k * n..k * n + n].swap_with_slice(&mut bottom[..n]);
                self.perm.swap(k, p);
                det_sign = -det_sign;
            }
            det_sign *= a[k * n + k].signum();
            max_piv = max_piv.max(best);
            if best < min_piv {
                min_piv = best;
                weakest = self.perm[k];
            }
            if best == 0.0 {
                det_sign = 0.0;
                continue;
            }
            let inv = 1.0 / a[k * n + k];
            let (upper, lower) = a.split_at_mut((k + 1) * n);
            let pivot_row = &upper[k * n + k + 1..k * n + n];
            for row in lower.chunks_exact_mut(n) {
                let f = row[k] * inv;
                if f != 0.0 {
                    row[k] = f;
                    for (x, &u) in row[k + 1..].iter_mut().zip(pivot_row) {
                        *x -= f * u;
                    }
                }
            }
        }
        let ratio = if min_piv > 0.0 {
            max_piv / min_piv
        } else {
            f64::INFINITY
        };
        Pivots {
            ratio,
            weakest_row: weakest,
            det_sign,
        }
    }

    /// [`Self::factor`] unrolled for n = 2 (the structural solver's reduced Newton): the
    /// same operations in the same order, so the same bits, without the loops' bounds
    /// checks and slicing.
    fn factor2(&mut self) -> Pivots {
        let a: &mut [f64; 4] = match (&mut self.a[..]).try_into() {
            Ok(a) => a,
            Err(_) => unreachable!("a 2 × 2 matrix has 4 entries"),
        };
        let mut perm = [0usize, 1];
        let mut det_sign: f64 = 1.0;
        // Column 0: pivot row 1 only if strictly larger (as the general loop).
        let mut best = a[0].abs();
        let v = a[2].abs();
        if v > best {
            best = v;
            a.swap(0, 2);
            a.swap(1, 3);
            perm.swap(0, 1);
            det_sign = -det_sign;
        }
        det_sign *= a[0].signum();
        let mut max_piv = 0.0f64.max(best);
        let (mut min_piv, mut weakest) = (f64::INFINITY, 0usize);
        if best < min_piv {
            min_piv = best;
            weakest = perm[0];
        }
        if best == 0.0 {
            det_sign = 0.0;
        } else {
            let inv = 1.0 / a[0];
            let f = a[2] * inv;
            if f != 0.0 {
                a[2] = f;
                a[3] -= f * a[1];
            }
        }
        // Column 1.
        let best = a[3].abs();
        det_sign *= a[3].signum();
        max_piv = max_piv.max(best);
        if best < min_piv {
            min_piv = best;
            weakest = perm[1];
        }
        if best == 0.0 {
            det_sign = 0.0;
        }
        self.perm.copy_from_slice(&perm);
        let ratio = if min_piv > 0.0 {
            max_piv / min_piv
        } else {
            f64::INFINITY
        };
        Pivots {
            ratio,
            weakest_row: weakest,
            det_sign,
        }
    }

    #[allow(clippy::needless_range_loop)]
    /// Solves A·x = b in place (b becomes x) with the factorisation; `tmp` has length n.
    #[allow(clippy::needless_range_loop)] // triangular index loops read clearer as ranges
    pub(crate) fn solve(&self, b: &mut [f64], tmp: &mut [f64]) {
        let n = self.n;
        if n == 2 {
            // The loops below unrolled: forward (unit L), then back substitution.
            let a = &self.a[..4];
            let t0 = b[self.perm[0]];
            let t1 = b[self.perm[1]] - a[2] * t0;
            let x1 = t1 / a[3];
            let x0 = (t0 - a[1] * x1) / a[0];
            b[0] = x0;
            b[1] = x1;
            return;
        }
        let (a, tmp) = (&self.a[..n * n], &mut tmp[..n]);
        for (t, &p) in tmp.iter_mut().zip(&self.perm) {
            *t = b[p];
        }
        for i in 0..n {
            let row = &a[i * n..i * n + i];
            let s = row
                .iter()
                .zip(&tmp[..i])
                .fold(tmp[i], |s, (l, x)| s - l * x);
            tmp[i] = s;
        }
        for i in (0..n).rev() {
            let row = &a[i * n + i + 1..i * n + n];
            let s = row
                .iter()
                .zip(&tmp[i + 1..])
                .fold(tmp[i], |s, (u, x)| s - u * x);
            tmp[i] = s / a[i * n + i];
        }
        b[..n].copy_from_slice(tmp);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lu_solves_a_permuted_system() {
        let mut lu = DenseLu::new(3);
        let m = [[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [3.0, 0.0, 1.0]];
        for (r, row) in m.iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                lu.set(r, c, *v);
            }
        }
        let piv = lu.factor();
        assert!(piv.ratio.is_finite());
        let x = [1.0, -2.0, 0.5];
        let mut b: Vec<f64> = m
            .iter()
            .map(|row| row.iter().zip(x).map(|(a, b)| a * b).sum())
            .collect();
        let mut tmp = [0.0; 3];
        lu.solve(&mut b, &mut tmp);
        for i in 0..3 {
            assert!((b[i] - x[i]).abs() < 1e-14);
        }
    }

    #[test]
    fn lu_2x2_pivots_solves_and_reports_a_singular_matrix() {
        let mut lu = DenseLu::new(2);
        // |a10| > |a00|: the rows swap, det = 1·1 − 2·3 = −5 < 0.
        for (r, c, v) in [(0, 0, 1.0), (0, 1, 2.0), (1, 0, 3.0), (1, 1, 1.0)] {
            lu.set(r, c, v);
        }
        let piv = lu.factor();
        assert_eq!(piv.det_sign, -1.0);
        assert!(piv.ratio.is_finite() && piv.ratio >= 1.0);
        let mut b = [1.0 * 0.5 + 2.0 * -1.5, 3.0 * 0.5 + 1.0 * -1.5];
        lu.solve(&mut b, &mut [0.0; 2]);
        assert!((b[0] - 0.5).abs() < 1e-15 && (b[1] + 1.5).abs() < 1e-15);
        lu.clear();
        for (r, c, v) in [(0, 0, 1.0), (0, 1, 2.0), (1, 0, 2.0), (1, 1, 4.0)] {
            lu.set(r, c, v);
        }
        let piv = lu.factor();
        assert_eq!(piv.det_sign, 0.0);
        assert_eq!(piv.ratio, f64::INFINITY);
        assert_eq!(piv.weakest_row, 0);
    }
}
