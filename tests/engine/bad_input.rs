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
    // every setting goes through the one override path (issue 31): the error names the setting and
    // the reason; a negative number reaches the engine's range check instead of clap's refusal
    let t = tiny.to_str().unwrap();
    for (extra, want) in [
        (&["--n-pairs", "lots"][..], "n_pairs = \"lots\""),
        (&["--set", "nonsense=1"], "unknown setting 'nonsense'"),
        (&["--mass", "-1"], "physics.mass = -1 must be a positive number"),
        (&["--refine", "fast"], "unknown variant `fast`"),
        (&["--set", "physics.iters"], "expected key=value"),
        (&["--set", "n_pairs_out=0"], "n_pairs_out"),
    ] {
        let mut args = vec!["grasp", "--cloud", t, "--weights", ws, "--device", "cpu"];
        args.extend_from_slice(extra);
        let (code, err) = cli(&args);
        assert_ne!(code, 0);
        assert!(err.contains(want), "{extra:?}: {err}");
    }
    let (code, err) = cli(&["grasp", "--cloud", "/nonexistent/cloud.ply", "--weights", ws]);
    assert_ne!(code, 0);
    assert!(err.contains("/nonexistent/cloud.ply"), "{err}");
    let (code, err) = cli(&["grasp", "--cloud", tiny.to_str().unwrap(), "--weights", "/nonexistent/weights"]);
    assert_ne!(code, 0);
    assert!(err.contains("no model at '/nonexistent/weights'"), "{err}");
    assert!(!err.contains("panicked"));
}

