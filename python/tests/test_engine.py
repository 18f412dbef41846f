"""The Python package against the CLI and the engine's own checks.

Run by `bash python/test.sh` (part of the README's test command). The CLI
binary is `target/release/partialbigrasp` (built by `cargo build --release`),
or the path in $PARTIALBIGRASP_CLI.
"""
import json
import os
import pathlib
import subprocess
import threading
import time

import numpy as np
import pytest

import partialbigrasp as pbg

ROOT = pathlib.Path(__file__).resolve().parents[2]
CLI = pathlib.Path(os.environ.get("PARTIALBIGRASP_CLI", ROOT / "target" / "release" / "partialbigrasp"))
FAST = dict(refine="none")


@pytest.fixture(scope="module")
def engine():
    return pbg.Engine(weights=str(ROOT / "weights" / "default"))


def box_cloud(seed, n=1500):
    """Visible faces (top, front, side) of a 0.5 × 0.3 × 0.4 m box, with noise."""
    rng = np.random.default_rng(seed)
    u, v = rng.random(n), rng.random(n)
    face = np.arange(n) % 3
    pts = np.where(
        (face == 0)[:, None], np.stack([(u - 0.5) * 0.5, (v - 0.5) * 0.3, np.full(n, 0.4)], 1),
        np.where((face == 1)[:, None], np.stack([(u - 0.5) * 0.5, np.full(n, -0.15), v * 0.4], 1),
                 np.stack([np.full(n, 0.25), (u - 0.5) * 0.3, v * 0.4], 1)))
    return (pts + rng.normal(0, 0.002, pts.shape)).astype(np.float32)


def cli(tmp_path, *args):
    out = tmp_path / "cli.json"
    subprocess.run([str(CLI), "grasp", *args, "--out", str(out)], check=True, capture_output=True)
    return json.loads(out.read_text())


def same_pairs(a, b):
    """Two grasps JSON documents hold the same pairs, value for value."""
    assert len(a["pairs"]) == len(b["pairs"]) > 0
    assert a["pairs"] == b["pairs"]
    assert a["counts"] == b["counts"]


def test_demo_pairs_equal_the_cli(engine, tmp_path):
    py = json.loads(engine.grasp(pbg.demo_cloud(), **FAST).to_json())
    same_pairs(py, cli(tmp_path, "--demo", "--refine", "none"))
    assert py["pairing"] == "learned" and py["com"] is not None, "the shipped config ranks pairs by the learned ranker"
    crit = json.loads(engine.grasp(pbg.demo_cloud(), pairing="critic", **FAST).to_json())
    same_pairs(crit, cli(tmp_path, "--demo", "--refine", "none", "--pairing", "critic"))
    assert crit["pairs"] != py["pairs"]


def test_demo_with_local_refinement_equals_the_cli(engine, tmp_path):
    py = json.loads(engine.grasp(pbg.demo_cloud(), refine="local", n_pairs=10, pairing="critic").to_json())
    c = cli(tmp_path, "--demo", "--refine", "local", "--n-pairs", "10", "--pairing", "critic")
    same_pairs(py, c)
    assert py["mppi_samples"] == c["mppi_samples"] > 0


def test_random_cloud_same_seed_equals_the_cli_and_another_seed_differs(engine, tmp_path):
    # More points than the model's 2048, so the seed picks the subsample (with
    # refine="none" that is the only place it acts; a smaller cloud is repeated
    # cyclically and every seed gives the same pairs).
    pts = box_cloud(3, n=3000)
    np.save(tmp_path / "box.npy", pts)
    c = cli(tmp_path, "--cloud", str(tmp_path / "box.npy"), "--refine", "none", "--seed", "7", "--no-validation")
    same_pairs(json.loads(engine.grasp(pts, seed=7, validation=False, **FAST).to_json()), c)
    other = json.loads(engine.grasp(pts, seed=8, validation=False, **FAST).to_json())
    assert other["pairs"] != c["pairs"]


