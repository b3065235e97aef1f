//! `HermiteTable` against functions whose interpolant is known in closed form: a cubic
//! Hermite interpolant of a cubic is the cubic itself (value and slope, anywhere in the
//! table), so every reference here is the polynomial evaluated directly. Several channels
//! side by side, nodes, the ends of a bounded table, the wrap of a periodic one, its limit
//! of 4.5·10¹⁵ intervals, and the panics a caller's bug gets.

use linkdyn::eom::{Extent, HermiteTable};
use linkdyn::Error;

/// Three cubics with every coefficient non-zero, and their derivatives.
fn cubic(channel: usize, x: f64) -> (f64, f64) {
    let [a, b, c, d] = [
        [0.7, -1.3, 2.1, -0.4],
        [-2.5, 0.3, -0.9, 1.7],
        [1.1, 1.9, 0.6, 0.8],
    ][channel];
    (
        a + x * (b + x * (c + x * d)),
        b + x * (2.0 * c + x * 3.0 * d),
    )
}

/// A table of the three cubics on [start, end] with n intervals.
fn table_of_cubics(start: f64, end: f64, n: usize, extent: Extent) -> HermiteTable {
    let mut t = HermiteTable::new(start, end, n, 3, extent).unwrap();
    for k in 0..=n {
        let x = t.node(k);
        for ch in 0..3 {
            let (v, d) = cubic(ch, x);
            t.set(k, ch, v, d);
        }
    }
    t
}

fn close(got: f64, want: f64) -> bool {
    (got - want).abs() <= 1e-12 * (1.0 + want.abs())
}

#[test]
fn the_interpolant_of_a_cubic_is_the_cubic_in_every_channel() {
    let (start, end, n) = (-0.5, 1.5, 7);
    let t = table_of_cubics(start, end, n, Extent::Bounded);
    assert_eq!(
        (t.start(), t.end(), t.intervals(), t.channels(), t.extent()),
        (start, end, n, 3, Extent::Bounded)
    );
    let step = (end - start) / n as f64;
    for k in 0..n {
        assert!(close(t.node(k), start + k as f64 * step), "node {k}");
    }
    assert_eq!(t.node(n), end);
    // The stored pairs come back where they were put.
    for k in [0, 3, n] {
        for ch in 0..3 {
            assert_eq!(t.get(k, ch), cubic(ch, t.node(k)));
        }
    }
    // Both ends, nodes and points between them.
    for x in [
        -0.5,
        -0.41,
        -0.2,
        0.0,
        0.3,
        0.5 + 1e-9,
        0.77,
        1.2,
        1.5 - 1e-12,
        1.5,
    ] {
        let c = t.locate(x).unwrap();
        for ch in 0..3 {
            let (v, d) = cubic(ch, x);
            assert!(
                close(c.value(ch), v),
                "{x}, channel {ch}: {} vs {v}",
                c.value(ch)
            );
            assert!(
                close(c.slope(ch), d),
                "{x}, channel {ch}: {} vs {d}",
                c.slope(ch)
            );
        }
    }
}

#[test]
fn outside_a_bounded_table_is_an_error_carrying_the_numbers() {
    let t = table_of_cubics(-0.5, 1.5, 7, Extent::Bounded);
    for x in [-0.5 - 1e-12, 1.5 + 1e-12, -3.0, 9.0, f64::NAN] {
        match t.locate(x) {
            Err(Error::OutsideTable { theta, start, end }) => {
                assert!(theta == x || (theta.is_nan() && x.is_nan()));
                assert_eq!((start, end), (-0.5, 1.5));
            }
            other => panic!("{x}: {other:?}"),
        }
        let prefix = t.node_integrals(0);
        assert!(matches!(
            t.integral(0, &prefix, x),
            Err(Error::OutsideTable { .. })
        ));
    }
}

/// A periodic table of one period of sin and cos on [1, 1 + 2π): θ any number of periods
/// away, and negative, reads the same interval as its residue.
#[test]
fn a_periodic_table_wraps_theta_into_the_period() {
    use std::f64::consts::TAU;
    let (start, n) = (1.0, 64);
    let mut t = HermiteTable::new(start, start + TAU, n, 2, Extent::Periodic).unwrap();
    for k in 0..=n {
        let x = t.node(k);
        t.set(k, 0, x.sin(), x.cos());
        t.set(k, 1, (2.0 * x).cos(), -2.0 * (2.0 * x).sin());
    }
    assert_eq!(t.extent(), Extent::Periodic);
    // Cubic Hermite error bound Δ⁴/384·max|f⁗| (16 for cos 2θ), and Δ³/24-ish for slopes.
    let step = TAU / n as f64;
    let (bound, slope_bound) = (step.powi(4) / 384.0 * 16.0, step.powi(3) * 8.0 / 10.0);
    for x in [
        1.0,
        1.3,
        2.9,
        -0.2,
        -4.0,
        -17.7,
        25.0,
        103.4,
        start + 3.0 * TAU,
    ] {
        let c = t.locate(x).unwrap();
        let want = [
            (x.sin(), x.cos()),
            ((2.0 * x).cos(), -2.0 * (2.0 * x).sin()),
        ];
        for (ch, (v, d)) in want.into_iter().enumerate() {
            assert!(
                (c.value(ch) - v).abs() < bound,
                "{x}, {ch}: {} vs {v}",
                c.value(ch)
            );
            assert!(
                (c.slope(ch) - d).abs() < slope_bound,
                "{x}, {ch}: {} vs {d}",
                c.slope(ch)
            );
        }
    }
    // A periodic cubic's table repeats the cubic exactly, shifted by whole periods.
    let c = table_of_cubics(0.0, 2.0, 5, Extent::Periodic);
    for x in [0.3, 1.7] {
        for shift in [-6.0, -2.0, 4.0, 10.0] {
            let (a, b) = (c.locate(x).unwrap(), c.locate(x + shift).unwrap());
            let (v, d) = cubic(1, x);
            assert!(
                close(b.value(1), v) && close(a.value(1), v),
                "{x} + {shift}"
            );
            assert!(close(b.slope(1), d), "{x} + {shift}");
        }
    }
}