/// Issue 32's checks before work: each bad input fails with its message, and
/// fails before the model loads or any stage runs (the unwritable output path
/// in well under 2 s). Prints the table of messages and times.
#[test]
fn bad_inputs_fail_before_any_work_with_one_clear_message() {
    let d = tmp("before-work");
    let w = d.join("w");
    let mut cfg = Config::small();
    cfg.plane_res = 8;
    write_model_dir(&w, &cfg, &random_weights(&cfg, 2)).unwrap();
    let ws = w.to_str().unwrap();
    let cloud_of = |scale: f32, name: &str| -> String {
        // a 0.8 m box scene of 300 points, in the units `scale` turns metres into
        let p = d.join(name);
        let text: String = (0..300)
            .map(|i| {
                let t = i as f32 / 300.0;
                format!("{} {} {}\n", scale * 0.8 * t, scale * 0.4 * (1.0 - t), scale * (0.2 + 0.3 * (7.0 * t).sin().abs()))
            })
            .collect();
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    };
    let (m, cm, mm) = (cloud_of(1.0, "m.xyz"), cloud_of(100.0, "cm.xyz"), cloud_of(1000.0, "mm.xyz"));
    let depth8 = d.join("depth8.png");
    image::GrayImage::from_pixel(8, 6, image::Luma([100u8])).save(&depth8).unwrap();
    let camera = d.join("camera.json");
    std::fs::write(
        &camera,
        r#"{"fx": 5, "fy": 5, "cx": 4, "cy": 3, "depth_scale": 0.001, "cam_to_world": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}"#,
    )
    .unwrap();
    let pcd = d.join("scene.pcd");
    std::fs::write(
        &pcd,
        "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA binary_compressed\n",
    )
    .unwrap();
    let unknown = d.join("scene.obj");
    std::fs::write(&unknown, "v 0 0 0\n").unwrap();
    let blocker = d.join("not-a-dir");
    std::fs::write(&blocker, "").unwrap();
    let bad_out = blocker.join("x.json");
    let (cm_s, mm_s, depth_s, pcd_s, unk_s, out_s) =
        (cm.as_str(), mm.as_str(), depth8.to_str().unwrap(), pcd.to_str().unwrap(), unknown.to_str().unwrap(), bad_out.to_str().unwrap());
    let cases: Vec<(&str, Vec<&str>, &str)> = vec![
        ("unwritable output path", vec!["--cloud", m.as_str(), "--out", out_s], "--out"),
        ("cloud in centimetres", vec!["--cloud", cm_s], "looks like centimetres"),
        ("cloud in millimetres", vec!["--cloud", mm_s], "looks like millimetres"),
        ("binary_compressed .pcd", vec!["--cloud", pcd_s], "binary_compressed PCD is not supported"),
        ("unknown extension", vec!["--cloud", unk_s], ".pcd"),
        ("8-bit depth image", vec!["--depth", depth_s, "--camera", camera.to_str().unwrap()], "this is an 8-bit grayscale image"),
    ];
    eprintln!("| case | message | time to fail |\n| --- | --- | ---: |");
    for (name, args, want) in cases {
        let mut full = vec!["grasp"];
        full.extend(args);
        full.extend(["--weights", ws, "--device", "cpu"]);
        let t = std::time::Instant::now();
        let (code, err) = cli(&full);
        let dt = t.elapsed().as_secs_f64();
        let msg = err.lines().find(|l| l.starts_with("error:")).unwrap_or("").to_string();
        eprintln!("| {name} | `{msg}` | {dt:.2} s |");
        assert_ne!(code, 0, "{name}");
        assert!(msg.contains(want), "{name}: {err}");
        assert!(!err.contains("panicked") && !err.contains("XDG_RUNTIME_DIR"), "{name}: {err}");
        assert!(dt < 2.0, "{name}: {dt:.2} s: the check must come before the model and the stages");
        // the cause once: no clause repeated after a ": "
        let parts: Vec<&str> = msg.split(": ").collect();
        assert!(parts.iter().enumerate().all(|(i, p)| !parts[i + 1..].contains(p)), "{name}: a repeated clause in {msg}");
    }
    // the cm cloud runs once rescaled, and with the check off it is taken as metres
    let (code, err) = cli(&["grasp", "--cloud", cm_s, "--scale", "0.01", "--weights", ws, "--device", "cpu", "--refine", "none"]);
    assert_eq!(code, 0, "{err}");
    // a missing file: its cause printed once
    let (code, err) = cli(&["grasp", "--cloud", "/nonexistent/dir/cloud.ply", "--weights", ws]);
    assert_ne!(code, 0);
    assert_eq!(err.matches("No such file").count(), 1, "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

/// `partialbigrasp grasp … | head`: once the reader closes the pipe, the CLI
/// neither panics nor stops short. It exits 0 and still writes its files.
#[test]
fn a_closed_stdout_neither_panics_nor_loses_the_output_files() {
    use std::process::Stdio;
    let d = tmp("closed-stdout");
    let w = d.join("w");
    let mut cfg = Config::small();
    cfg.plane_res = 8;
    write_model_dir(&w, &cfg, &random_weights(&cfg, 2)).unwrap();
    let cloud = d.join("scene.xyz");
    let text: String = (0..300)
        .map(|i| {
            let t = i as f32 / 300.0;
            format!("{} {} {}\n", 0.8 * t, 0.4 * (1.0 - t), 0.2 + 0.3 * (7.0 * t).sin().abs())
        })
        .collect();
    std::fs::write(&cloud, text).unwrap();
    let json = d.join("grasps.json");
    let mut child = Command::new(env!("CARGO_BIN_EXE_partialbigrasp"))
        .args(["grasp", "--cloud", cloud.to_str().unwrap(), "--weights", w.to_str().unwrap(), "--device", "cpu", "--refine", "none"])
        .args(["--out", json.to_str().unwrap()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader goes away before the first line
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "exit {:?}: {err}", out.status.code());
    assert!(!err.contains("panicked"), "{err}");
    let doc: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert!(doc.get("pairs").is_some(), "the grasps file is complete: {doc}");
}

/// The loader's "XDG_RUNTIME_DIR is invalid or not set" complaint does not
/// reach a user who has no runtime directory (containers, CI): the CLI gives
/// itself a private one before any adapter opens.
#[test]
fn the_cli_starts_quietly_without_a_runtime_dir() {
    let out = Command::new(env!("CARGO_BIN_EXE_partialbigrasp")).arg("info").env_remove("XDG_RUNTIME_DIR").output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(!err.contains("XDG_RUNTIME_DIR"), "{err}");
}

/// Issue 32's picture: the top pairs in their rank colours in both views
/// (left half and right half), the legend strip with every rank's swatch.
#[test]
fn the_picture_draws_the_top_pairs_in_rank_colours_in_both_views_with_a_legend() {
    use partialbigrasp::io::render::RANK_COLOURS;
    let d = tmp("picture");
    let w = d.join("w");
    let mut cfg = Config::small();
    cfg.plane_res = 8;
    write_model_dir(&w, &cfg, &random_weights(&cfg, 2)).unwrap();
    // the visible faces of a 0.5 × 0.3 × 0.4 m box
    let mut text = String::new();
    for i in 0..1500 {
        let (u, v) = ((i * 37 % 101) as f32 / 101.0, (i * 53 % 97) as f32 / 97.0);
        let p = match i % 3 {
            0 => [(u - 0.5) * 0.5, (v - 0.5) * 0.3, 0.4],
            1 => [(u - 0.5) * 0.5, -0.15, v * 0.4],
            _ => [0.25, (u - 0.5) * 0.3, v * 0.4],
        };
        text.push_str(&format!("{} {} {}\n", p[0], p[1], p[2]));
    }
    let cloud = d.join("box.xyz");
    std::fs::write(&cloud, text).unwrap();
    let png = d.join("pic.png");
    let json = d.join("g.json");
    let page = d.join("view.html");
    let args = [
        "grasp",
        "--cloud",
        cloud.to_str().unwrap(),
        "--weights",
        w.to_str().unwrap(),
        "--device",
        "cpu",
        "--refine",
        "none",
        "--no-validation",
        "--threshold",
        "0",
        "--image",
        png.to_str().unwrap(),
        "--image-pairs",
        "3",
        "--out",
        json.to_str().unwrap(),
        "--html",
        page.to_str().unwrap(),
    ];
    let (code, err) = cli(&args);
    assert_eq!(code, 0, "{err}");
    let doc: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let n = doc["pairs"].as_array().unwrap().len();
    assert!(n >= 3, "the scene gives at least 3 pairs ({n})");
    // the file is valid against the committed schema, and the schema has teeth
    let schema: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/grasps.schema.json")).unwrap())
            .unwrap();
    let v = jsonschema::validator_for(&schema).expect("the schema compiles");
    let errors: Vec<String> = v.iter_errors(&doc).map(|e| format!("{} at {}", e, e.instance_path())).collect();
    assert!(errors.is_empty(), "the CLI's JSON fails its schema: {errors:?}");
    for broken in [
        {
            let mut d = doc.clone();
            d["pairs"][0]["a"].as_object_mut().unwrap().remove("quaternion_xyzw");
            d
        },
        {
            let mut d = doc.clone();
            d["pairs"][0]["score"] = serde_json::json!("high");
            d
        },
        {
            let mut d = doc.clone();
            d["pairs"][0]["b"]["grip"] = serde_json::json!(1);
            d
        },
        {
            let mut d = doc.clone();
            d.as_object_mut().unwrap().remove("frame_id");
            d
        },
    ] {
        assert!(!v.is_valid(&broken), "a broken document passes the schema");
    }
    // the settings block: what reproduces the result
    let st = &doc["settings"];
    assert_eq!(st["engine_version"], env!("CARGO_PKG_VERSION"));
    let sha = st["weights_sha256"].as_str().unwrap();
    let file_sha: String = {
        use sha2::Digest;
        sha2::Sha256::digest(std::fs::read(w.join("model.safetensors")).unwrap()).iter().map(|b| format!("{b:02x}")).collect()
    };
    assert_eq!(sha, file_sha, "the weights' hash is sha256sum of the model file this project wrote");
    assert_eq!(st["inference"]["refine"], "none", "the effective settings, the call's overrides applied");
    assert_eq!(st["inference"]["grasp_threshold"], 0.0);
    assert!(st["inference"]["seed"].is_u64());
    let img = image::open(&png).unwrap().to_rgb8();
    let (wd, ht) = img.dimensions();
    let count = |c: [u8; 3], x0: u32, x1: u32, y0: u32, y1: u32| {
        (y0..y1).flat_map(|y| (x0..x1).map(move |x| (x, y))).filter(|&(x, y)| img.get_pixel(x, y).0 == c).count()
    };
    let views_h = ht - 64;
    for (rank, c) in RANK_COLOURS.iter().take(3).enumerate() {
        assert!(count(*c, 0, wd / 2, 0, views_h) > 20, "rank {} colour in the left view", rank + 1);
        assert!(count(*c, wd / 2, wd, 0, views_h) > 20, "rank {} colour in the right view", rank + 1);
        assert!(count(*c, 0, wd, views_h, ht) >= 14 * 22, "rank {} swatch in the legend", rank + 1);
    }
    // only the top 3 are in colour: rank 4's colour is nowhere
    assert_eq!(count(RANK_COLOURS[3], 0, wd, 0, ht), 0);
    check_html_view(&page, &doc);
    let _ = std::fs::remove_dir_all(&d);
}

/// The HTML view holds the cloud, the top 3 pairs (rank colours, both
/// grippers' boxes, the centres the JSON has) and the rest as faint lines;
/// and a headless Chromium runs its script to the end.
fn check_html_view(page: &Path, doc: &serde_json::Value) {
    use partialbigrasp::io::render::RANK_COLOURS;
    let html = std::fs::read_to_string(page).unwrap();
    let tag = r#"<script id="scene" type="application/json">"#;
    let body = &html[html.find(tag).expect("the data block") + tag.len()..];
    let data: serde_json::Value = serde_json::from_str(&body[..body.find("</script>").unwrap()]).unwrap();
    let n = doc["pairs"].as_array().unwrap().len();
    assert_eq!(data["points"].as_array().unwrap().len(), 3 * 1500, "every cloud point");
    assert_eq!(data["total_pairs"], n);
    let pairs = data["pairs"].as_array().unwrap();
    assert_eq!(pairs.len(), 3, "--image-pairs 3");
    let boxes = partialbigrasp::geometry::gripper::GripperConfig::default().collision_boxes(0.04).len();
    for (k, p) in pairs.iter().enumerate() {
        let c = RANK_COLOURS[k];
        assert_eq!(p["colour"], format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2]));
        assert_eq!(p["rank"], k + 1);
        assert_eq!(p["edges"].as_array().unwrap().len(), 2 * boxes * 12 * 6, "both grippers' box edges");
        for (j, arm) in ["a", "b"].iter().enumerate() {
            for i in 0..3 {
                let want = doc["pairs"][k][arm]["tcp"][i].as_f64().unwrap();
                assert!((p["tcps"][j][i].as_f64().unwrap() - want).abs() < 1e-3, "pair {k} {arm}: the JSON's centre");
            }
        }
    }
    assert_eq!(data["faint"].as_array().unwrap().len(), 6 * (n - 3), "the other pairs as faint lines");
    // the page in a browser: the script parses its data and draws to the end
    if std::env::var_os("PARTIALBIGRASP_NO_BROWSER").is_some() {
        eprintln!("SKIPPED (PARTIALBIGRASP_NO_BROWSER is set): the HTML view was not run in a browser");
        return;
    }
    let browser = ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|b| Command::new(b).arg("--version").output().is_ok_and(|o| o.status.success()))
        .expect("no chromium for the HTML view's test: apt-get install chromium (.ci/run does), or set PARTIALBIGRASP_NO_BROWSER=1 to skip it loudly");
    let profile = page.with_file_name("chromium-profile");
    let out = Command::new(browser)
        .args(["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--virtual-time-budget=5000"])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg("--window-size=1200,900")
        .arg("--dump-dom")
        .arg(format!("file://{}", page.display()))
        .output()
        .unwrap();
    let dom = String::from_utf8_lossy(&out.stdout);
    let want = format!("drew 1500 points, 3 pairs in colour (");
    assert!(dom.contains(&want), "the page's script did not finish: {}", &dom[..dom.len().min(400)]);
    let faint = n - 3;
    let segments = 3 * (2 * boxes * 12 + 1) + faint;
    assert!(dom.contains(&format!("({segments} segments) of {n}")), "segments drawn: {}", &dom[dom.find("drew").unwrap()..][..120]);
    assert_eq!(dom.matches(r#"class="pair""#).count(), 3, "three legend entries");
}