def test_fortran_order_and_float64_give_the_same_pairs(engine):
    pts = box_cloud(4)
    want = engine.grasp(pts, validation=False, **FAST)
    assert len(want) > 0
    for x in (np.asfortranarray(pts), pts.astype(np.float64), np.asfortranarray(pts.astype(np.float64))):
        assert not x.flags.c_contiguous or x.dtype == np.float64
        got = engine.grasp(x, validation=False, **FAST)
        same_pairs(json.loads(got.to_json()), json.loads(want.to_json()))
        np.testing.assert_array_equal(got.poses, want.poses)
    # a strided view (every other row) is read correctly too
    view = np.concatenate([pts, pts])[::2]
    np.testing.assert_array_equal(engine.grasp(view, validation=False, **FAST).poses, engine.grasp(np.ascontiguousarray(view), validation=False, **FAST).poses)


def test_result_arrays_and_json_round_trip(engine):
    r = engine.grasp(pbg.demo_cloud(), **FAST)
    m = len(r)
    assert m > 0
    assert r.poses.shape == (m, 2, 4, 4) and r.poses.dtype == np.float32
    assert r.widths.shape == r.graspability.shape == r.cost_before.shape == r.cost_after.shape == (m, 2)
    assert r.scores.shape == (m,)
    assert np.all(np.diff(r.scores) <= 0), "best first"
    rot = r.poses[:, :, :3, :3]
    np.testing.assert_allclose(rot @ np.swapaxes(rot, -1, -2), np.broadcast_to(np.eye(3), rot.shape), atol=1e-4)
    np.testing.assert_array_equal(r.poses[:, :, 3], np.broadcast_to([0, 0, 0, 1], (m, 2, 4)))
    doc = json.loads(r.to_json())
    assert doc["schema"] == "partialbigrasp.grasps/2"
    assert doc["counts"] == r.counts and doc["reason"] == r.reason
    np.testing.assert_array_equal(np.array([[p["a"]["pose"], p["b"]["pose"]] for p in doc["pairs"]], np.float32), r.poses)
    np.testing.assert_array_equal(np.array([[p["a"]["width"], p["b"]["width"]] for p in doc["pairs"]], np.float32), r.widths)
    np.testing.assert_array_equal(np.array([p["score"] for p in doc["pairs"]], np.float32), r.scores)
    corners = r.gripper_corners()
    assert corners.shape[:2] == (m, 2) and corners.shape[3:] == (8, 3)
    assert set(r.timings) and all(t >= 0 for t in r.timings.values())


def test_cloud_check_keeps_grasps_without_seen_collisions(engine):
    pts = pbg.demo_cloud()
    free = engine.grasp(pts, refine="none", validation=False)
    assert free.cloud_hits.shape == (len(free), 2) and free.cloud_hits.max() > 0, "the demo has grasps through the seen surface"
    r = engine.grasp(pts, refine="none", max_cloud_hits=0)
    assert len(r) > 0 and np.all(r.cloud_hits == 0)
    doc = json.loads(r.to_json())
    np.testing.assert_array_equal(np.array([[p["a"]["cloud_hits"], p["b"]["cloud_hits"]] for p in doc["pairs"]], np.float32), r.cloud_hits)
    # -1 switches the check off: with the occupancy check loosened to max outer < 0.3 (the
    # shipped 0.25 alone already keeps no seen collision on the demo), seen collisions come back
    off = engine.grasp(pts, refine="none", max_cloud_hits=-1, max_outer=0.3)
    assert off.cloud_hits.max() > 0
    # the shipped config checks with max_cloud_hits = 0
    np.testing.assert_array_equal(engine.grasp(pts, refine="none").poses, r.poses)


