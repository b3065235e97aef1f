//! Grashof classes, input ranges and transmission angles on textbook four-bars.

use linkdyn::{Assembly, Error, FourBar, GrashofClass, InputRange, Linkage};
use std::f64::consts::PI;

fn fb(r1: f64, r2: f64, r3: f64, r4: f64) -> FourBar {
    FourBar::new(r1, r2, r3, r4, Assembly::Open).unwrap()
}

#[test]
fn input_range_type_is_nameable_from_the_crate_root() {
    // Regression: `FourBar::input_range` returned a type that no public path named.
    let r: InputRange = fb(0.10, 0.03, 0.09, 0.07).input_range();
    assert_eq!(r, InputRange::FullTurn);
}

#[test]
fn grashof_classes_of_textbook_linkages() {
    // (ground r1, input r2, coupler r3, output r4): s + l vs p + q and which link is s.
    let cases = [
        ((0.10, 0.03, 0.09, 0.07), GrashofClass::CrankRocker),
        ((2.0, 4.0, 5.0, 4.5), GrashofClass::DoubleCrank),
        ((4.0, 4.5, 2.0, 5.0), GrashofClass::DoubleRocker),
        ((4.0, 4.5, 5.0, 2.0), GrashofClass::RockerCrank),
        ((2.0, 1.0, 2.0, 1.0), GrashofClass::ChangePoint), // parallelogram
        ((4.0, 2.0, 3.0, 3.0), GrashofClass::ChangePoint), // s + l = p + q, not a parallelogram
        ((2.0, 3.0, 4.0, 6.0), GrashofClass::NonGrashof),
    ];
    for ((r1, r2, r3, r4), class) in cases {
        assert_eq!(fb(r1, r2, r3, r4).grashof(), class, "{r1} {r2} {r3} {r4}");
    }
}

#[test]
fn input_ranges_follow_the_extreme_positions() {
    assert_eq!(fb(2.0, 4.0, 5.0, 4.5).input_range(), InputRange::FullTurn);
    // Non-Grashof (r1, r2, r3, r4) = (2, 3, 4, 6): the input stops where coupler and
    // rocker are stretched out, |BD| = r3 + r4, and never reaches below |BD| = |r3 − r4|.
    let m = fb(2.0, 3.0, 4.0, 6.0);
    let InputRange::Limited { min_abs, max_abs } = m.input_range() else {
        panic!("limited")
    };
    let bd = |t: f64| (4.0 + 9.0 - 12.0 * t.cos()).sqrt();
    // |BD| at θ = 0 is 1 < |r3 − r4| = 2: the lower limit is where |BD| = 2.
    assert!((bd(min_abs) - 2.0).abs() < 1e-12);
    assert!(max_abs == PI); // |BD| ≤ 5 < r3 + r4 = 10 everywhere
                            // Double rocker (4, 4.5, 2, 5): limited both ways.
    let dr = fb(4.0, 4.5, 2.0, 5.0);
    let InputRange::Limited { min_abs, max_abs } = dr.input_range() else {
        panic!("limited")
    };
    let bd = |t: f64| (16.0 + 20.25 - 36.0 * t.cos()).sqrt();
    assert!((bd(min_abs) - 3.0).abs() < 1e-12);
    assert!((bd(max_abs) - 7.0).abs() < 1e-12);
    // Inside the range it solves; just outside it does not assemble.
    let mid = 0.5 * (min_abs + max_abs);
    assert!(dr.solve_new(mid).is_ok());
    assert!(matches!(
        dr.solve_new(max_abs + 1e-6),
        Err(Error::ClosureFailed { .. })
    ));
    assert!(matches!(
        dr.solve_new(min_abs - 1e-6),
        Err(Error::ClosureFailed { .. })
    ));
}

#[test]
fn transmission_angle_follows_the_law_of_cosines() {
    for (r1, r2, r3, r4) in [(0.10, 0.03, 0.09, 0.07), (2.0, 4.0, 5.0, 4.5)] {
        for asm in [Assembly::Open, Assembly::Crossed] {
            let m = FourBar::new(r1, r2, r3, r4, asm).unwrap();
            for k in 0..72 {
                let t = k as f64 * PI / 36.0;
                let bd2 = r1 * r1 + r2 * r2 - 2.0 * r1 * r2 * t.cos();
                let mu = ((r3 * r3 + r4 * r4 - bd2) / (2.0 * r3 * r4)).acos();
                let got = m.transmission_angle(t).unwrap();
                assert!((got - mu).abs() < 1e-10, "θ = {t}: {got} vs {mu}");
            }
        }
    }
}
