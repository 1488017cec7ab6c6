//! The task-to-morphology network: its hand-written gradient against central finite
//! differences, predictions inside the bounds for any input, bit-exact model file round trips and
//! a clear error for every malformed model file.

use nalgebra::DVector;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use task2morph::morph::DesignBounds;
use task2morph::net::{MODEL_FORMAT_VERSION, Mlp, ModelFile, MorphNet, NetError};
use task2morph::task::Scenario;

// a flip-box network with non-trivial weights (trained nets are not near P = 1 everywhere).
fn flip_net(seed: u64) -> MorphNet {
    let mut net = MorphNet::new(
        Scenario::FlipBox,
        DesignBounds::uniform(0.5, 3.0),
        &[32, 32],
        seed,
    )
    .unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let p: Vec<f64> = net
        .mlp
        .params()
        .iter()
        .map(|v| v + rng.random_range(-0.3..0.3))
        .collect();
    net.mlp.set_params(&p).unwrap();
    net
}

#[test]
fn mlp_backward_matches_central_differences() {
    let mlp = Mlp::new(&[5, 7, 6, 9], 11).unwrap();
    let x = DVector::from_vec(vec![0.3, -0.7, 0.1, 0.9, -0.2]);
    let w = DVector::from_fn(9, |i, _| (i as f64 * 0.37).sin());
    // L = w · mlp(x)
    let loss = |m: &Mlp| m.forward(&x).output().dot(&w);
    let g = mlp.backward(&mlp.forward(&x), &w).params();
    let theta = mlp.params();
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for k in 0..theta.len() {
        let mut plus = mlp.clone();
        let mut minus = mlp.clone();
        let mut tp = theta.clone();
        tp[k] += h;
        plus.set_params(&tp).unwrap();
        tp[k] -= 2.0 * h;
        minus.set_params(&tp).unwrap();
        let fd = (loss(&plus) - loss(&minus)) / (2.0 * h);
        worst = worst.max((fd - g[k]).abs() / (1e-6 + fd.abs().max(g[k].abs())));
    }
    assert!(worst < 1e-6, "worst relative gradient error {worst}");
}

#[test]
fn regression_gradient_through_the_sigmoid_matches_central_differences() {
    let net = flip_net(3);
    let f = [12.0, -2.0, 4.0, 7.5, 3.0];
    let target = [0.7, 2.9, 1.1, 1.0, 2.2, 0.6, 1.8, 2.5, 1.3];
    let (_, g) = net.mse_and_grad(&f, &target).unwrap();
    let g = g.params();
    let theta = net.mlp.params();
    let h = 1e-6;
    for k in (0..theta.len()).step_by(7) {
        let mut n = net.clone();
        let mut tp = theta.clone();
        tp[k] += h;
        n.mlp.set_params(&tp).unwrap();
        let lp = n.mse_and_grad(&f, &target).unwrap().0;
        tp[k] -= 2.0 * h;
        n.mlp.set_params(&tp).unwrap();
        let lm = n.mse_and_grad(&f, &target).unwrap().0;
        let fd = (lp - lm) / (2.0 * h);
        assert!(
            (fd - g[k]).abs() <= 1e-7 + 1e-5 * fd.abs(),
            "parameter {k}: adjoint {} vs central difference {fd}",
            g[k]
        );
    }
}

#[test]
fn an_untrained_network_predicts_about_p_one() {
    for s in Scenario::ALL {
        let net = MorphNet::new(s, DesignBounds::uniform(0.5, 4.0), &[32, 32], 1).unwrap();
        let p = net.predict(&s.default_task()).unwrap();
        assert!(p.iter().all(|v| (v - 1.0).abs() < 0.5), "{s}: {p:?}");
    }
}

#[test]
fn predictions_stay_inside_the_bounds_for_any_input() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for seed in 0..5 {
        let mut net = flip_net(seed);
        // Huge weights drive the sigmoid into saturation.
        let p: Vec<f64> = net.mlp.params().iter().map(|v| v * 300.0).collect();
        net.mlp.set_params(&p).unwrap();
        for _ in 0..400 {
            let f: Vec<f64> = (0..5).map(|_| rng.random_range(-1e4..1e4)).collect();
            let pred = net.predict(&f).unwrap();
            assert!(pred.iter().all(|v| (0.5..=3.0).contains(v)), "{pred:?}");
        }
    }
}

#[test]
fn bad_inputs_are_errors_naming_the_feature() {
    let net = flip_net(1);
    let e = net.predict(&[1.0, f64::NAN, 3.0, 3.0, 3.0]).unwrap_err();
    assert!(e.to_string().contains("feature y"), "{e}");
    let e = net.predict(&[1.0, 2.0]).unwrap_err();
    assert!(
        e.to_string().contains("takes 5 task features, got 2"),
        "{e}"
    );
}

