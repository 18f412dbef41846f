//! The weights-file contract: round trip, and clear errors naming the tensor.
use partialbigrasp::model::weights::{expected_tensors, random_weights, Weights};
use partialbigrasp::model::Config;
use partialbigrasp::ModelError;

fn bytes_without(cfg: &Config, drop: &str) -> Vec<u8> {
    let mut w = random_weights(cfg, 1);
    assert!(w.tensors.remove(drop).is_some(), "{drop} is an expected tensor");
    w.to_bytes()
}

#[test]
fn random_weights_round_trip_and_cover_every_expected_tensor() {
    for cfg in [Config::small(), Config::sharp(), Config::paper()] {
        cfg.validate().unwrap();
        let w = random_weights(&cfg, 7);
        assert_eq!(w.tensors.len(), expected_tensors(&cfg).len());
        let back = Weights::from_bytes(&cfg, &w.to_bytes(), "mem").unwrap();
        assert_eq!(back.tensors, w.tensors);
    }
}

#[test]
fn a_missing_tensor_is_named() {
    let cfg = Config::small();
    let e = Weights::from_bytes(&cfg, &bytes_without(&cfg, "local.unet.up.1.conv2.bias"), "m").unwrap_err();
    assert!(matches!(&e, ModelError::Missing { name, .. } if name == "local.unet.up.1.conv2.bias"), "{e}");
    assert!(e.to_string().contains("local.unet.up.1.conv2.bias"));
}

#[test]
fn a_misshaped_tensor_is_named_with_both_shapes() {
    let cfg = Config::small();
    let mut w = random_weights(&cfg, 1);
    let t = w.tensors.get_mut("global.encoder.fc_c.weight").unwrap();
    t.shape = vec![t.shape[1], t.shape[0]];
    let e = Weights::from_bytes(&cfg, &w.to_bytes(), "m").unwrap_err();
    let s = e.to_string();
    assert!(matches!(e, ModelError::Shape { .. }), "{s}");
    assert!(s.contains("global.encoder.fc_c.weight") && s.contains("[16, 8]") && s.contains("[8, 16]"), "{s}");
}

#[test]
fn a_truncated_file_is_a_format_error() {
    let cfg = Config::small();
    let b = random_weights(&cfg, 1).to_bytes();
    let e = Weights::from_bytes(&cfg, &b[..b.len() / 2], "model.safetensors").unwrap_err();
    assert!(matches!(e, ModelError::Format { .. }), "{e}");
    let e = Weights::from_bytes(&cfg, b"", "empty").unwrap_err();
    assert!(matches!(e, ModelError::Format { .. }), "{e}");
}

#[test]
fn non_finite_weights_and_missing_files_are_errors() {
    let cfg = Config::small();
    let mut w = random_weights(&cfg, 1);
    w.tensors.get_mut("critic.mlp.2.bias").unwrap().data[0] = f32::NAN;
    let e = Weights::from_bytes(&cfg, &w.to_bytes(), "m").unwrap_err();
    assert!(matches!(&e, ModelError::NonFinite { name } if name == "critic.mlp.2.bias"), "{e}");
    let e = Weights::load(&cfg, std::path::Path::new("/nonexistent/model.safetensors")).unwrap_err();
    assert!(matches!(e, ModelError::Io { .. }), "{e}");
}

#[test]
fn config_validation_names_the_bad_field() {
    let mut c = Config::small();
    c.plane_res = 30; // not divisible by 2^(3-1)
    assert!(c.validate().unwrap_err().contains("plane_res"));
}

/// `ranker.safetensors`: a file with the tensor of the right length loads and
/// gives its hidden width; a wrong length, another name, a zero input std or a
/// NaN is an error that names `ranker.weights`, and leaves the weights as they were.
#[test]
fn a_bad_ranker_file_is_an_error_naming_its_tensor() {
    use partialbigrasp::kernels::pair_rank::{PairRankParams, FEATURES};
    use partialbigrasp::model::weights::RANKER;
    let dir = std::env::temp_dir().join(format!("pbg-ranker-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let write = |file: &str, name: &str, data: &[f32]| {
        let path = dir.join(format!("{file}.safetensors"));
        let view = safetensors::tensor::TensorView::new(safetensors::Dtype::F32, vec![data.len()], bytemuck::cast_slice(data)).unwrap();
        std::fs::write(&path, safetensors::serialize(vec![(name.to_string(), view)], None).unwrap()).unwrap();
        path
    };
    let cfg = Config::small();
    let good: Vec<f32> = (0..PairRankParams::weights_len(12)).map(|i| 0.5 + (i % 7) as f32 * 0.1).collect();
    let mut w = random_weights(&cfg, 1);
    w.load_ranker(&write("good", RANKER, &good)).unwrap();
    assert_eq!(w.ranker_hidden(), Some(12));
    let mut w = random_weights(&cfg, 1);
    let mut zero_std = good.clone();
    zero_std[FEATURES + 3] = 0.0;
    let mut nan = good.clone();
    nan[100] = f32::NAN;
    for (path, kind) in [
        (write("short", RANKER, &good[..good.len() - 1]), "shape"),
        (write("renamed", "ranker.w", &good), "missing"),
        (write("zero-std", RANKER, &zero_std), "shape"),
        (write("nan", RANKER, &nan), "non-finite"),
    ] {
        let e = w.load_ranker(&path).unwrap_err();
        let ok = match kind {
            "shape" => matches!(e, ModelError::Shape { .. }),
            "missing" => matches!(e, ModelError::Missing { .. }),
            _ => matches!(e, ModelError::NonFinite { .. }),
        };
        assert!(ok && e.to_string().contains(RANKER), "{kind}: {e}");
        assert_eq!(w.ranker_hidden(), None, "{kind}: a failed load left a ranker behind");
    }
    assert!(w.load_ranker(&dir.join("absent.safetensors")).is_err());
    std::fs::remove_dir_all(&dir).ok();
}
