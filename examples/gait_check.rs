use linkdyn::quadruped::*;
fn main() {
    let m = Machine::new(
        LegDimensions::design_n(),
        CrankArrangement::A,
        MassAssumptions::default(),
    )
    .unwrap();
    let g = kinematic_gait(&m, 0.0, 3.0, 0.5f64.to_radians()).unwrap();
    for s in &g.switches {
        println!(
            "turn {:.2} deg {} -> {} x={:.4}",
            s.turn.to_degrees(),
            s.from.abbreviation(),
            s.to.abbreviation(),
            s.foot_x
        );
    }
    println!(
        "advance {:.4} stride {:.4}",
        g.advance_per_turn(),
        g.stride_height()
    );
    let p = g.range(|s| s.pitch.to_degrees());
    println!("pitch {:?}", p);
    let h = g.range(|s| s.crank_axis.y);
    println!("crank h {:?}", h);
    println!(
        "{:?}",
        g.support_sequence()
            .iter()
            .map(|l| l.abbreviation())
            .collect::<Vec<_>>()
    );
}