def test_standoff_palm_margin_and_k_inner_reach_the_engine(engine):
    pts = pbg.demo_cloud()
    base = engine.grasp(pts, refine="none", validation=False)
    assert len(base) > 0
    # standoff: the same pairs, every pose moved back 1 cm along its approach (column 1 of R)
    back = engine.grasp(pts, refine="none", validation=False, standoff=0.01)
    np.testing.assert_array_equal(back.poses[..., :3, :3], base.poses[..., :3, :3])
    np.testing.assert_allclose(back.poses[..., :3, 3], base.poses[..., :3, 3] - 0.01 * base.poses[..., :3, 1], atol=2e-6)
    # palm_margin: the palm's box grows in front of the palm face, so it counts at least the same seen points
    wide = engine.grasp(pts, refine="none", validation=False, palm_margin=0.03)
    np.testing.assert_array_equal(wide.poses, base.poses)
    assert np.all(wide.cloud_hits >= base.cloud_hits) and np.any(wide.cloud_hits > base.cloud_hits)
    # k_inner: the contact term reads another inner point, so the costs change and the poses do not
    k1 = engine.grasp(pts, refine="none", validation=False, k_inner=1)
    np.testing.assert_array_equal(k1.poses, base.poses)
    assert np.any(k1.cost_after != base.cost_after)


def test_fallback_and_validate_unrefined_reach_the_engine(engine):
    pts = pbg.demo_cloud()
    # nothing passes at any pose: the fallback ran and says so; the check at both poses is named
    # (global refinement: the cheaper of the two, and both options act after either)
    r = engine.grasp(pts, refine="global", max_outer=0.0, fallback="unrefined", validate_unrefined=True)
    assert len(r) == 0 and r.fallback and "nor at its unrefined poses" in r.reason, r.reason
    r = engine.grasp(pts, refine="global", max_outer=0.0, fallback="none", validate_unrefined=True)
    assert len(r) == 0 and not r.fallback and "at the refined and the unrefined poses" in r.reason, r.reason
    with pytest.raises(ValueError, match="fallback"):
        engine.grasp(pts, fallback="always")


def test_fewer_pairs_come_with_a_reason(engine):
    r = engine.grasp(pbg.demo_cloud(), refine="none", max_outer=0.0)
    assert len(r) == 0 and r.reason and "validation" in r.reason


@pytest.mark.parametrize(
    "points, exc, match",
    [
        (np.zeros((0, 3), np.float32), ValueError, "empty"),
        (np.zeros((10, 3), np.float32), ValueError, "at least"),
        (np.full((100, 3), np.nan, np.float32), ValueError, "not finite"),
        (np.full((100, 3), np.inf, np.float64), ValueError, "not finite"),
        (np.full((100, 3), 1e3, np.float32), ValueError, "metres"),
        (np.zeros((100, 4), np.float32), ValueError, r"shape \(N, 3\)"),
        (np.zeros((300,), np.float32), ValueError, r"shape \(N, 3\)"),
        (np.zeros((100, 3, 1), np.float32), ValueError, r"shape \(N, 3\)"),
        (np.zeros((100, 3), np.int64), ValueError, "float32 or float64"),
        (np.zeros((100, 3), np.float16), ValueError, "float32 or float64"),
        ([[0.0, 0.0, 0.0]] * 100, TypeError, "numpy array"),
        ("cloud.ply", TypeError, "numpy array"),
    ],
)
def test_bad_clouds_raise_with_the_engines_message(engine, points, exc, match):
    with pytest.raises(exc, match=match):
        engine.grasp(points)


def test_bad_options_raise(engine):
    pts = box_cloud(5)
    for kw, match in [(dict(refine="fast"), "refine"), (dict(pairing="random"), "pairing"), (dict(n_pairs=0), "n_pairs"),
                      (dict(mass=-1.0), "mass"), (dict(local_field="x"), "local_field"), (dict(max_outer=float("nan")), "NaN"),
                      (dict(palm_margin=0.1), "palm_margin"), (dict(k_inner=61), "k_inner"), (dict(standoff=-0.01), "standoff")]:
        with pytest.raises(ValueError, match=match):
            engine.grasp(pts, **kw)
    with pytest.raises(ValueError, match="device"):
        pbg.Engine(device="tpu")


