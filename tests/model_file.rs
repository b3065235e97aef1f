//! Model files: round trip, one malformed file per fault in `tests/data/bad/`, the example
//! file runs, and a fuzz of the reader (the `linkdyn` program's exit status: `tests/cli.rs`).
#![cfg(feature = "serde")]

use linkdyn::model::{
    AdamsSpec, BodyPointSpec, BodySpec, ConstantTorqueSpec, GravitySpec, InitialSpec, InputSpec,
    IntegratorSpec, JointSpec, LoadSpec, MassSpec, ModelFile, PointForceSpec, PrismaticSpec,
    RevoluteSpec, Rk4Spec, RollingSpec, RunSpec, SolverSpec, SpringDamperSpec, TorqueLawSpec,
    TorqueSpec, TorsionSpringDamperSpec,
};
use linkdyn::simulate::Method;
use linkdyn::{Error, Linkage};
use proptest::prelude::*;
use std::path::{Path, PathBuf};

fn example_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/four_bar.json")
}

fn example_text() -> String {
    std::fs::read_to_string(example_path()).unwrap()
}

fn field_of(r: linkdyn::Result<ModelFile>) -> (String, String) {
    match r {
        Err(Error::ModelFile { field, message }) => (field, message),
        other => panic!("expected a model-file error, got {other:?}"),
    }
}

#[test]
fn example_file_round_trips() {
    let file = ModelFile::from_json(&example_text()).unwrap();
    let written = file.to_json().unwrap();
    let again = ModelFile::from_json(&written).unwrap();
    assert_eq!(again, file);
    assert_eq!(again.to_json().unwrap(), written);
}

/// A slider-crank using every load kind and the RK4 integrator.
fn slider_crank_file() -> ModelFile {
    let mass = |m: f64, x: f64, j: f64| {
        Some(MassSpec {
            mass: m,
            cg: [x, 0.0],
            inertia: j,
        })
    };
    ModelFile {
        version: 1,
        name: "slider-crank".into(),
        description: "A slider-crank with every load kind.\nTwo lines, \"quoted\".".into(),
        bodies: vec![
            BodySpec {
                name: "ground".into(),
                angle: 0.0,
                mass: None,
                points: Default::default(),
            },
            BodySpec {
                name: "crank".into(),
                angle: 0.3,
                mass: mass(0.5, 0.02, 1e-4),
                points: Default::default(),
            },
            BodySpec {
                name: "rod".into(),
                angle: -0.06,
                mass: mass(0.3, 0.06, 4e-4),
                points: [
                    ("rod_middle".to_string(), [0.06, 0.0]),
                    ("rod_side".into(), [0.03, 0.01]),
                ]
                .into(),
            },
            BodySpec {
                name: "piston".into(),
                angle: 0.0,
                mass: mass(0.4, 0.0, 0.0),
                points: [("piston_top".to_string(), [0.0, 0.02])].into(),
            },
        ],
        joints: vec![
            JointSpec::Revolute(RevoluteSpec {
                a: 0,
                point_a: [0.0, 0.0],
                b: 1,
                point_b: [0.0, 0.0],
                assembly: None,
            }),
            JointSpec::Revolute(RevoluteSpec {
                a: 1,
                point_a: [0.04, 0.0],
                b: 2,
                point_b: [0.0, 0.0],
                assembly: None,
            }),
            JointSpec::Revolute(RevoluteSpec {
                a: 2,
                point_a: [0.12, 0.0],
                b: 3,
                point_b: [0.0, 0.0],
                assembly: None,
            }),
            JointSpec::Prismatic(PrismaticSpec {
                a: 0,
                point_a: [0.0, 0.0],
                direction: [1.0, 0.0],
                b: 3,
                point_b: [0.0, 0.0],
                slide: 0.158,
            }),
        ],
        input: InputSpec {
            joint: 0,
            theta: 0.3,
        },
        solver: SolverSpec::default(),
        loads: vec![
            LoadSpec::Gravity(GravitySpec {
                g: 9.81,
                slope: 0.1,
            }),
            LoadSpec::Torque(TorqueSpec {
                on: 1,
                reaction: 0,
                law: TorqueLawSpec::Constant(ConstantTorqueSpec { torque: 0.2 }),
            }),
            LoadSpec::PointForce(PointForceSpec {
                body: 3,
                point: [0.0, 0.0],
                force: [-1.0, 0.0],
            }),
            LoadSpec::SpringDamper(SpringDamperSpec {
                a: BodyPointSpec {
                    body: 0,
                    point: [0.3, 0.0],
                },
                b: BodyPointSpec {
                    body: 3,
                    point: [0.0, 0.0],
                },
                stiffness: 20.0,
                free_length: 0.15,
                damping: 0.5,
            }),
            LoadSpec::TorsionSpringDamper(TorsionSpringDamperSpec {
                a: 0,
                b: 1,
                stiffness: 0.0,
                rest_angle: 0.0,
                damping: 1e-3,
            }),
        ],
        initial: InitialSpec {
            t: 0.0,
            theta: 0.3,
            omega: 5.0,
        },
        run: RunSpec {
            duration: 0.5,
            output_interval: 0.01,
            integrator: IntegratorSpec::Rk4(Rk4Spec {
                step: 1e-4,
                max_steps: 100_000,
            }),
            table: None,
        },
    }
}

