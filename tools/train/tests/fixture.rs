//! The committed parity fixture is what the trainer's forward computes today:
//! reload `tests/fixtures/parity` through the engine's weights loader,
//! recompute every output with the burn forward and compare. A change of
//! convention on the trainer side fails here until the fixture is regenerated
//! (`partialbigrasp-train fixture --out tests/fixtures/parity`), and the
//! engine's parity test then tells whether the engine agrees.

use std::path::PathBuf;

use burn::tensor::Device;
use glam::Vec3;
use partialbigrasp_train::fixture::compute_case;
use partialbigrasp_train::weights_io::load_dir;
use safetensors::SafeTensors;

fn fixture_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/parity")
}

#[test]
fn fixture_matches_the_trainer_forward() {
    let dir = fixture_dir();
    let dev = Device::flex();
    let (cfg, model, canon) = load_dir(&dir, &dev).expect("fixture weights load through the engine's contract");
    let bytes = std::fs::read(dir.join("case.safetensors")).expect("case.safetensors");
    let st = SafeTensors::deserialize(&bytes).expect("safetensors");
    let get = |n: &str| -> Vec<f32> {
        st.tensor(n)
            .unwrap_or_else(|_| panic!("{n} missing"))
            .data()
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect()
    };
    let cloud: Vec<Vec3> = get("cloud").chunks_exact(3).map(Vec3::from_slice).collect();
    let seed = 7;
    let case = compute_case(&cfg, &model, &canon, &cloud, seed, &dev);
    let mut checked = 0;
    for (name, shape, data) in case.tensors {
        let view = st.tensor(&name).unwrap_or_else(|_| panic!("fixture lacks {name}"));
        assert_eq!(view.shape(), &shape[..], "{name}: shape");
        let want = get(&name);
        for (i, (a, b)) in data.iter().zip(&want).enumerate() {
            assert!(a.is_finite(), "{name}[{i}] is not finite");
            assert!((a - b).abs() <= 1e-4 + 1e-4 * b.abs(), "{name}[{i}]: trainer {a} vs fixture {b}");
        }
        checked += 1;
    }
    assert!(checked >= 20, "only {checked} tensors checked");
}
