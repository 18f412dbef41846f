//! Every class of bad input gives a clear error naming the problem (library)
//! and a non-zero exit with that message (CLI) — never a panic.
use std::path::{Path, PathBuf};
use std::process::Command;

use partialbigrasp::io::{cloud, rgbd};
use partialbigrasp::model::weights::{random_weights, write_model_dir};
use partialbigrasp::pipeline::validate_cloud;
use partialbigrasp::{Config, DeviceChoice, Engine, Error};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pbg-bad-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn msg(e: Error) -> String {
    e.to_string()
}

#[test]
fn clouds_empty_tiny_nonfinite_absurd_and_huge_are_rejected_with_the_reason() {
    let ok: Vec<[f32; 3]> = (0..100).map(|i| [i as f32 * 0.01, 0.0, 0.5]).collect();
    assert!(validate_cloud(&ok).is_ok());
    assert!(msg(validate_cloud(&[]).unwrap_err()).contains("empty"));
    assert!(msg(validate_cloud(&ok[..10]).unwrap_err()).contains("10 points; at least 64"));
    let mut nan = ok.clone();
    nan[7][1] = f32::NAN;
    assert!(msg(validate_cloud(&nan).unwrap_err()).contains("point 7 is not finite"));
    let mut inf = ok.clone();
    inf[3][2] = f32::INFINITY;
    assert!(msg(validate_cloud(&inf).unwrap_err()).contains("point 3 is not finite"));
    let mut far = ok.clone();
    far[5] = [1200.0, 0.0, 0.0];
    let m = msg(validate_cloud(&far).unwrap_err());
    assert!(m.contains("point 5") && m.contains("metres"), "{m}");
    let huge = vec![[0.0f32; 3]; 10_000_001];
    assert!(msg(validate_cloud(&huge).unwrap_err()).contains("at most 10000000"));
}

#[test]
fn the_engine_checks_before_running() {
    let mut cfg = Config::small();
    cfg.plane_res = 8;
    let e = Engine::from_parts(cfg.clone(), &random_weights(&cfg, 1), DeviceChoice::Cpu).unwrap();
    assert!(matches!(e.grasp(&[[0.0; 3]; 5], None), Err(Error::Input(_))));
    let mut o = cfg.inference.clone();
    o.lambda = 0.0;
    let pts: Vec<[f32; 3]> = (0..100).map(|i| [i as f32 * 0.01, 0.0, 0.5]).collect();
    assert!(msg(e.grasp(&pts, Some(&o)).unwrap_err()).contains("lambda"));
}

#[test]
fn missing_or_broken_weights_directories_name_the_file_or_tensor() {
    let d = tmp("weights");
    assert!(msg(Engine::new(&d, DeviceChoice::Cpu).err().unwrap()).contains("config.json"));
    let cfg = Config::small();
    let mut w = random_weights(&cfg, 1);
    w.tensors.remove("grasp.offset.2.bias");
    write_model_dir(&d, &cfg, &w).unwrap();
    assert!(msg(Engine::new(&d, DeviceChoice::Cpu).err().unwrap()).contains("grasp.offset.2.bias"));
    std::fs::write(d.join("config.json"), "{ \"plane_res\": \"big\" }").unwrap();
    assert!(msg(Engine::new(&d, DeviceChoice::Cpu).err().unwrap()).contains("config.json"));
}

fn png16(path: &Path, w: u32, h: u32, v: u16) {
    image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_pixel(w, h, image::Luma([v])).save(path).unwrap();
}

const CAM: &str = r#"{"width": 8, "height": 6, "fx": 5.0, "fy": 5.0, "cx": 4.0, "cy": 3.0,
  "cam_to_world": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}"#;

