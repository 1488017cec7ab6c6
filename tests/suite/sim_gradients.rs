//! Adjoint gradients against central finite differences on random directions (relative error
//! ≤ 1e-6) for controls, the initial state and every kind of simulation parameter, with BDF1
//! and BDF2: a pendulum, a four-joint finger chain striking the ground, and a finger pushing a
//! box hinged about one edge (the Flip Box situation).

use crate::common::{check_all_gradients, random_controls};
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

#[test]
fn finger_chain_striking_ground_gradients() {
    for integ in [Integrator::Bdf1, Integrator::Bdf2] {
        let mut m = tight(finger_chain(12, 1e4, 3e5, 6.0, integ).unwrap());
        m.set_contact_onset(0.02);
        // Push the chain down onto the ground and drag it.
        let mut controls = random_controls(80, 4, 0.3, 2);
        for u in controls.iter_mut() {
            u[0] += 0.5;
        }
        let r = task2morph::sim::simulate(
            &m,
            &[0.0; 4],
            &[0.0; 4],
            &controls,
            task2morph::sim::RecordOptions {
                contacts: true,
                ..Default::default()
            },
        )
        .unwrap();
        let touching = r.contacts.iter().filter(|c| !c.is_empty()).count();
        assert!(
            touching > 10,
            "the chain must strike the ground ({touching} steps in contact)"
        );
        check_all_gradients(&m, &[0.0; 4], &[0.0; 4], &controls, 5e-5, 1e-6);
    }
}

#[test]
fn finger_pushing_hinged_box_gradients() {
    for integ in [Integrator::Bdf1, Integrator::Bdf2] {
        let mut m = tight(flip_box(19.5, 0.0, [4.0, 4.0, 9.0], 0.25).unwrap());
        m.options.integrator = integ;
        // C1 contact onset: without it the loss has kinks wherever a point's touch-down moves
        // with the parameters, and central differences see them.
        m.set_contact_onset(0.02);
        let n = m.ndof;
        // Bend the finger down and sweep it towards the box.
        let mut controls = random_controls(60, 7, 0.1, 3);
        for u in controls.iter_mut() {
            u[0] += 0.3;
        }
        let r = task2morph::sim::simulate(
            &m,
            &vec![0.0; n],
            &vec![0.0; n],
            &controls,
            task2morph::sim::RecordOptions {
                contacts: true,
                ..Default::default()
            },
        )
        .unwrap();
        let box_contacts: usize = r
            .contacts
            .iter()
            .map(|c| c.iter().filter(|f| f.other.is_some()).count())
            .sum();
        eprintln!(
            "box contacts over rollout: {box_contacts}, box angle {}",
            r.states.last().unwrap().q[n - 1]
        );
        assert!(box_contacts > 0, "the finger must touch the box");
        check_all_gradients(&m, &vec![0.0; n], &vec![0.0; n], &controls, 5e-5, 1e-6);
    }
}
