//! Bad input gives a clear error value: malformed models, non-finite parameters, states and
//! inputs, wrong lengths, and a Newton solve that cannot converge.

use task2morph::sim::testbeds::pendulum;
use task2morph::sim::{
    BodySpec, Integrator, JointKind, LinkSpec, ModelBuilder, RecordOptions, SimError, simulate,
};

fn message(e: SimError) -> String {
    e.to_string()
}

#[test]
fn joint_without_a_parent_is_rejected() {
    let mut b = ModelBuilder::new();
    b.add_link(LinkSpec::new(
        "orphan",
        Some(3),
        JointKind::Fixed,
        [0.0; 3],
        BodySpec::point(1.0, 1.0),
    ));
    let msg = message(b.build().unwrap_err());
    assert!(msg.contains("orphan") && msg.contains("parent 3"), "{msg}");
}

#[test]
fn non_positive_mass_is_rejected() {
    let mut b = ModelBuilder::new();
    b.add_link(LinkSpec::new(
        "light",
        None,
        JointKind::Revolute {
            axis: [0.0, 0.0, 1.0],
        },
        [0.0; 3],
        BodySpec::point(0.0, 1.0),
    ));
    let msg = message(b.build().unwrap_err());
    assert!(
        msg.contains("non-positive mass") && msg.contains("light"),
        "{msg}"
    );
}

#[test]
fn non_unit_axis_is_rejected() {
    let mut b = ModelBuilder::new();
    b.add_link(LinkSpec::new(
        "bent",
        None,
        JointKind::Revolute {
            axis: [0.0, 0.5, 0.0],
        },
        [0.0; 3],
        BodySpec::point(1.0, 1.0),
    ));
    let msg = message(b.build().unwrap_err());
    assert!(
        msg.contains("non-unit axis") && msg.contains("bent"),
        "{msg}"
    );
}

#[test]
fn nan_parameters_states_and_inputs_are_rejected() {
    let m = pendulum(1.0, 1.0, 0.1, 0.0, Integrator::Bdf2, 1e-2).unwrap();
    let mut d = m.params.clone();
    d.mass[0] = f64::NAN;
    let msg = message(m.with_params(d).unwrap_err());
    assert!(
        msg.contains("non-finite") && msg.contains("design"),
        "{msg}"
    );
    let msg = message(
        simulate(
            &m,
            &[f64::NAN],
            &[0.0],
            &[vec![0.0]],
            RecordOptions::default(),
        )
        .err()
        .unwrap(),
    );
    assert!(msg.contains("q0"), "{msg}");
    let msg = message(
        simulate(
            &m,
            &[0.0],
            &[0.0],
            &[vec![0.0], vec![f64::INFINITY]],
            RecordOptions::default(),
        )
        .err()
        .unwrap(),
    );
    assert!(msg.contains("controls of step 2"), "{msg}");
    let msg = message(
        simulate(
            &m,
            &[0.0, 1.0],
            &[0.0],
            &[vec![0.0]],
            RecordOptions::default(),
        )
        .err()
        .unwrap(),
    );
    assert!(msg.contains("q0 has length 2, expected 1"), "{msg}");
    let mut b = ModelBuilder::new();
    b.add_link(LinkSpec::new(
        "p",
        None,
        JointKind::Revolute {
            axis: [0.0, f64::NAN, 0.0],
        },
        [0.0; 3],
        BodySpec::point(1.0, 1.0),
    ));
    let msg = message(b.build().unwrap_err());
    assert!(
        msg.contains("non-finite") && msg.contains("axis of joint 0"),
        "{msg}"
    );
}

#[test]
fn newton_failure_names_the_step() {
    let mut m = pendulum(1.0, 1.0, 1e-3, 0.0, Integrator::Bdf2, 5e-2).unwrap();
    m.options.newton.max_iter = 1;
    m.options.newton.rtol = 1e-16;
    let err = simulate(
        &m,
        &[1.5],
        &[3.0],
        &vec![vec![0.0]; 5],
        RecordOptions::default(),
    )
    .err()
    .unwrap();
    let msg = message(err.clone());
    assert!(
        matches!(err, SimError::NewtonFailed { step: 1, .. }),
        "{msg}"
    );
    assert!(
        msg.contains("step 1") && msg.contains("did not converge"),
        "{msg}"
    );
}

#[test]
fn backward_without_tape_is_an_error() {
    let m = pendulum(1.0, 1.0, 0.1, 0.0, Integrator::Bdf2, 1e-2).unwrap();
    let r = simulate(&m, &[0.0], &[0.0], &[vec![0.0]], RecordOptions::default()).unwrap();
    let msg = message(r.backward(&Default::default()).unwrap_err());
    assert!(msg.contains("without a tape"), "{msg}");
}

#[test]
fn non_finite_variable_partials_are_rejected() {
    let m = pendulum(1.0, 1.0, 0.1, 0.0, Integrator::Bdf2, 1e-2).unwrap();
    let tape = RecordOptions {
        tape: true,
        ..RecordOptions::default()
    };
    let r = simulate(&m, &[0.3], &[0.0], &vec![vec![0.0]; 3], tape).unwrap();
    let nvar = r.states[0].variables.len();
    assert!(nvar > 0, "the pendulum has a tip variable");
    let mut partials = task2morph::sim::LossPartials {
        dvar: vec![vec![[0.0; 3]; nvar]; 4],
        ..Default::default()
    };
    partials.dvar[2][0][1] = f64::NAN;
    let msg = message(r.backward(&partials).unwrap_err());
    assert!(msg.contains("dvar[2]"), "{msg}");
}

#[test]
fn flat_design_of_the_wrong_length_is_rejected() {
    let m = pendulum(1.0, 1.0, 0.1, 0.0, Integrator::Bdf2, 1e-2).unwrap();
    let mut flat = m.params.to_flat();
    assert!(m.params.from_flat_like(&flat).is_ok());
    flat.pop();
    let msg = message(m.params.from_flat_like(&flat).unwrap_err());
    assert!(msg.contains("flat design parameters"), "{msg}");
}