#[test]
fn every_load_kind_round_trips_and_runs() {
    let file = slider_crank_file();
    let text = file.to_json().unwrap();
    assert_eq!(ModelFile::from_json(&text).unwrap(), file);
    let model = file.build().unwrap();
    assert_eq!(model.eom.loads().len(), 5);
    assert_eq!(model.eom.linkage().body_count(), 4);
    let run = model.simulation().unwrap().run(model.initial).unwrap();
    assert_eq!(run.samples.len(), 51);
    assert!(
        run.relative_balance_error() < 1e-9,
        "{:e}",
        run.relative_balance_error()
    );
}

#[test]
fn description_and_points_round_trip_and_reach_the_model() {
    let file = slider_crank_file();
    let text = file.to_json().unwrap();
    assert!(text.contains("\"description\": \"A slider-crank"), "{text}");
    assert!(text.contains("\"rod_middle\""), "{text}");
    let again = ModelFile::from_json(&text).unwrap();
    assert_eq!(again.description, file.description);
    assert_eq!(again.bodies[2].points, file.bodies[2].points);
    assert_eq!(again, file);
    let model = again.build().unwrap();
    let points: Vec<(&str, usize, [f64; 2])> = model
        .points
        .iter()
        .map(|p| (p.name.as_str(), p.body.index(), [p.local.x, p.local.y]))
        .collect();
    assert_eq!(
        points,
        [
            ("rod_middle", 2, [0.06, 0.0]),
            ("rod_side", 2, [0.03, 0.01]),
            ("piston_top", 3, [0.0, 0.02])
        ]
    );
    // Absent, they are not written: a file without them reads and writes as before.
    let mut plain = file.clone();
    plain.description.clear();
    plain.bodies.iter_mut().for_each(|b| b.points.clear());
    let text = plain.to_json().unwrap();
    assert!(
        !text.contains("description") && !text.contains("points"),
        "{text}"
    );
    assert_eq!(ModelFile::from_json(&text).unwrap(), plain);
}

#[test]
fn bad_point_names_and_values_are_refused_naming_the_point() {
    let with = |body: usize, name: &str, p: &str| {
        let mut v: serde_json::Value = serde_json::from_str(&example_text()).unwrap();
        let pt: serde_json::Value = serde_json::from_str(p).unwrap();
        v["bodies"][body]["points"][name] = pt;
        ModelFile::from_json(&v.to_string())
    };
    let (field, message) = field_of(with(3, "tip,x", "[0.0, 0.0]"));
    assert_eq!(field, "bodies[3].points.tip,x", "{message}");
    let (field, message) = field_of(with(3, "coupler_tip", "[0.0, 0.0]"));
    assert_eq!(field, "bodies[3].points.coupler_tip");
    assert!(message.contains("body 2"), "{message}");
    let (field, _) = field_of(with(1, "pin", "[0.0]"));
    assert!(field.starts_with("bodies[1].points"), "{field}");
    let (field, _) = field_of(with(1, "pin", "\"here\""));
    assert!(field.starts_with("bodies[1].points"), "{field}");
    assert!(with(1, "crank_pin", "[0.03, 0.0]").is_ok());
}

