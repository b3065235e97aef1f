//! Variations of design N for the walk tests.

use linkdyn::quadruped::LegDimensions;

/// Design N with its links r2 … r10 multiplied by `scale`, in that order.
pub fn design_n_scaled(scale: [f64; 9]) -> LegDimensions {
    let n = LegDimensions::design_n();
    LegDimensions {
        r2: n.r2 * scale[0],
        r3: n.r3 * scale[1],
        r4: n.r4 * scale[2],
        r5: n.r5 * scale[3],
        r6: n.r6 * scale[4],
        r7: n.r7 * scale[5],
        r8: n.r8 * scale[6],
        r9: n.r9 * scale[7],
        r10: n.r10 * scale[8],
        ..n
    }
}
