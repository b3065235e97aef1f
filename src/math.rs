//! Small numeric helpers shared by the layers: 2-vectors, a one-reduction sin/cos and an
//! allocation-free LU that skips structural zeros.

/// A plane vector, m (or m per unit of input for coefficients).
pub type Vec2 = nalgebra::Vector2<f64>;

/// Rotates `v` by +90°: k × v = (−v_y, v_x).
#[inline]
pub fn perp(v: Vec2) -> Vec2 {
    Vec2::new(-v.y, v.x)
}

/// The length |v| (m, or the unit of v) without the underflow or overflow of squaring its
/// components: `v.norm()` (the same bits) where the largest |component| m lies in
/// 1e-150 ..= 1e150, whose squares are normal numbers; outside, m times |v/m|, so
/// |(1e-200, 0)| = 1e-200 and |(1e200, 1e-200)| = 1e200 where `v.norm()` gives 0 and ∞.
/// 0 for the zero vector; NaN or ∞ for a non-finite v (∞ also when the length itself
/// exceeds `f64::MAX`).
///
/// # Example
/// ```
/// use linkdyn::{length, Vec2};
/// assert!((length(Vec2::new(3e-200, 4e-200)) / 5e-200 - 1.0).abs() < 1e-15);
/// assert_eq!(length(Vec2::new(1e200, 1e-200)), 1e200);
/// ```
pub fn length(v: Vec2) -> f64 {
    let m = v.x.abs().max(v.y.abs());
    if !(m > 0.0 && m.is_finite()) {
        return if v.x.is_nan() || v.y.is_nan() {
            f64::NAN
        } else {
            m
        };
    }
    if (1e-150..=1e150).contains(&m) {
        // Squares in the normal range: the plain norm, so that lengths and directions of
        // ordinary linkages are bit for bit what they were before this function.
        return v.norm();
    }
    m * (v / m).norm()
}

/// Lengths accepted for a linkage's length scale, m: its closed-form dyads solve with
/// squares and reciprocal products of link lengths (|d|², l₁², 1/(l₁·l₂)), which leave
/// f64's normal range outside about 1e-154 ..= 1e154 m (squares of 1e-160 underflow and
/// made a dead point with condition measure NaN). The margin leaves four decades for the
/// ratios between one linkage's links.
pub(crate) const LENGTH_SCALE_RANGE: std::ops::RangeInclusive<f64> = 1e-150..=1e150;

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

/// sin x and cos x (x in rad) with one range reduction, for the closed-form solvers' input
/// angle: `(sin x, cos x)`.
///
/// x = n·π/2 + y with |y| ≤ π/4 + ε (Cody–Waite: π/2 split in three 33-bit parts, the
/// second and third used only when the first leaves fewer than 16 or 49 good bits, i.e.
/// x close to a multiple of π/2; y is carried as a double-double y₀ + y₁), then fdlibm's
/// minimax polynomials for sin and cos on [−π/4, π/4] (degree 13 and 14, each with an
/// error below 2⁻⁵⁸ relative) and a swap by the quadrant n mod 4. The reduction is exact
/// for |x| < 2²⁰·π/2 ≈ 1.65e6 (n·π/2's first part then has at most 53 bits); above
/// [`SIN_COS_LIMIT`], and for ±∞ or NaN, it falls back to [`f64::sin_cos`].
///
/// Accuracy: within 1 ulp of `f64::sin` and `f64::cos` (glibc's on Linux), measured on
/// 4 million seeded arguments — uniform in |x| ≤ 1e6 and in |x| ≤ 10, log-uniform over
/// 1e-9 … 1e6, and the doubles next to k·π/2 up to 1e6 — of which 1.4–3.1 % of the
/// values differ from std's by 1 ulp and none by more, and on zeros, subnormals and the
/// limits (`math::tests::sin_cos_*`); ±0 keep their sign.
// The reduction (`rem_pio2`, fdlibm's e_rem_pio2.c, medium case) and the kernels
// (`kernel_sin`, `kernel_cos`: k_sin.c, k_cos.c) follow fdlibm, with its constants, under
// its notice:
// ====================================================
// Copyright (C) 1993 by Sun Microsystems, Inc. All rights reserved.
//
// Developed at SunSoft, a Sun Microsystems, Inc. business.
// Permission to use, copy, modify, and distribute this
// software is freely granted, provided that this notice
// is preserved.
// ====================================================
// Always inlined: its one caller is on a hot path, and a call costs a spill of the
// caller's live registers.
#[inline(always)]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    if !(x.abs() < SIN_COS_LIMIT) {
        return std_sin_cos(x);
    }
    let (n, y0, y1) = rem_pio2(x);
    let (s, c) = (kernel_sin(y0, y1), kernel_cos(y0, y1));
    match n & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// [`f64::sin_cos`], out of line: a call on [`sin_cos`]'s rare path would make its caller