/// Up to 4.5·10¹⁵ intervals from the start a periodic table answers; at and beyond that,
/// where an interval's fraction is lost, it refuses (value and integral alike).
#[test]
fn a_periodic_table_refuses_theta_at_four_and_a_half_quadrillion_intervals() {
    let t = table_of_cubics(0.0, 4.0, 4, Extent::Periodic); // Δ = 1
    let prefix = t.node_integrals(0);
    for x in [4.5e15, -4.5e15, 1e300, f64::INFINITY, f64::NAN] {
        assert!(
            matches!(t.locate(x), Err(Error::OutsideTable { .. })),
            "{x}"
        );
        assert!(
            matches!(t.integral(0, &prefix, x), Err(Error::OutsideTable { .. })),
            "{x}"
        );
    }
    // 4.4·10¹⁵ is a whole number of periods: the value at the start.
    let c = t.locate(4.4e15).unwrap();
    assert!(close(c.value(2), cubic(2, 0.0).0));
    assert!(t.integral(0, &prefix, 4.4e15).is_ok());
}

#[test]
#[should_panic(expected = "node or channel out of range")]
fn setting_a_channel_the_table_does_not_have_panics() {
    let mut t = HermiteTable::new(0.0, 1.0, 4, 2, Extent::Bounded).unwrap();
    t.set(0, 2, 1.0, 1.0);
}

#[test]
#[should_panic(expected = "node or channel out of range")]
fn setting_a_node_past_the_end_panics() {
    let mut t = HermiteTable::new(0.0, 1.0, 4, 2, Extent::Bounded).unwrap();
    t.set(5, 0, 1.0, 1.0);
}

#[test]
#[should_panic(expected = "node or channel out of range")]
fn reading_a_channel_the_table_does_not_have_panics() {
    let t = HermiteTable::new(0.0, 1.0, 4, 2, Extent::Bounded).unwrap();
    t.get(0, 2);
}

#[test]
#[should_panic(expected = "node or channel out of range")]
fn reading_a_node_past_the_end_panics() {
    let t = HermiteTable::new(0.0, 1.0, 4, 2, Extent::Bounded).unwrap();
    t.get(5, 0);
}

#[test]
#[should_panic(expected = "prefix of another table")]
fn an_integral_with_another_tables_prefix_panics() {
    let t = table_of_cubics(0.0, 1.0, 4, Extent::Bounded);
    let other = table_of_cubics(0.0, 1.0, 5, Extent::Bounded);
    let _ = t.integral(0, &other.node_integrals(0), 0.5);
}

/// The integral of each channel of the cubics' table from the start: the antiderivative,
/// exactly, at every node and between nodes of a table that does not start at 0.
#[test]
fn node_integrals_and_integrals_are_the_cubics_antiderivative() {
    let (start, end, n) = (0.25, 2.0, 5);
    let t = table_of_cubics(start, end, n, Extent::Bounded);
    let anti = |ch: usize, x: f64| {
        let [a, b, c, d] = [
            [0.7, -1.3, 2.1, -0.4],
            [-2.5, 0.3, -0.9, 1.7],
            [1.1, 1.9, 0.6, 0.8],
        ][ch];
        x * (a + x * (b / 2.0 + x * (c / 3.0 + x * d / 4.0)))
    };
    for ch in 0..3 {
        let prefix = t.node_integrals(ch);
        assert_eq!(prefix.len(), n + 1);
        for (k, p) in prefix.iter().enumerate() {
            let want = anti(ch, t.node(k)) - anti(ch, start);
            assert!(close(*p, want), "channel {ch} node {k}: {p} vs {want}");
        }
        for x in [start, 0.6, 1.05, 1.99, end] {
            let want = anti(ch, x) - anti(ch, start);
            let got = t.integral(ch, &prefix, x).unwrap();
            assert!(close(got, want), "channel {ch} at {x}: {got} vs {want}");
        }
    }
}