#[test]
fn a_rolling_pair_round_trips_through_json() {
    let joint = JointSpec::Rolling(RollingSpec {
        line: 0,
        point: [0.0, 0.0],
        direction: [1.0, 0.0],
        disc: 2,
        centre: [0.0, 0.0],
        radius: 0.034,
        contact_at_zero: -0.12,
    });
    let text = serde_json::to_string(&joint).unwrap();
    assert!(text.contains(r#""kind":"rolling""#), "{text}");
    assert_eq!(serde_json::from_str::<JointSpec>(&text).unwrap(), joint);
}

/// Each malformed file and the field its error must name.
const BAD: &[(&str, &str)] = &[
    ("adams_order_too_high.json", "run.integrator.max_order"),
    ("all_massless.json", "bodies"),
    ("atol_below_resolution.json", "run.integrator.atol[0]"),
    ("does_not_assemble.json", "input.theta"),
    ("dop853_max_order.json", "run.integrator.max_order"),
    ("dop853_zero_atol.json", "run.integrator.atol[0]"),
    ("duplicate_duration.json", "run.duration"),
    ("duplicate_joint_field.json", "joints[1].b"),
    ("duplicate_run.json", "run"),
    ("ground_with_mass.json", "bodies[0].mass"),
    ("initial_far_away.json", "initial.theta"),
    ("input_joint_unknown.json", "input.joint"),
    ("joint_to_itself.json", "joints[2].b"),
    ("lengths_scaled_1e-160.json", "joints"),
    ("lengths_scaled_1e-170.json", "joints"),
    ("missing_field.json", "bodies[2].name"),
    ("missing_joint_point.json", "joints[1].point_b"),
    ("missing_version.json", "version"),
    ("mobility_two.json", "joints"),
    ("mobility_zero.json", "joints"),
    ("nan_literal.json", "line 141, column 20"),
    ("nan_string.json", "loads[3].stiffness"),
    ("negative_body_index.json", "joints[0].a"),
    ("negative_damping.json", "loads[2].damping"),
    ("negative_duration.json", "run.duration"),
    ("negative_gravity.json", "loads[0].g"),
    ("negative_inertia.json", "bodies[1].mass.inertia"),
    ("negative_mass.json", "bodies[2].mass.mass"),
    ("negative_rtol.json", "run.integrator.rtol"),
    ("negative_stiffness.json", "loads[3].stiffness"),
    ("not_an_object.json", "(top level)"),
    ("number_out_of_range.json", "line 141, column 24"),
    ("rk4_step_longer_than_run.json", "run.integrator.step"),
    ("syntax_error.json", "line 13, column 9"),
    ("too_many_samples.json", "run.output_interval"),
    ("truncated.json", "line 80, column 8"),
    ("unknown_body_index.json", "joints[2].b"),
    ("unknown_field.json", "run.durration"),
    ("unknown_joint_kind.json", "joints[1].kind"),
    ("unknown_load_body.json", "loads[1].on"),
    ("unknown_load_field.json", "loads[0].gee"),
    ("wrong_type.json", "run.duration"),
    ("wrong_version.json", "version"),
    ("zero_direction.json", "joints[3].direction"),
    ("zero_length.json", "bodies[1]"),
    ("zero_max_steps.json", "run.integrator.max_steps"),
    ("zero_no_load_speed.json", "loads[1].law.no_load_speed"),
    ("zero_output_interval.json", "run.output_interval"),
    ("zero_radius_rolling.json", "joints[3].radius"),
];

fn bad_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bad")
}

#[test]
fn every_malformed_file_names_its_field() {
    let mut listed: Vec<String> = std::fs::read_dir(bad_dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    listed.sort();
    let mut table: Vec<String> = BAD.iter().map(|(f, _)| f.to_string()).collect();
    table.sort();
    assert_eq!(listed, table, "every file in tests/data/bad has an entry");
    for (file, expected) in BAD {
        let (field, message) = field_of(ModelFile::read(&bad_dir().join(file)));
        assert_eq!(&field, expected, "{file}: {message}");
        assert!(!message.is_empty() && !message.contains('\n'), "{file}");
    }
}

#[test]
fn a_key_given_twice_is_an_error_naming_it_and_its_line() {
    // serde_json alone keeps the second value: a 20 s run where the file says 2 s.
    for (file, key, line) in [
        ("duplicate_duration.json", "duration", "line 33,"),
        ("duplicate_run.json", "run", "line 36,"),
        ("duplicate_joint_field.json", "b", "line 15,"),
    ] {
        let (_, message) = field_of(ModelFile::read(&bad_dir().join(file)));
        assert!(
            message.contains(&format!("duplicate key `{key}`")) && message.contains(line),
            "{file}: {message}"
        );
    }
}

#[test]
fn integrator_settings_that_cannot_work_are_refused_on_reading() {
    for (file, words) in [
        ("atol_below_resolution.json", &["1e-300", "1e-15"][..]),
        (
            "rk4_step_longer_than_run.json",
            &["10 s", "run.duration = 2 s"],
        ),
        ("zero_max_steps.json", &["got 0"]),
        (
            "too_many_samples.json",
            &[
                "run.duration = 10 s",
                "run.output_interval = 1e-12 s",
                "10000000",
            ],
        ),
    ] {
        let (_, message) = field_of(ModelFile::read(&bad_dir().join(file)));
        assert!(
            words.iter().all(|w| message.contains(w)),
            "{file}: {message}"
        );
    }
}

#[test]
fn a_tolerance_finer_than_f64_is_a_step_size_underflow_at_the_start_in_code() {
    // Through the API (no file check) the scaled norms overflowed and the first trial
    // step spanned the whole run: "more than 10⁶ continuation steps" at θ = 1.2e6.
    let model = ModelFile::read(&example_path()).unwrap().build().unwrap();
    let method = linkdyn::simulate::Method::Dopri5(linkdyn::integrate::Dopri5Options {
        rtol: 0.0,
        atol: [1e-300, 1e-300],
        ..Default::default()
    });
    let options = linkdyn::simulate::SimulationOptions {
        method,
        ..model.options
    };
    let sim = linkdyn::simulate::Simulation::new(&model.eom, options).unwrap();
    let failure = sim.run(model.initial).unwrap_err();
    assert!(
        matches!(failure.error, Error::StepSizeUnderflow { t, .. } if t == 0.0),
        "{}",
        failure.error
    );
}

#[test]
fn a_pose_where_the_inertia_vanishes_ends_the_run_with_it() {
    // The force drives the piston inwards; at the inner dead centre (θ = π) the piston
    // stands still while the crank turns, so I = m·h² → 0 and θ̇ → ∞. Before, the run
    // ended in a step-size underflow at θ̇ = 9.4e6 rad/s.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/vanishing_inertia.json");
    let model = ModelFile::read(&path).unwrap().build().unwrap();
    let clock = std::time::Instant::now();
    let failure = model.simulation().unwrap().run(model.initial).unwrap_err();
    let elapsed = clock.elapsed();
    match failure.error {
        Error::VanishingInertia {
            theta,
            inertia,
            scale,
            limit,
        } => {
            assert!((theta - std::f64::consts::PI).abs() < 1e-3, "θ = {theta}");
            assert!(
                inertia > 0.0 && inertia < limit * scale,
                "{inertia:e} {scale:e}"
            );
        }
        other => panic!("expected VanishingInertia, got {other}"),
    }
    assert!(
        failure.error.to_string().contains("θ = 3.14"),
        "{}",
        failure.error
    );
    assert!(
        !failure.samples.is_empty() && failure.t < 0.3,
        "{}",
        failure.t
    );
    assert!(elapsed.as_secs_f64() < 1.0, "{elapsed:?}");
    // Late in a run the smallest step (1e-14·t) gives out first, at θ = π − 2.4e-4: the
    // step-size underflow there is named for its cause.
    let mut late = model.initial;
    late.t = 1e4;
    let failure = model.simulation().unwrap().run(late).unwrap_err();
    assert!(
        matches!(failure.error, Error::VanishingInertia { theta, limit, .. }
            if (theta - std::f64::consts::PI).abs() < 1e-3 && limit == 1e-6),
        "{}",
        failure.error
    );
}

#[test]
fn lengths_whose_squares_underflow_are_refused_naming_the_length_scale() {
    // 1e-160 was a dead point with condition measure NaN (|d|² underflowing in the dyad),
    // 1e-170 "all 2 pivots coincide" (their distance squared underflowing to 0).
    for file in ["lengths_scaled_1e-160.json", "lengths_scaled_1e-170.json"] {
        let (_, message) = field_of(ModelFile::read(&bad_dir().join(file)));
        assert!(
            message.contains("linkage length scale") && message.contains("1e-150"),
            "{file}: {message}"
        );
        assert!(
            !message.contains("NaN") && !message.contains("coincide"),
            "{file}: {message}"
        );
    }
}

#[test]
fn a_prismatic_direction_far_from_unit_length_is_normalised() {
    // [1e-200, 0] was refused as of zero length, [1e200, 1e-200] as infinite.
    let run = |direction: [f64; 2]| {
        let mut file = slider_crank_file();
        let JointSpec::Prismatic(p) = &mut file.joints[3] else {
            panic!("joint 3 is the slide")
        };
        p.direction = direction;
        let model = file.build().unwrap();
        model
            .simulation()
            .unwrap()
            .run(model.initial)
            .unwrap()
            .samples
    };
    let unit = run([1.0, 0.0]);
    assert_eq!(run([1e-200, 0.0]), unit);
    assert_eq!(run([1e200, 1e-200]), unit);
    assert_eq!(run([5e-324, 0.0]), unit);
}

#[test]
fn deep_nesting_is_a_syntax_error_not_a_stack_overflow() {
    // The duplicate-key pass recurses per level: serde_json's depth limit bounds it.
    let text = format!("{}{}", "[".repeat(100_000), "]".repeat(100_000));
    let (field, message) = field_of(ModelFile::from_json(&text));
    assert!(field.starts_with("line 1, column "), "{field}");
    assert!(message.contains("recursion limit"), "{message}");
    let text = format!("{}1{}", r#"{"a":"#.repeat(100_000), "}".repeat(100_000));
    let (field, _) = field_of(ModelFile::from_json(&text));
    assert!(field.starts_with("line 1, column "), "{field}");
}

#[test]
fn a_byte_order_mark_is_skipped() {
    let plain = ModelFile::from_json(&example_text()).unwrap();
    let with_bom = format!("\u{feff}{}", example_text());
    assert_eq!(ModelFile::from_json(&with_bom).unwrap(), plain);
    let mut bytes = b"\xEF\xBB\xBF".to_vec();
    bytes.extend_from_slice(example_text().as_bytes());
    assert_eq!(ModelFile::from_slice(&bytes).unwrap(), plain);
    // Only one, and only at the start: a second is not JSON.
    let (field, _) = field_of(ModelFile::from_json(&format!("\u{feff}{with_bom}")));
    assert_eq!(field, "line 1, column 1");
}

#[test]
fn example_file_runs_and_balances() {
    let model = ModelFile::read(&example_path()).unwrap().build().unwrap();
    let run = model.simulation().unwrap().run(model.initial).unwrap();
    assert_eq!(run.samples.len(), 201);
    assert!(
        run.samples.last().unwrap().theta > 10.0,
        "the motor turns the crank"
    );
    assert!(
        run.relative_balance_error() < 1e-9,
        "{:e}",
        run.relative_balance_error()
    );
}

#[test]
fn the_dop853_example_round_trips_and_balances() {
    // The crank-rocker example runs Adams (the fastest to 1e-6 rad); as DOP853 here.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/crank_rocker_2s.json");
    let text = std::fs::read_to_string(path).unwrap();
    let text = text.replace(
        r#""method": "adams", "rtol": 1e-9"#,
        r#""method": "dop853", "rtol": 1e-10"#,
    );
    let file = ModelFile::from_json(&text).unwrap();
    let text = file.to_json().unwrap();
    assert!(text.contains(r#""method": "dop853""#), "{text}");
    assert_eq!(ModelFile::from_json(&text).unwrap(), file);
    let model = file.build().unwrap();
    assert!(matches!(model.options.method, Method::Dop853(o) if o.rtol == 1e-10));
    let run = model.simulation().unwrap().run(model.initial).unwrap();
    assert_eq!(run.samples.len(), 201);
    assert!(
        run.relative_balance_error() < 1e-8,
        "{:e}",
        run.relative_balance_error()
    );
}

#[test]
fn the_example_with_the_adams_integrator_round_trips_agrees_and_balances() {
    let dopri = ModelFile::read(&example_path()).unwrap();
    let mut adams = dopri.clone();
    adams.run.integrator = IntegratorSpec::Adams(AdamsSpec {
        rtol: 1e-10,
        atol: [1e-10, 1e-10],
        max_step: None,
        max_steps: 100_000,
        max_order: 12,
    });
    let text = adams.to_json().unwrap();
    assert!(text.contains(r#""method": "adams""#), "{text}");
    assert_eq!(ModelFile::from_json(&text).unwrap(), adams);
    let last = |file: &ModelFile| {
        let model = file.build().unwrap();
        let run = model.simulation().unwrap().run(model.initial).unwrap();
        assert!(
            run.relative_balance_error() < 1e-9,
            "{:e}",
            run.relative_balance_error()
        );
        run.samples.last().unwrap().clone()
    };
    let (a, d) = (last(&adams), last(&dopri));
    assert!(
        (a.theta - d.theta).abs() < 1e-7,
        "{} vs {}",
        a.theta,
        d.theta
    );
    assert!(
        (a.omega - d.omega).abs() < 1e-6,
        "{} vs {}",
        a.omega,
        d.omega
    );
}

/// The reader's contract on any input: no panic; an error is a model-file error that names
/// a field or a position.
fn assert_reader_contract(bytes: &[u8]) -> Result<(), TestCaseError> {
    match ModelFile::from_slice(bytes) {
        Ok(_) => Ok(()),
        Err(Error::ModelFile { field, message }) => {
            prop_assert!(!field.is_empty() && !message.is_empty());
            Ok(())
        }
        Err(other) => Err(TestCaseError::fail(format!(
            "not a model-file error: {other}"
        ))),
    }
}

/// The example with every number replaced by one of `numbers` (cycled).
fn with_numbers(numbers: &[(u8, f64)]) -> String {
    fn walk(v: &mut serde_json::Value, numbers: &[(u8, f64)], k: &mut usize) {
        match v {
            serde_json::Value::Number(n) => {
                let (kind, x) = numbers[*k % numbers.len()];
                *k += 1;
                *v = if n.is_u64() && kind % 4 != 0 {
                    serde_json::Value::from((x.abs() as u64) % 6)
                } else {
                    serde_json::Number::from_f64(x).map_or(serde_json::Value::from(0), Into::into)
                };
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(|x| walk(x, numbers, k)),
            serde_json::Value::Object(o) => o.values_mut().for_each(|x| walk(x, numbers, k)),
            _ => {}
        }
    }
    let mut v: serde_json::Value = serde_json::from_str(&example_text()).unwrap();
    if let Some(o) = v.as_object_mut() {
        o.remove("version");
        walk(&mut v, numbers, &mut 0);
        v["version"] = 1.into();
    }
    v.to_string()
}

fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -1.0..1.0f64,
        2 => -100.0..100.0f64,
        1 => Just(0.0),
        3 => any::<f64>(),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4000, ..ProptestConfig::default() })]

    #[test]
    fn reader_survives_arbitrary_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        assert_reader_contract(&bytes)?;
    }

    #[test]
    fn reader_survives_valid_json_with_random_numbers(
        numbers in proptest::collection::vec((any::<u8>(), number()), 1..80)
    ) {
        assert_reader_contract(with_numbers(&numbers).as_bytes())?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn truncated_files_give_their_position(fraction in 0.0..1.0f64) {
        let text = example_text();
        let body = text.trim_end();
        let cut = ((body.len() as f64 * fraction) as usize).min(body.len() - 1);
        let cut = (0..=cut).rev().find(|&i| body.is_char_boundary(i)).unwrap_or(0);
        let (field, _) = field_of(ModelFile::from_json(&body[..cut]));
        prop_assert!(field.starts_with("line "), "{field}");
    }
}