/// spill registers on the common one.
#[cold]
#[inline(never)]
fn std_sin_cos(x: f64) -> (f64, f64) {
    x.sin_cos()
}

/// Largest |x| (rad) that [`sin_cos`] reduces itself (below 2²⁰·π/2, where the reduction
/// is exact); beyond it, `f64::sin_cos`.
pub(crate) const SIN_COS_LIMIT: f64 = 1.6e6;

/// x = n·π/2 + (y₀ + y₁), |y₀ + y₁| ≤ π/4 + ε, for |x| < 2²⁰·π/2 (fdlibm's medium case).
#[inline]
fn rem_pio2(x: f64) -> (i32, f64, f64) {
    // Round-to-nearest of x·2/π by adding and subtracting 1.5·2⁵² (no SSE4.1 `round`).
    const TO_INT: f64 = 6_755_399_441_055_744.0;
    const INV_PIO2: f64 = f64::from_bits(0x3FE4_5F30_6DC9_C883);
    // π/2 = P1 + P2 + P3 + P3T (P1, P2, P3: 33 bits each, so n·Pk is exact for |n| < 2²⁰).
    const P1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
    const P1T: f64 = f64::from_bits(0x3DD0_B461_1A62_6331);
    const P2: f64 = f64::from_bits(0x3DD0_B461_1A60_0000);
    const P2T: f64 = f64::from_bits(0x3BA3_198A_2E03_7073);
    const P3: f64 = f64::from_bits(0x3BA3_198A_2E00_0000);
    const P3T: f64 = f64::from_bits(0x397B_839A_2520_49C1);
    let exponent = |v: f64| ((v.to_bits() >> 52) & 0x7ff) as i32;
    let shifted = x * INV_PIO2 + TO_INT;
    let f = shifted - TO_INT;
    // n mod 2³² sits in the low bits of the shifted sum (two's complement for n < 0): one
    // move instead of a saturating float-to-int conversion.
    let n = shifted.to_bits() as i32;
    let mut r = x - f * P1;
    let mut w = f * P1T;
    let mut y0 = r - w;
    let ex = exponent(x);
    if ex - exponent(y0) > 16 {
        // Cancellation: x is near a multiple of π/2; take the next 33 bits of π/2.
        let t = r;
        w = f * P2;
        r = t - w;
        w = f * P2T - ((t - r) - w);
        y0 = r - w;
        if ex - exponent(y0) > 49 {
            let t = r;
            w = f * P3;
            r = t - w;
            w = f * P3T - ((t - r) - w);
            y0 = r - w;
        }
    }
    (n, y0, (r - y0) - w)
}

/// sin(y₀ + y₁) for |y₀ + y₁| ≤ π/4 + ε, |y₁| ≤ ulp(y₀)/2 (fdlibm's `__kernel_sin`).
#[inline]
fn kernel_sin(x: f64, y: f64) -> f64 {
    const S1: f64 = f64::from_bits(0xBFC5_5555_5555_5549);
    const S2: f64 = f64::from_bits(0x3F81_1111_1110_F8A6);
    const S3: f64 = f64::from_bits(0xBF2A_01A0_19C1_61D5);
    const S4: f64 = f64::from_bits(0x3EC7_1DE3_57B1_FE7D);
    const S5: f64 = f64::from_bits(0xBE5A_E5E6_8A2B_9CEB);
    const S6: f64 = f64::from_bits(0x3DE5_D93A_5ACF_D57C);
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * x;
    x - ((z * (0.5 * y - v * r) - y) - v * S1)
}

