use linkdyn::quadruped::*;
fn main() {
    let m = Machine::new(
        LegDimensions::design_n(),
        CrankArrangement::A,
        MassAssumptions::default(),
    )
    .unwrap();
    let t0 = std::time::Instant::now();
    let w = m
        .walk(&WalkOptions {
            duration: 4.0,
            ..Default::default()
        })
        .unwrap();
    println!(
        "elapsed {:?} steps {} switches {}",
        t0.elapsed(),
        w.steps,
        w.switches.len()
    );
    let tail: Vec<_> = w.samples.iter().filter(|s| s.t > 2.5).collect();
    let mean =
        |f: &dyn Fn(&WalkSample) -> f64| tail.iter().map(|s| f(s)).sum::<f64>() / tail.len() as f64;
    println!(
        "mean omega {:.3} mean v {:.4}",
        mean(&|s| s.omega),
        mean(&|s| s.carriage_velocity.x)
    );
    println!("balance err {:e}", w.energy_balance_error);
    for s in w.switches.iter().rev().take(4) {
        println!("{:?}", s);
    }
    let pull =
        w.samples.iter().filter(|s| s.foot_force.y < 0.0).count() as f64 / w.samples.len() as f64;
    println!("pull {pull}");
    let s = &w.samples[3000];
    println!("{:?}", s.foot_force);
    println!("{:?}", s.wheel_force);
}
