//! A streamed simulation allocates a fixed amount per run, whatever its length: memory
//! stays bounded when the caller stores no samples.

use linkdyn::integrate::Dopri5Options;
use linkdyn::simulate::{InitialState, Method, Simulation, SimulationOptions};
use linkdyn::BodyId;
use linkdyn::{
    reference, Assembly, GeneralisedEom, Gravity, MassProperties, Torque, TorqueLaw,
    TorsionSpringDamper, Vec2,
};

#[path = "support/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::allocations;

#[test]
fn streamed_run_allocates_the_same_for_any_duration() {
    let (fb, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.5).unwrap();
    let bar =
        |m: f64, l: f64| MassProperties::uniform_bar(m, Vec2::zeros(), Vec2::new(l, 0.0)).unwrap();
    let masses = vec![
        MassProperties::massless(),
        bar(0.1, 0.03),
        bar(0.3, 0.09),
        bar(0.2, 0.07),
    ];
    let motor = TorqueLaw::MotorLine {
        stall_torque: 0.5,
        no_load_speed: 40.0,
    };
    let eom = GeneralisedEom::new(fb, masses)
        .unwrap()
        .with_load(Gravity::down(9.81).unwrap())
        .unwrap()
        .with_load(Torque::new(1, 0, motor).unwrap())
        .unwrap()
        .with_load(TorsionSpringDamper {
            a: BodyId::GROUND,
            b: BodyId::new(3),
            stiffness: 0.0,
            rest_angle: 0.0,
            damping: 2e-4,
        })
        .unwrap();
    let count = |duration: f64, method: Method| {
        let options = SimulationOptions {
            duration,
            output_interval: 1e-3,
            method,
        };
        let sim = Simulation::new(&eom, options).unwrap();
        let mut samples = 0usize;
        let before = allocations();
        let run = sim
            .run_with(InitialState::at_rest(0.5), |_| samples += 1)
            .unwrap();
        let during = allocations() - before;
        assert!(run.stats.accepted > 10);
        (during, samples)
    };
    for method in [Method::default(), Method::Dop853(Dopri5Options::default())] {
        count(0.1, method); // the linkage's solver scratch is made on first use
        let (short, n_short) = count(0.5, method);
        let (long, n_long) = count(5.0, method);
        assert_eq!((n_short, n_long), (501, 5001), "{method:?}");
        assert!(short > 0, "the counter sees the run's buffers");
        assert_eq!(
            short, long,
            "{method:?}: allocations grow with the duration"
        );
    }
}
