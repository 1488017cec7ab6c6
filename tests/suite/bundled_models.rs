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
        match s.bundled_model().and_then(|m| m.objective) {
            // the regression recipe: the online training, then the ensemble refit on its log.
            None => {
                assert_eq!(p.tasks, 150, "{s}");
                assert!(p.command.contains("&& task2morph refit"), "{}", p.command);
                assert!(p.warm_start.is_none(), "{s}");
            }
            // the objective recipe from the regression ensemble its registry entry names.
            Some(ob) => objective_model_says_how_it_was_made(s, &net, &ob),
        }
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

// a bundled objective-recipe model: its command and provenance are its registry entry's, and its
// warm start, the regression ensemble, is in assets/models/ and was made as the others are.
fn objective_model_says_how_it_was_made(
    s: Scenario,
    net: &task2morph::net::MorphNet,
    ob: &task2morph::task::ObjectiveRefinement,
) {
    let p = &net.provenance;
    assert_eq!(p.update, "objective", "{s}");
    assert_eq!(p.tasks, ob.tasks, "{s}");
    for flag in [
        "--recipe objective".to_string(),
        format!("--judge-starts {}", ob.judge_starts),
        format!("--warm-start assets/models/{}", ob.warm_start),
    ] {
        assert!(p.command.contains(&flag), "{s}: {flag} in {}", p.command);
    }
    if ob.passes > 1 {
        assert!(
            p.command.contains(&format!("--passes {}", ob.passes)),
            "{}",
            p.command
        );
    }
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/models")
        .join(ob.warm_start);
    let warm = task2morph::net::MorphNet::load(&file, Some(s)).unwrap();
    let named = p.warm_start.as_deref().expect("the warm start is named");
    assert!(named.contains(ob.warm_start), "{s}: {named}");
    let hash = task2morph::fs::content_hash(warm.to_json().as_bytes());
    assert!(
        named.ends_with(&format!("({hash})")),
        "{s}: {named} is not {hash}"
    );
    assert_eq!(warm.provenance.tasks, 150, "{s}");
    assert!(warm.provenance.command.contains("&& task2morph refit"));
    assert_eq!(warm.num_members(), net.num_members(), "{s}");
}