/// cos(y₀ + y₁) for |y₀ + y₁| ≤ π/4 + ε, |y₁| ≤ ulp(y₀)/2 (fdlibm's `__kernel_cos`).
#[inline]
fn kernel_cos(x: f64, y: f64) -> f64 {
    const C1: f64 = f64::from_bits(0x3FA5_5555_5555_554C);
    const C2: f64 = f64::from_bits(0xBF56_C16C_16C1_5177);
    const C3: f64 = f64::from_bits(0x3EFA_01A0_19CB_1590);
    const C4: f64 = f64::from_bits(0xBE92_7E4F_809C_52AD);
    const C5: f64 = f64::from_bits(0x3E21_EE9E_BDB4_B1C4);
    const C6: f64 = f64::from_bits(0xBDA8_FAE9_BE88_38D4);
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + (z * r - x * y))
}

/// Square LU factorisation with partial pivoting, in place, allocation-free after
/// construction, that skips structural zeros.
///
/// Each pivot row updates the rows below it only in its own non-zero columns, and back
/// substitution reads only those, so a sparse matrix (a loop-closure Jacobian, whose loop
/// rows touch only that loop's links; the Newton–Euler matrix of the force analysis, at
/// most six non-zeros per column in 3(N − 1) rows) costs what its fill-in costs rather
/// than n³/3. The skipped products are exact zeros, so the results are the dense
/// elimination's bits (a zero's sign aside: −0 − f·0 can be +0). For n = 2 (the structural
/// solver's reduced Newton) the same operations are unrolled.
#[derive(Debug, Clone)]
pub(crate) struct DenseLu {
    n: usize,
    /// Row-major n×n matrix, overwritten by L (unit lower, below diagonal) and U.
    a: Vec<f64>,
    perm: Vec<usize>,
    /// U's non-zero columns right of the diagonal, pivot row after pivot row (not used by
    /// the unrolled n = 2).
    nz: Vec<usize>,
    /// Where each pivot row's columns start in `nz` (n + 1 entries after a factorisation).
    starts: Vec<usize>,
}

