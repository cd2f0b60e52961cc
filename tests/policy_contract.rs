//! The ONNX contract through a real ONNX Runtime: accepted forms, refusals,
//! and numbers against onnxruntime-python's outputs for the same model.
//! Fixtures: tests/policy_fixtures/ (pipeline/teevtol_train/contract_fixtures.py).

use std::path::PathBuf;

use rand::SeedableRng;
use teevtol::policy::{ActionMode, OnnxPolicy, OutputForm, PolicyError};

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/policy_fixtures").join(name)
}

fn read_matrix(name: &str) -> Vec<f32> {
    std::fs::read_to_string(fixture(name))
        .unwrap()
        .split_whitespace()
        .map(|t| t.parse::<f32>().unwrap())
        .collect()
}

fn refusal(name: &str) -> String {
    match OnnxPolicy::load(&fixture(name)) {
        Err(e @ PolicyError::Contract { .. }) => e.to_string(),
        other => panic!("{name}: expected a contract refusal, got {other:?}"),
    }
}

#[test]
fn contract_model_matches_onnxruntime_python() {
    let mut p = OnnxPolicy::load(&fixture("good.onnx")).unwrap();
    assert!(matches!(p.form(), OutputForm::Logits { value: Some(_), .. }));
    assert_eq!(p.meta().strategy.as_deref(), Some("energy"));
    let obs = read_matrix("good_obs.txt");
    let want_logits = read_matrix("good_logits.txt");
    let want_value = read_matrix("good_value.txt");
    let inf = p.infer(&obs).unwrap();
    assert_eq!(p.calls_for(5), 1, "one ort call for the whole batch");
    let logits = inf.logits.unwrap();
    let max_diff = logits.iter().zip(&want_logits).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
    assert!(max_diff < 1e-5, "max |dlogit| = {max_diff}");
    let values = inf.values.unwrap();
    for (a, b) in values.iter().zip(&want_value) {
        assert!((a - b).abs() < 1e-5);
    }
    for (row, &g) in want_logits.chunks(27).zip(&inf.greedy) {
        assert_eq!(teevtol::policy::argmax(row), g);
    }
}

#[test]
fn logits_only_model_is_accepted() {
    let mut p = OnnxPolicy::load(&fixture("logits_only.onnx")).unwrap();
    assert_eq!(p.form().to_string(), "logits float32 [N, 27]", "the form is reported");
    let inf = p.infer(&[0.5; 22 * 3]).unwrap();
    assert_eq!(inf.greedy.len(), 3);
    assert!(inf.values.is_none());
}

#[test]
fn wrong_input_name_is_refused() {
    let msg = refusal("wrong_name.onnx");
    assert!(msg.contains("input name"), "{msg}");
    assert!(msg.contains("`obs`") && msg.contains("`x`"), "{msg}");
}

#[test]
fn wrong_input_width_is_refused() {
    let msg = refusal("wrong_width.onnx");
    assert!(msg.contains("expected `obs` float32 [N, 22]"), "{msg}");
    assert!(msg.contains("found `obs` float32 [N, 21]"), "{msg}");
}

#[test]
fn wrong_input_dtype_is_refused() {
    let msg = refusal("wrong_dtype.onnx");
    assert!(msg.contains("input dtype"), "{msg}");
    assert!(msg.contains("found `obs` float64 [N, 22]"), "{msg}");
}

#[test]
fn wrong_logits_width_is_refused() {
    let msg = refusal("wrong_logits.onnx");
    assert!(msg.contains("expected float32 [N, 27]"), "{msg}");
    assert!(msg.contains("[N, 26]"), "{msg}");
}

#[test]
fn sb3_action_exports_are_accepted_and_named() {
    let obs = read_matrix("good_obs.txt");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    for (name, column) in [("sb3_actions.onnx", false), ("sb3_actions_n1.onnx", true)] {
        let mut p = OnnxPolicy::load(&fixture(name)).unwrap();
        match p.form() {
            OutputForm::Actions { column: c, .. } => assert_eq!(*c, column, "{name}"),
            other => panic!("{name}: {other:?}"),
        }
        assert!(p.form().to_string().starts_with("SB3-style actions"));
        // The SB3 fixture's scores are the good model's logits, so its argmax
        // actions agree with the logits model's greedy actions.
        let want = OnnxPolicy::load(&fixture("good.onnx")).unwrap().infer(&obs).unwrap().greedy;
        let got = p.act(&obs, ActionMode::Sample, &mut rng).unwrap();
        assert_eq!(got, want, "{name}");
    }
}

#[test]
fn observation_batch_of_wrong_width_is_an_error() {
    let mut p = OnnxPolicy::load(&fixture("good.onnx")).unwrap();
    assert!(matches!(p.infer(&[0.0; 23]), Err(PolicyError::ObsWidth { expected: 22, .. })));
    assert!(p.infer(&[]).unwrap().greedy.is_empty());
}

#[test]
fn missing_model_file_names_the_path() {
    let err = OnnxPolicy::load(&fixture("nope.onnx")).unwrap_err();
    assert!(err.to_string().contains("nope.onnx"), "{err}");
}

#[test]
fn sampling_is_seeded() {
    let mut p = OnnxPolicy::load(&fixture("good.onnx")).unwrap();
    let obs = read_matrix("good_obs.txt");
    let draw = |p: &mut OnnxPolicy, seed| {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        p.act(&obs, ActionMode::Sample, &mut rng).unwrap()
    };
    assert_eq!(draw(&mut p, 9), draw(&mut p, 9));
}

#[test]
fn sb3_recipe_with_fixed_batch_one_runs_row_by_row() {
    let obs = read_matrix("good_obs.txt");
    let mut p = OnnxPolicy::load(&fixture("sb3_recipe.onnx")).unwrap();
    assert_eq!(p.contract().input_name, "input");
    assert_eq!(p.contract().fixed_batch, Some(1));
    assert_eq!(p.calls_for(5), 5);
    let want = OnnxPolicy::load(&fixture("good.onnx")).unwrap().infer(&obs).unwrap().greedy;
    assert_eq!(p.infer(&obs).unwrap().greedy, want);
}

#[test]
fn layout_two_models_are_read_by_width_and_their_metadata_must_agree() {
    let p = OnnxPolicy::load(&fixture("good.onnx")).unwrap();
    assert_eq!((p.obs_width(), p.obs_version()), (22, 1));
    let p = OnnxPolicy::load(&fixture("good_v2.onnx")).unwrap();
    assert_eq!((p.obs_width(), p.obs_version()), (79, 2));
    // No metadata (an SB3 export): the width says which layout.
    let p = OnnxPolicy::load(&fixture("sb3_actions_v2.onnx")).unwrap();
    assert_eq!((p.obs_width(), p.obs_version()), (79, 2));
    let msg = refusal("v2_width_v1_meta.onnx");
    assert!(msg.contains("teevtol.obs_version"), "{msg}");
    assert!(msg.contains("2 (the layout of its input width 79)") && msg.contains("found 1"), "{msg}");
    // A layout-1 batch is not a layout-2 batch.
    let mut p = OnnxPolicy::load(&fixture("good_v2.onnx")).unwrap();
    assert!(p.infer(&vec![0.0; 3 * 22]).is_err());
    assert_eq!(p.infer(&vec![0.0; 3 * 79]).unwrap().greedy.len(), 3);
}