#[test]
fn a_model_file_round_trips_bit_exactly() {
    let net = flip_net(9);
    let dir = std::env::temp_dir().join(format!("t2m-net-{}", std::process::id()));
    let path = dir.join("model.json");
    net.save(&path).unwrap();
    let back = MorphNet::load(&path, Some(Scenario::FlipBox)).unwrap();
    assert_eq!(back, net);
    let bits = |n: &MorphNet| {
        n.mlp
            .params()
            .iter()
            .map(|v| v.to_bits())
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&back), bits(&net));
    let f = [3.0, 1.0, 2.5, 8.0, 4.0];
    assert_eq!(back.predict(&f).unwrap(), net.predict(&f).unwrap());
    let _ = std::fs::remove_dir_all(dir);
}

// the error of loading a file whose model-file form was changed by `edit`.
fn load_edited(edit: impl FnOnce(&mut ModelFile)) -> String {
    let mut mf = ModelFile::from_net(&flip_net(2));
    edit(&mut mf);
    let text = serde_json::to_string(&mf).unwrap();
    match MorphNet::from_json(&text, "my/model.json", Some(Scenario::FlipBox)) {
        Ok(_) => panic!("the edited file loaded"),
        Err(e) => {
            let msg = e.to_string();
            assert!(msg.contains("my/model.json"), "{msg}");
            msg
        }
    }
}

#[test]
fn every_malformed_model_file_is_a_clear_error_naming_the_file() {
    assert!(load_edited(|m| m.scenario = "rotate-plank".into()).contains("not for flip-box"));
    assert!(
        load_edited(|m| m.format_version = MODEL_FORMAT_VERSION + 1).contains("format version")
    );
    assert!(load_edited(|m| m.format = "pytorch".into()).contains("not a task2morph model"));
    assert!(load_edited(|m| m.layers[1].bias.pop().map_or((), |_| ())).contains("biases"));
    assert!(load_edited(|m| m.layers[0].weight[3].push(1.0)).contains("weight row 3"));
    // JSON has no NaN: a non-finite weight can only come from a ModelFile built in memory.
    let mut mf = ModelFile::from_net(&flip_net(2));
    mf.layers[2].weight[0][0] = f64::NAN;
    let e = mf.into_net("mem/model.json", None).unwrap_err().to_string();
    assert!(
        e.contains("mem/model.json") && e.contains("non-finite"),
        "{e}"
    );
    assert!(load_edited(|m| m.hidden = vec![32, 16]).contains("layer sizes"));
    assert!(load_edited(|m| m.features[0].name = "q".into()).contains("features"));
    assert!(load_edited(|m| m.features[2].hi = 12.0).contains("range"));
    assert!(load_edited(|m| m.morph_lower[4] = 5.0).contains("bounds of P4"));
    assert!(load_edited(|m| m.morph_upper.truncate(3)).contains("morph_upper has 3 values"));
    let e = MorphNet::from_json("{\"format\": 3", "my/model.json", None).unwrap_err();
    assert!(
        matches!(e, NetError::ModelFile { .. }) && e.to_string().contains("line 1"),
        "{e}"
    );
    let e = MorphNet::load(std::path::Path::new("/nonexistent/m.json"), None).unwrap_err();
    assert!(e.to_string().contains("/nonexistent/m.json"), "{e}");
}

#[test]
fn an_ensemble_file_round_trips_and_its_members_are_checked() {
    let mut net = flip_net(3);
    net.others = vec![flip_net(4).mlp, flip_net(5).mlp];
    let text = net.to_json();
    let back = MorphNet::from_json(&text, "ens.json", Some(Scenario::FlipBox)).unwrap();
    assert_eq!(back, net);
    assert_eq!(back.num_members(), 3);
    // the prediction is the members' mean, the spread their standard deviation.
    let f = [3.0, 1.0, 2.5, 8.0, 4.0];
    let members: Vec<[f64; 9]> = [3, 4, 5].map(|s| flip_net(s).predict(&f).unwrap()).to_vec();
    let (mean, spread) = back.predict_spread(&f).unwrap();
    for i in 0..9 {
        let m = members.iter().map(|p| p[i]).sum::<f64>() / 3.0;
        let v = members.iter().map(|p| (p[i] - m).powi(2)).sum::<f64>() / 3.0;
        assert!((mean[i] - m).abs() < 1e-12 && (spread[i] - v.sqrt()).abs() < 1e-9);
    }
    assert!(spread.iter().any(|s| *s > 0.0));
    // a single network has no spread.
    assert_eq!(flip_net(3).predict_spread(&f).unwrap().1, [0.0; 9]);
    // a member of the wrong shape, or members in a version 1 file, are errors naming the file.
    let mut mf = ModelFile::from_net(&net);
    mf.others[1][0].weight[2].push(0.5);
    let e = mf.into_net("ens.json", None).unwrap_err().to_string();
    assert!(e.contains("ens.json") && e.contains("member 2"), "{e}");
    let mut mf = ModelFile::from_net(&net);
    mf.format_version = 1;
    let e = mf.into_net("old.json", None).unwrap_err().to_string();
    assert!(e.contains("version 1"), "{e}");
    // a version 1 file (one network) still loads.
    let mut mf = ModelFile::from_net(&flip_net(3));
    mf.format_version = 1;
    assert_eq!(mf.into_net("v1.json", None).unwrap(), flip_net(3));
}