#[test]
fn rgbd_mismatches_malformed_cameras_and_unreadable_files_are_errors() {
    let d = tmp("rgbd");
    let (depth, mask, cam) = (d.join("d.png"), d.join("m.png"), d.join("c.json"));
    png16(&depth, 8, 6, 1000);
    png16(&mask, 8, 6, 1);
    std::fs::write(&cam, CAM).unwrap();
    let c = rgbd::cloud_from_rgbd(&depth, Some(&mask), &cam).unwrap();
    assert_eq!(c.len(), 48);
    assert!((c[0][2] - 1.0).abs() < 1e-6, "1000 mm at depth scale 0.001 is 1 m");
    png16(&mask, 7, 6, 1);
    assert!(rgbd::cloud_from_rgbd(&depth, Some(&mask), &cam).unwrap_err().to_string().contains("mask is 7×6"));
    png16(&mask, 8, 6, 1);
    std::fs::write(&cam, CAM.replace("\"width\": 8", "\"width\": 9")).unwrap();
    assert!(rgbd::cloud_from_rgbd(&depth, Some(&mask), &cam).unwrap_err().to_string().contains("intrinsics do not match"));
    std::fs::write(&cam, "{\"fx\": 5").unwrap();
    assert!(rgbd::cloud_from_rgbd(&depth, Some(&mask), &cam).unwrap_err().to_string().contains("not valid JSON"));
    std::fs::write(&cam, r#"{"fx": 5.0, "fy": 5.0, "cx": 4.0, "cy": 3.0}"#).unwrap();
    assert!(rgbd::cloud_from_rgbd(&depth, Some(&mask), &cam).unwrap_err().to_string().contains("cam_to_world"));
    std::fs::write(&cam, CAM).unwrap();
    std::fs::write(&depth, b"not a png").unwrap();
    assert!(rgbd::cloud_from_rgbd(&depth, Some(&mask), &cam).unwrap_err().to_string().contains("cannot read the depth image"));
    let e = cloud::read_cloud(&d.join("nope.ply")).unwrap_err().to_string();
    assert!(e.contains("nope.ply"), "{e}");
    // an 8-bit depth is refused (depth must be 16-bit)
    image::GrayImage::from_pixel(8, 6, image::Luma([9])).save(&depth).unwrap();
    assert!(rgbd::cloud_from_rgbd(&depth, Some(&mask), &cam).unwrap_err().to_string().contains("16-bit"));
}

fn cli(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_partialbigrasp")).args(args).output().unwrap();
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stderr).to_string())
}

#[test]
fn the_cli_exits_non_zero_with_the_reason() {
    let d = tmp("cli");
    let w = d.join("w");
    let mut cfg = Config::small();
    cfg.plane_res = 8;
    write_model_dir(&w, &cfg, &random_weights(&cfg, 2)).unwrap();
    let ws = w.to_str().unwrap();
    let tiny = d.join("tiny.xyz");
    std::fs::write(&tiny, "0 0 0\n1 1 1\n").unwrap();
    let (code, err) = cli(&["grasp", "--cloud", tiny.to_str().unwrap(), "--weights", ws, "--device", "cpu"]);
    assert_ne!(code, 0);
    assert!(err.contains("2 points; at least 64"), "{err}");
    let nan = d.join("nan.xyz");
    std::fs::write(
        &nan,
        (0..70).map(|i| if i == 3 { "nan 0 0\n".to_string() } else { format!("{} 0 1\n", i as f32 * 0.01) }).collect::<String>(),
    )
    .unwrap();
    let (code, err) = cli(&["grasp", "--cloud", nan.to_str().unwrap(), "--weights", ws, "--device", "cpu"]);
    assert_ne!(code, 0);
    assert!(err.contains("point 3 is not finite"), "{err}");
    // settings are checked before the cloud
    let (code, err) = cli(&["grasp", "--cloud", nan.to_str().unwrap(), "--weights", ws, "--device", "cpu", "--palm-margin", "0.2"]);
    assert_ne!(code, 0);
    assert!(err.contains("palm_margin = 0.2 m must be in [0, 0.05]"), "{err}");
    let (code, err) = cli(&["grasp", "--cloud", "/nonexistent/cloud.ply", "--weights", ws]);
    assert_ne!(code, 0);
    assert!(err.contains("/nonexistent/cloud.ply"), "{err}");
    let (code, err) = cli(&["grasp", "--cloud", tiny.to_str().unwrap(), "--weights", "/nonexistent/weights"]);
    assert_ne!(code, 0);
    assert!(err.contains("no model at '/nonexistent/weights'"), "{err}");
    assert!(!err.contains("panicked"));
}