def test_occupancy_is_the_completed_shape_at_the_query_points(engine):
    pts = box_cloud(6)
    rng = np.random.default_rng(1)
    on = pts[rng.choice(len(pts), 300, replace=False)]
    air = on + np.array([0.0, 0.0, 0.45], np.float32)  # 5 cm to 45 cm above the box's top: empty space
    q = np.concatenate([on, air])
    logits = engine.occupancy(pts, q)
    assert logits.shape == (600,) and logits.dtype == np.float32
    np.testing.assert_array_equal(logits, engine.occupancy(pts, q.astype(np.float64)))
    assert np.median(logits[:300]) > np.median(logits[300:]) + 1.0, (np.median(logits[:300]), np.median(logits[300:]))
    with pytest.raises(ValueError, match="query must have shape"):
        engine.occupancy(pts, q[:, :2])
    with pytest.raises(ValueError, match="query point 3"):
        bad = q.copy()
        bad[3, 0] = np.nan
        engine.occupancy(pts, bad)


def test_com_estimate_reaches_the_engine_and_equals_the_cli(engine, tmp_path):
    pts = box_cloud(7)
    np.save(tmp_path / "box.npy", pts)
    # validation off: the pairs carry the estimate; the shipped thresholds may keep none of this synthetic box
    occ = json.loads(engine.grasp(pts, com_estimate="occupancy", validation=False, **FAST).to_json())
    same_pairs(occ, cli(tmp_path, "--cloud", str(tmp_path / "box.npy"), "--refine", "none", "--com-estimate", "occupancy",
                        "--no-validation"))
    box = json.loads(engine.grasp(pts, validation=False, **FAST).to_json())
    assert box["com"]["source"] == "box" and occ["com"]["source"] == "occupancy"
    # the box estimate is the cloud's bounding-box centre (1500 points: no resampling)
    np.testing.assert_allclose(box["com"]["xy"], 0.5 * (pts.min(0) + pts.max(0))[:2], atol=1e-6)
    assert box["pairs"] != occ["pairs"]
    with pytest.raises(ValueError, match="com_estimate"):
        engine.grasp(pts, com_estimate="centroid")


def test_bad_weights_name_the_problem(tmp_path):
    with pytest.raises(pbg.EngineError, match="config.json"):
        pbg.Engine(weights=str(tmp_path))
    src = ROOT / "weights" / "default"
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "config.json").write_text((src / "config.json").read_text())
    (bad / "model.safetensors").write_bytes((src / "model.safetensors").read_bytes()[:1000])
    with pytest.raises(pbg.EngineError):
        pbg.Engine(weights=str(bad))
    cfg = json.loads((src / "config.json").read_text())
    cfg["critic"]["f_lat"] = 9  # every critic tensor now has the wrong shape
    (bad / "config.json").write_text(json.dumps(cfg))
    (bad / "model.safetensors").write_bytes((src / "model.safetensors").read_bytes())
    with pytest.raises(pbg.EngineError, match="critic"):
        pbg.Engine(weights=str(bad))


def test_grasp_rgbd_matches_the_cli_on_the_demo_images(engine, tmp_path):
    cam = json.loads((ROOT / "assets" / "demo" / "camera.json").read_text())
    depth, mask = pbg.read_image16(str(ROOT / "assets/demo/depth.png")), pbg.read_image16(str(ROOT / "assets/demo/mask.png"))
    assert depth.dtype == np.uint16 and depth.shape == mask.shape and depth.ndim == 2
    K = np.array(cam["K"], np.float64).reshape(3, 3) if "K" in cam else np.array(
        [[cam["fx"], 0, cam["cx"]], [0, cam["fy"], cam["cy"]], [0, 0, 1]])
    T = np.array(cam["cam_to_world"], np.float64).reshape(4, 4)
    scale = cam.get("depth_unit_m", cam.get("depth_scale", 0.001))
    r = engine.grasp_rgbd(depth, mask, K, T, scale, refine="none")
    c = cli(tmp_path, "--depth", str(ROOT / "assets/demo/depth.png"), "--mask", str(ROOT / "assets/demo/mask.png"),
            "--camera", str(ROOT / "assets/demo/camera.json"), "--refine", "none")
    same_pairs(json.loads(r.to_json()), c)
    # the bad-image classes of the RGB-D reader
    with pytest.raises(ValueError, match="mask is"):
        engine.grasp_rgbd(depth, mask[:-1], K, T, scale)
    with pytest.raises(ValueError, match="no pixel"):
        engine.grasp_rgbd(depth, np.zeros_like(mask), K, T, scale)
    with pytest.raises(ValueError, match="intrinsics"):
        engine.grasp_rgbd(depth, mask, np.zeros((3, 3)), T, scale)
    with pytest.raises(ValueError, match="3×3"):
        engine.grasp_rgbd(depth, mask, np.eye(4), T, scale)
    with pytest.raises(ValueError, match="rigid"):
        engine.grasp_rgbd(depth, mask, K, np.ones((4, 4)), scale)
    with pytest.raises(ValueError, match="depth scale"):
        engine.grasp_rgbd(depth, mask, K, T, 0.0)
    with pytest.raises(ValueError, match="2-D"):
        engine.grasp_rgbd(depth[None], mask, K, T, scale)


