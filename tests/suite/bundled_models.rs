//! The trained models shipped in `assets/models/`: each loads, says how it was made (the
//! project's own `train` command, its seed and task count) and predicts inside its bounds over the
//! whole feature box.

use rand::{RngExt, SeedableRng};
use task2morph::net::bundled_model;
use task2morph::task::Scenario;

#[test]
fn every_scenario_ships_a_model_with_its_provenance() {
    for s in Scenario::ALL {
        let net = bundled_model(s).expect("a bundled model").unwrap();
        assert_eq!(net.scenario, s);
        let p = &net.provenance;
        assert!(
            p.command.starts_with("task2morph train"),
            "{s}: {}",
            p.command
        );
        assert!(
            p.command.contains(&format!("--scenario {}", s.name())),
            "{}",
            p.command
        );
        assert!(
            p.command.contains(&format!("--seed {}", p.seed)),
            "{}",
            p.command
        );
        assert_eq!(p.tasks, 150, "{s}");
        // the bundled recipe: the online training, then the ensemble refit on its log.
        assert!(p.command.contains("&& task2morph refit"), "{}", p.command);
        assert_eq!(net.num_members(), 5, "{s}");
        let mid: Vec<f64> = s
            .features()
            .iter()
            .map(|f| 0.5 * (f.range.0 + f.range.1))
            .collect();
        let (mean, spread) = net.predict_spread(&mid).unwrap();
        assert_eq!(mean, net.predict(&mid).unwrap());
        assert!(
            spread.iter().any(|v| *v > 1e-3) && spread.iter().all(|v| v.is_finite()),
            "{s}: the members disagree somewhere: {spread:?}"
        );
        assert!(!p.project_version.is_empty());
        let scene = s.scene().unwrap();
        assert_eq!(net.bounds.lower, [scene.morph_bounds.0; 9], "{s}");
        assert_eq!(net.bounds.upper, [scene.morph_bounds.1; 9], "{s}");
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        for _ in 0..500 {
            let f: Vec<f64> = s
                .features()
                .iter()
                .map(|f| rng.random_range(f.range.0..=f.range.1))
                .collect();
            let pred = net.predict(&f).unwrap();
            for (i, v) in pred.iter().enumerate() {
                assert!(
                    (net.bounds.lower[i]..=net.bounds.upper[i]).contains(v),
                    "{s}: P{i} = {v}"
                );
            }
        }
        // The network is not constant: the task matters.
        let a = net
            .predict(&s.features().iter().map(|f| f.range.0).collect::<Vec<_>>())
            .unwrap();
        let b = net
            .predict(&s.features().iter().map(|f| f.range.1).collect::<Vec<_>>())
            .unwrap();
        assert_ne!(a, b, "{s}");
    }
}
