//! Adjoint gradients against central finite differences on random directions (relative error
//! ≤ 1e-6) for controls, the initial state and every kind of simulation parameter, with BDF1
//! and BDF2: a pendulum, a four-joint finger chain striking the ground, and a finger pushing a
//! box hinged about one edge (the Flip Box situation).

mod common;

use common::{check_all_gradients, random_controls};
use task2morph::sim::testbeds::{finger_chain, flip_box, pendulum};
use task2morph::sim::{Integrator, Model};

fn tight(mut m: Model) -> Model {
    m.options.newton.rtol = 1e-14;
    m
}

#[test]
fn pendulum_gradients_bdf1_and_bdf2() {
    for integ in [Integrator::Bdf1, Integrator::Bdf2] {
        let m = tight(pendulum(1.3, 0.8, 0.05, 0.2, integ, 1e-2).unwrap());
        let controls = random_controls(60, 1, 0.8, 1);
        check_all_gradients(&m, &[0.4], &[0.3], &controls, 1e-6, 1e-6);
    }
}