def test_the_gil_is_released_while_the_engine_runs(engine):
    pts = pbg.demo_cloud()
    done, result = threading.Event(), {}

    def work():
        result["r"] = engine.grasp(pts, refine="local", n_pairs=5, pairing="critic")
        done.set()

    t = threading.Thread(target=work)
    t0 = time.perf_counter()
    t.start()
    spins = 0
    while not done.is_set():
        spins += 1  # pure Python: runs only while the engine thread does not hold the GIL
    t.join()
    elapsed = time.perf_counter() - t0
    assert len(result["r"]) > 0
    assert elapsed > 0.5, "the call was too short to tell"
    assert spins > 100_000, f"the main thread ran {spins} iterations in {elapsed:.1f} s: the GIL was held"


def test_read_cloud_reads_what_the_cli_reads(tmp_path):
    pts = box_cloud(6)
    np.save(tmp_path / "c.npy", pts)
    np.testing.assert_array_equal(pbg.read_cloud(str(tmp_path / "c.npy")), pts)
    (tmp_path / "bad.npy").write_bytes(b"\x93NUMPY garbage")
    with pytest.raises(ValueError):
        pbg.read_cloud(str(tmp_path / "bad.npy"))


def test_the_example_writes_the_gripper_meshes(tmp_path):
    """On the shipped demo scene (the example's default cloud), where the shipped model finds pairs;
    a synthetic box may get none from a model, with the reason printed (the result's own check)."""
    import sys

    out = tmp_path / "g.obj"
    ex = ROOT / "python" / "examples" / "grasp_file.py"
    subprocess.run([sys.executable, str(ex), "--refine", "none", "--device", "cpu", "--out", str(out)], check=True, capture_output=True)
    n_cloud = len(pbg.demo_cloud())
    lines = out.read_text().splitlines()
    verts = [l for l in lines if l.startswith("v ")]
    faces = [l for l in lines if l.startswith("f ")]
    groups = [l for l in lines if l.startswith("g ")]
    assert len(groups) > 0 and len(faces) == 12 * (len(verts) - n_cloud) // 8
    assert max(int(i) for f in faces for i in f.split()[1:]) == len(verts)