/// What the factorisation found about the matrix.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Pivots {
    /// Largest |pivot| / smallest |pivot| (∞ when a pivot is exactly zero): a cheap
    /// condition measure, which for a well-scaled matrix tracks the 1-norm condition number.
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
            nz: Vec::with_capacity(n * n.saturating_sub(1) / 2),
            starts: Vec::with_capacity(n + 1),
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

    /// Factorises the matrix in place and reports its pivots; [`Self::solve`] then solves
    /// with it, as often as needed.
    pub(crate) fn factor(&mut self) -> Pivots {
        if self.n == 2 {
            return self.factor2();
        }
        self.eliminate(None)
    }

    /// Factorises and solves A·x = b in one pass, the row operations applied to `b` as
    /// they are made: `b` becomes x when the pivot ratio is finite (the caller checks it;
    /// `b` is meaningless otherwise). For one right-hand side, cheaper than
    /// [`Self::factor`] and [`Self::solve`].
    pub(crate) fn factor_solve(&mut self, b: &mut [f64]) -> Pivots {
        let pivots = self.eliminate(Some(&mut *b));
        if pivots.ratio.is_finite() {
            self.back_substitute(&mut b[..self.n]);
        }
        pivots
    }

    /// Gaussian elimination with partial pivoting (the first largest |entry| of the column
    /// pivots), updating only the pivot row's non-zero columns; `rhs` takes the row swaps
    /// and operations as they are made.
    fn eliminate(&mut self, mut rhs: Option<&mut [f64]>) -> Pivots {
        let Self {
            n,
            a,
            perm,
            nz,
            starts,
        } = self;
        let n = *n;
        for (i, p) in perm.iter_mut().enumerate() {
            *p = i;
        }
        nz.clear();
        starts.clear();
        let (mut max_piv, mut min_piv, mut weakest) = (0.0f64, f64::INFINITY, 0usize);
        let mut det_sign = 1.0;
        let a = &mut a[..n * n];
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
                perm.swap(k, p);
                det_sign = -det_sign;
                if let Some(b) = rhs.as_deref_mut() {
                    b.swap(k, p);
                }
            }
            det_sign *= a[k * n + k].signum();
            max_piv = max_piv.max(best);
            if best < min_piv {
                min_piv = best;
                weakest = perm[k];
            }
            let first = nz.len();
            starts.push(first);
            if best == 0.0 {
                det_sign = 0.0;
                continue;
            }
            let (upper, lower) = a.split_at_mut((k + 1) * n);
            let pivot_row = &upper[k * n..k * n + n];
            nz.extend((k + 1..n).filter(|&c| pivot_row[c] != 0.0));
            let cols = &nz[first..];
            let inv = 1.0 / pivot_row[k];
            for (r, row) in (k + 1..).zip(lower.chunks_exact_mut(n)) {
                if row[k] != 0.0 {
                    let f = row[k] * inv;
                    row[k] = f;
                    for &c in cols {
                        row[c] -= f * pivot_row[c];
                    }
                    if let Some(b) = rhs.as_deref_mut() {
                        b[r] -= f * b[k];
                    }
                }
            }
        }
        starts.push(nz.len());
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

    /// Solves U·x = y in place (y becomes x), over U's non-zero columns only.
    fn back_substitute(&self, y: &mut [f64]) {
        let n = self.n;
        for k in (0..n).rev() {
            let row = &self.a[k * n..k * n + n];
            let s = self.nz[self.starts[k]..self.starts[k + 1]]
                .iter()
                .fold(y[k], |s, &c| s - row[c] * y[c]);
            y[k] = s / row[k];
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

    /// Solves A·x = b in place (b becomes x) with the factorisation; `tmp` has length n.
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
            let s = a[i * n..i * n + i]
                .iter()
                .zip(&tmp[..i])
                .fold(tmp[i], |s, (l, x)| s - l * x);
            tmp[i] = s;
        }
        self.back_substitute(tmp);
        b[..n].copy_from_slice(tmp);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place between two finite floats of the same sign
    /// (or zeros): the count of representable numbers between them.
    /// The next double above x (`f64::next_up`, which needs Rust 1.86; the crate's
    /// rust-version is 1.85), for finite x.
    fn next_up(x: f64) -> f64 {
        if x == 0.0 {
            f64::from_bits(1)
        } else if x > 0.0 {
            f64::from_bits(x.to_bits() + 1)
        } else {
            f64::from_bits(x.to_bits() - 1)
        }
    }

    /// The next double below x, for finite x.
    fn next_down(x: f64) -> f64 {
        -next_up(-x)
    }

    fn ulps(a: f64, b: f64) -> u64 {
        let ordered = |v: f64| {
            let bits = v.to_bits() as i64;
            if bits < 0 {
                i64::MIN - bits
            } else {
                bits
            }
        };
        ordered(a).abs_diff(ordered(b))
    }

    /// splitmix64: a seeded, dependency-free source of test arguments.
    struct SplitMix(u64);
    impl SplitMix {
        fn next(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        }
        /// Uniform in [0, 1).
        fn unit(&mut self) -> f64 {
            (self.next() >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// Worst (sin, cos) error in ulps of `sin_cos` against std over `xs`, with its argument,
    /// and how many results differ from std at all.
    fn worst(xs: impl Iterator<Item = f64>) -> (u64, f64, u64, f64, usize) {
        let mut w = (0, 0.0, 0, 0.0, 0);
        for x in xs {
            let (s, c) = sin_cos(x);
            let (es, ec) = (ulps(s, x.sin()), ulps(c, x.cos()));
            w.4 += usize::from(es != 0) + usize::from(ec != 0);
            if es > w.0 {
                w.0 = es;
                w.1 = x;
            }
            if ec > w.2 {
                w.2 = ec;
                w.3 = x;
            }
        }
        w
    }

    #[test]
    fn sin_cos_is_within_one_ulp_of_std() {
        let mut rng = SplitMix(0x005E_ED0F_7216);
        let n = 1_000_000;
        // Uniform in |x| ≤ 1e6 and |x| ≤ 10, log-uniform over 1e-9 … 1e6, both signs.
        let uniform_wide: Vec<f64> = (0..n).map(|_| (rng.unit() * 2.0 - 1.0) * 1e6).collect();
        let uniform_near: Vec<f64> = (0..n).map(|_| (rng.unit() * 2.0 - 1.0) * 10.0).collect();
        let log: Vec<f64> = (0..n)
            .map(|_| {
                let sign = if rng.next() & 1 == 0 { 1.0 } else { -1.0 };
                sign * 10f64.powf(-9.0 + 15.0 * rng.unit())
            })
            .collect();
        // Next to k·π/2 for random k up to 1e6/(π/2): the nearest doubles and a few ulps
        // around them, where the reduction cancels most bits.
        let near_multiples: Vec<f64> = (0..n / 8)
            .flat_map(|_| {
                let k = (rng.unit() * 2.0 - 1.0) * (1e6 / std::f64::consts::FRAC_PI_2);
                let x = k.round() * std::f64::consts::FRAC_PI_2;
                let mut v = x;
                for _ in 0..4 {
                    v = next_down(v);
                }
                (0..8).map(move |i| {
                    let mut u = v;
                    for _ in 0..i {
                        u = next_up(u);
                    }
                    u
                })
            })
            .collect();
        for (name, xs) in [
            ("uniform |x| ≤ 1e6", &uniform_wide),
            ("uniform |x| ≤ 10", &uniform_near),
            ("log-uniform 1e-9 … 1e6", &log),
            ("next to multiples of π/2", &near_multiples),
        ] {
            let (es, xs_, ec, xc, differ) = worst(xs.iter().copied());
            println!(
                "{name}: worst sin {es} ulp at {xs_:e}, worst cos {ec} ulp at {xc:e}; \
                 {differ} of {} values differ from std",
                2 * xs.len()
            );
            assert!(es <= 1, "{name}: sin off by {es} ulp at x = {xs_:e}");
            assert!(ec <= 1, "{name}: cos off by {ec} ulp at x = {xc:e}");
        }
    }

    #[test]
    fn sin_cos_handles_zeros_tiny_huge_and_non_finite_arguments() {
        for x in [
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            5e-324,
            1e-300,
            -1e-20,
            std::f64::consts::FRAC_PI_4,
            -std::f64::consts::FRAC_PI_4,
            std::f64::consts::PI,
            next_down(SIN_COS_LIMIT),
            -next_down(SIN_COS_LIMIT),
        ] {
            let (s, c) = sin_cos(x);
            assert!(ulps(s, x.sin()) <= 1 && ulps(c, x.cos()) <= 1, "x = {x:e}");
            assert_eq!(
                s.is_sign_negative(),
                x.sin().is_sign_negative(),
                "x = {x:e}"
            );
        }
        // Past the limit and for non-finite input: std's own values, bit for bit.
        for x in [SIN_COS_LIMIT, -2e6, 1e22, f64::MAX, f64::INFINITY, f64::NAN] {
            let (s, c) = sin_cos(x);
            let (es, ec) = x.sin_cos();
            assert_eq!(
                (s.to_bits(), c.to_bits()),
                (es.to_bits(), ec.to_bits()),
                "x = {x:e}"
            );
        }
    }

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

    #[test]
    fn lu_solves_a_sparse_permuted_system_in_one_pass_and_flags_a_singular_one() {
        let m = [
            [0.0, 2.0, 0.0, 1.0],
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, 3.0, 1.0],
            [4.0, 0.0, 1.0, 0.0],
        ];
        let x = [1.0, -2.0, 0.5, 3.0];
        let b: Vec<f64> = m
            .iter()
            .map(|row| row.iter().zip(x).map(|(a, b)| a * b).sum())
            .collect();
        let mut lu = DenseLu::new(4);
        for (r, row) in m.iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                lu.add(r, c, *v);
            }
        }
        let mut one_pass = b.clone();
        let piv = lu.factor_solve(&mut one_pass);
        assert!(piv.ratio.is_finite());
        // Two row swaps (0 ↔ 3, then 1 ↔ 3): det = +2.
        assert_eq!(piv.det_sign, 1.0);
        for i in 0..4 {
            assert!((one_pass[i] - x[i]).abs() < 1e-14, "{i}: {}", one_pass[i]);
        }
        // Factor, then solve: the same operations, so the same bits.
        let mut two_pass = b.clone();
        lu.solve(&mut two_pass, &mut [0.0; 4]);
        for i in 0..4 {
            assert_eq!(two_pass[i].to_bits(), one_pass[i].to_bits(), "{i}");
        }
        lu.clear();
        lu.add(0, 0, 1.0);
        lu.add(1, 0, 2.0);
        lu.add(0, 1, 1.0);
        lu.add(1, 1, 2.0);
        lu.add(2, 2, 1.0);
        lu.add(3, 3, 1.0);
        let piv = lu.factor_solve(&mut [1.0; 4]);
        assert!(piv.ratio.is_infinite());
        assert_eq!(piv.det_sign, 0.0);
        assert_eq!(piv.weakest_row, 0);
    }
}