def test_the_json_gives_a_robot_its_poses_arms_and_frame(engine, tmp_path):
    """Schema 2: per grasp position, quaternion (x, y, z, w) and centre; a = the smaller centre y;
    frame_id; and the ROS 2 example turns it into a PoseArray-shaped message."""
    # validation off: this is the layout of the pairs; the shipped thresholds may keep none of this synthetic box
    r = engine.grasp(box_cloud(3), validation=False, **FAST)
    doc = json.loads(r.to_json(frame_id="base_link"))
    assert doc["frame_id"] == "base_link" and doc["gripper"]["max_width"] > 0
    depth = doc["gripper"]["depth"]
    assert len(doc["pairs"]) > 0
    for p in doc["pairs"]:
        assert p["a"]["tcp"][1] <= p["b"]["tcp"][1], "a is the right arm: the smaller centre y"
        for g in (p["a"], p["b"]):
            m = np.array(g["pose"])
            x, y, z, w = g["quaternion_xyzw"]
            q = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                          [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                          [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
            np.testing.assert_allclose(q, m[:3, :3], atol=1e-4)
            np.testing.assert_allclose(g["position"], m[:3, 3], atol=1e-6)
            np.testing.assert_allclose(g["tcp"], m[:3, 3] + depth * m[:3, 1], atol=1e-5)
    # the ROS 2 example (a plain dict without ROS)
    import importlib.util
    spec = importlib.util.spec_from_file_location("ros2_pose_array", ROOT / "python" / "examples" / "ros2_pose_array.py")
    ex = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ex)
    msg = ex.pose_array(doc)
    if isinstance(msg, dict):
        assert msg["header"]["frame_id"] == "base_link"
        assert len(msg["poses"]) == 2 * len(doc["pairs"])
        first = msg["poses"][0]
        assert [first["position"][k] for k in "xyz"] == doc["pairs"][0]["a"]["tcp"]
        assert [first["orientation"][k] for k in "xyzw"] == doc["pairs"][0]["a"]["quaternion_xyzw"]
    else:  # ROS 2 installed
        assert msg.header.frame_id == "base_link" and len(msg.poses) == 2 * len(doc["pairs"])


def test_any_setting_goes_through_the_one_override_path(engine):
    """Issue 31: keywords are config.json's inference keys (or a short name), the same path as the CLI's --set."""
    pts = box_cloud(5)
    r = engine.grasp(pts, refine="none", n_pairs_out=3, physics={"iters": 8}, validation=False)
    st = json.loads(r.to_json())["settings"]["inference"]
    assert st["n_pairs_out"] == 3 and st["physics"]["iters"] == 8 and st["refine"] == "none"
    assert st["max_outer_occ"] == 2.0 and st["min_inner_occ"] == -1.0 and st["max_cloud_hits"] is None
    assert len(r) <= 3
    with pytest.raises(TypeError, match="unknown setting 'n_pair'"):
        engine.grasp(pts, n_pair=3)
    with pytest.raises(ValueError, match="local_field"):
        engine.grasp(pts, local_field="per-day")
    assert pbg.setting_key("mass") == "physics.mass" and pbg.setting_key("physics") == "physics"
    with pytest.raises(TypeError):
        pbg.setting_key("masss")


def test_the_stubs_typed_keywords_are_settings():
    """The keywords the .pyi types by name must be names the override path knows (no drift)."""
    import ast
    import pathlib
    stub = next(pathlib.Path(pbg.__file__).parent.glob("*.pyi"))
    tree = ast.parse(stub.read_text())
    eng = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Engine")
    for fn in (n for n in eng.body if isinstance(n, ast.FunctionDef) and n.name in ("grasp", "grasp_rgbd")):
        names = [a.arg for a in fn.args.kwonlyargs]
        assert len(names) > 10 and fn.args.kwarg is not None
        for name in names:
            if name in ("validation", "units_check"):
                continue
            pbg.setting_key(name)


def test_a_cloud_in_centimetres_is_refused_with_its_units(engine):
    pts = box_cloud(5) * 100.0
    with pytest.raises(ValueError, match=r"centimetres.*points \* 0.01.*units_check=False"):
        engine.grasp(pts)


def test_none_keeps_the_models_setting(engine):
    r = engine.grasp(box_cloud(5), refine="none", pairing=None, n_pairs=None, validation=False)
    st = json.loads(r.to_json())["settings"]["inference"]
    assert st["pairing"] == engine.config["inference"]["pairing"]
    assert st["n_pairs_out"] == engine.config["inference"]["n_pairs_out"]


EVAL = pathlib.Path(os.environ.get("PARTIALBIGRASP_EVAL", ROOT / "target" / "release" / "partialbigrasp-eval"))


def _setting_alternatives(shipped):
    """(dotted key, shipped value, another valid value) for every setting in `shipped`:
    booleans flipped, integers + 1, floats (and lists of them) × 0.9 + 0.013, enums the next variant (from the committed schema),
    off (null) → 3 or a point."""
    schema = json.loads((ROOT / "docs" / "grasps.schema.json").read_text())
    defs = schema["$defs"]

    def target(prop):
        refs = [prop.get("$ref")] + [x.get("$ref") for x in prop.get("anyOf", []) + prop.get("oneOf", [])]
        ref = next((r for r in refs if r), None)
        return defs[ref.split("/")[-1]] if ref else {}

    def walk(d, props, prefix):
        for k, v in d.items():
            p, key = props.get(k, {}), prefix + k
            if isinstance(v, dict):
                yield from walk(v, target(p).get("properties", {}), key + ".")
            elif isinstance(v, bool):
                yield key, v, not v
            elif isinstance(v, int):
                yield key, v, v + 1
            elif isinstance(v, float):
                yield key, v, round(v * 0.9 + 0.013, 4)
            elif isinstance(v, str):
                variants = [o["const"] for o in target(p).get("oneOf", []) if "const" in o]
                assert len(variants) > 1, f"{key}: no variants in the schema"
                yield key, v, next(x for x in variants if x != v)
            elif v is None:  # off: an integer limit, or a point (`physics.com`)
                types = p.get("type", [])
                yield key, v, [0.1, -0.05, 0.2] if "array" in types else 3
            elif isinstance(v, list) and all(isinstance(x, float) for x in v):
                yield key, v, [round(x * 0.9 + 0.013, 4) for x in v]
            else:
                raise AssertionError(f"{key}: a setting of an unexpected kind: {v!r}")

    return list(walk(shipped, defs["InferenceConfig"]["properties"], ""))


def _settings_via_process(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    return json.loads(r.stdout) if r.returncode == 0 else ("error", r.stderr.strip().splitlines()[-1])


def test_every_shipped_setting_means_the_same_through_set_python_and_the_evaluator(engine):
    """Issue 31: one source for settings. Every setting of the shipped model (the keys of its config.json and
    the defaults it leaves out), set to another valid value
    through the CLI's --set, Python's keyword and the evaluator's --set, gives the same effective settings:
    the shipped ones with that key changed, and nothing else."""
    base = engine.settings()  # the shipped model's effective settings: config.json's and every default
    alts = _setting_alternatives(base)
    in_file = json.loads((ROOT / "weights" / "default" / "config.json").read_text())["inference"]
    file_keys = {f"{k}.{s}" if isinstance(v, dict) else k for k, v in in_file.items() for s in (v if isinstance(v, dict) else [None])}
    assert file_keys <= {k for k, _, _ in alts}, file_keys - {k for k, _, _ in alts}
    assert len(alts) >= 40, f"only {len(alts)} settings found"
    checked = 0
    for key, shipped, alt in alts:
        text = json.dumps(alt)
        via_cli = _settings_via_process([str(CLI), "settings", "--weights", str(ROOT / "weights" / "default"), "--set", f"{key}={text}"])
        via_eval = _settings_via_process([str(EVAL), "settings", "--weights", str(ROOT / "weights" / "default"), "--set", f"{key}={text}"])
        try:
            via_py = engine.settings(**{key: alt})
        except (TypeError, ValueError) as e:
            via_py = ("error", str(e))
        assert isinstance(via_cli, dict), f"{key}={text}: the CLI refused it: {via_cli}"
        assert via_cli == via_py == via_eval, f"{key}={text}: CLI {via_cli}\nPython {via_py}\nevaluator {via_eval}"
        want = json.loads(json.dumps(base))
        *path, leaf = key.split(".")
        node = want
        for p in path:
            node = node[p]
        got = via_cli
        for p in path:
            got = got[p]
        assert got[leaf] == (pytest.approx(alt, rel=1e-6) if isinstance(alt, (float, list)) else alt), f"{key}: {got[leaf]!r} != {alt!r}"
        node[leaf] = got[leaf]
        assert via_cli == want, f"{key}: another setting changed too"
        checked += 1
    assert checked == len(alts)
