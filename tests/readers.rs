//! Readers that no file can crash: every input format the project reads, valid
//! files mutated by class, each case required to give an `Err` with a message
//! or an `Ok` — never a panic, an abort, an allocation larger than the file
//! justifies, or a hang.
//!
//! Classes (each seeded): truncation at every length class, random byte flips,
//! headers that claim 10¹² elements or 2⁶⁰-byte lengths, NaN / inf / huge
//! values in every numeric field of the text formats, wrong dtypes, swapped
//! endianness. `READERS_CASES=n` multiplies the random classes (default 1 ≈
//! 3 000 cases in a few seconds). The allocation bound is checked by a
//! counting global allocator (this test binary only): no single allocation
//! may exceed 64 × the input's size + 16 MiB, or for images the 8 bytes a
//! pixel that the camera's size allows.
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use partialbigrasp::io::{cloud, rgbd};
use partialbigrasp::model::rng::SplitMix64;
use partialbigrasp::model::{Config, Weights};

struct Counting;

thread_local! {
    static LARGEST: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let _ = LARGEST.try_with(|m| m.set(m.get().max(l.size())));
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        let _ = LARGEST.try_with(|m| m.set(m.get().max(n)));
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static A: Counting = Counting;

/// Cases run, and the largest allocation seen relative to its bound.
#[derive(Default)]
struct Tally {
    cases: usize,
    ok: usize,
    err: usize,
}

/// Run one case: no panic, a non-empty message on error, within time and the allocation bound.
fn case<T, E: std::fmt::Display>(t: &mut Tally, what: &str, bound: usize, f: impl FnOnce() -> Result<T, E>) {
    LARGEST.with(|m| m.set(0));
    let start = Instant::now();
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    let dt = start.elapsed();
    let largest = LARGEST.with(|m| m.get());
    let r = r.unwrap_or_else(|_| panic!("{what}: the reader panicked"));
    assert!(dt < Duration::from_secs(3), "{what}: took {dt:?}");
    assert!(largest <= bound, "{what}: allocated {largest} bytes at once (bound {bound})");
    t.cases += 1;
    match r {
        Ok(_) => t.ok += 1,
        Err(e) => {
            assert!(!e.to_string().trim().is_empty(), "{what}: an error without a message");
            t.err += 1;
        }
    }
}

fn bound(len: usize) -> usize {
    64 * len + (16 << 20)
}

fn reps() -> usize {
    std::env::var("READERS_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(1).max(1)
}

/// Truncations at every length class: 0..64 bytes one by one, then 1/16 steps, then len − 1.
fn truncations(len: usize) -> Vec<usize> {
    let mut v: Vec<usize> = (0..len.min(64)).collect();
    v.extend((1..16).map(|k| k * len / 16));
    v.push(len.saturating_sub(1));
    v.sort_unstable();
    v.dedup();
    v
}

/// `n` copies of `b` with 1–8 random bytes replaced.
fn flips(rng: &mut SplitMix64, b: &[u8], n: usize) -> Vec<Vec<u8>> {
    (0..n)
        .map(|_| {
            let mut m = b.to_vec();
            for _ in 0..1 + rng.below(8) {
                let i = rng.below(m.len());
                m[i] = rng.below(256) as u8;
            }
            m
        })
        .collect()
}

/// Every number token of a text replaced, one at a time, by each of `with`.
fn numeric_swaps(text: &str, with: &[&str], max: usize) -> Vec<String> {
    let bytes = text.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        if c.is_ascii_digit() || (c == b'-' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit)) {
            let s = i;
            i += 1;
            while i < bytes.len() && (bytes[i].is_ascii_digit() || matches!(bytes[i], b'.' | b'e' | b'E' | b'-' | b'+')) {
                i += 1;
            }
            spans.push((s, i));
        } else {
            i += 1;
        }
    }
    let step = (spans.len() / max.max(1)).max(1);
    let mut out = Vec::new();
    for &(s, e) in spans.iter().step_by(step) {
        for w in with {
            out.push(format!("{}{w}{}", &text[..s], &text[e..]));
        }
    }
    out
}

fn sample_cloud() -> Vec<[f32; 3]> {
    let mut rng = SplitMix64::new(3);
    (0..257).map(|_| [rng.next_f32() - 0.5, rng.next_f32() - 0.5, rng.next_f32()]).collect()
}

fn ply_ascii(p: &[[f32; 3]]) -> Vec<u8> {
    let mut s = format!(
        "ply\nformat ascii 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nend_header\n",
        p.len()
    );
    for q in p {
        s.push_str(&format!("{} {} {} 7\n", q[0], q[1], q[2]));
    }
    s.into_bytes()
}

fn ply_binary(p: &[[f32; 3]], big: bool) -> Vec<u8> {
    let fmt = if big { "binary_big_endian" } else { "binary_little_endian" };
    let mut b = format!(
        "ply\nformat {fmt} 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nend_header\n",
        p.len()
    )
    .into_bytes();
    for q in p {
        for c in q {
            b.extend(if big { c.to_be_bytes() } else { c.to_le_bytes() });
        }
        b.push(7);
    }
    b
}

/// PCD with an intensity field before x and a COUNT-2 field after z.
fn pcd(p: &[[f32; 3]], binary: bool) -> Vec<u8> {
    let mut b = format!(
        "# .PCD v0.7\nVERSION 0.7\nFIELDS intensity x y z extra\nSIZE 2 4 4 4 4\nTYPE U F F F F\nCOUNT 1 1 1 1 2\nWIDTH {}\nHEIGHT 1\n\
         VIEWPOINT 0 0 0 1 0 0 0\nPOINTS {}\nDATA {}\n",
        p.len(),
        p.len(),
        if binary { "binary" } else { "ascii" }
    )
    .into_bytes();
    for q in p {
        if binary {
            b.extend(9u16.to_le_bytes());
            for c in q {
                b.extend(c.to_le_bytes());
            }
            b.extend([0u8; 8]);
        } else {
            b.extend(format!("9 {} {} {} 0 0\n", q[0], q[1], q[2]).bytes());
        }
    }
    b
}

fn npy(p: &[[f32; 3]], descr: &str, fortran: bool, shape: &str) -> Vec<u8> {
    let header = format!("{{'descr': '{descr}', 'fortran_order': {}, 'shape': {shape}, }}", if fortran { "True" } else { "False" });
    let mut b = b"\x93NUMPY\x01\x00".to_vec();
    let pad = 64 - (10 + header.len() + 1) % 64;
    let h = format!("{header}{}\n", " ".repeat(pad));
    b.extend((h.len() as u16).to_le_bytes());
    b.extend(h.as_bytes());
    let at = |i: usize, a: usize| p[i][a];
    let (n, order): (usize, Vec<(usize, usize)>) = if fortran {
        (p.len(), (0..3).flat_map(|a| (0..p.len()).map(move |i| (i, a))).collect())
    } else {
        (p.len(), (0..p.len()).flat_map(|i| (0..3).map(move |a| (i, a))).collect())
    };
    let _ = n;
    for (i, a) in order {
        let v = at(i, a);
        match descr {
            "<f4" => b.extend(v.to_le_bytes()),
            ">f4" => b.extend(v.to_be_bytes()),
            "<f8" => b.extend((v as f64).to_le_bytes()),
            ">f8" => b.extend((v as f64).to_be_bytes()),
            _ => b.extend(v.to_le_bytes()),
        }
    }
    b
}

#[test]
fn cloud_readers_survive_every_mutation_class() {
    let pts = sample_cloud();
    let mut t = Tally::default();
    let mut rng = SplitMix64::new(2026);
    let n = 120 * reps();
    let files: Vec<(&str, Vec<u8>, fn(&[u8]) -> Result<Vec<[f32; 3]>, String>)> = vec![
        ("ply ascii", ply_ascii(&pts), cloud::parse_ply),
        ("ply binary le", ply_binary(&pts, false), cloud::parse_ply),
        ("ply binary be", ply_binary(&pts, true), cloud::parse_ply),
        ("npy <f4", npy(&pts, "<f4", false, "(257, 3)"), cloud::parse_npy),
        ("npy >f8 fortran", npy(&pts, ">f8", true, "(257, 3)"), cloud::parse_npy),
        ("xyz", pts.iter().map(|p| format!("{} {} {}\n", p[0], p[1], p[2])).collect::<String>().into_bytes(), cloud::parse_xyz),
        ("pcd ascii", pcd(&pts, false), cloud::parse_pcd),
        ("pcd binary", pcd(&pts, true), cloud::parse_pcd),
    ];
    for (name, good, parse) in &files {
        // the valid file reads back exactly (swapped endianness and Fortran order included)
        let back = parse(good).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(back.len(), pts.len(), "{name}");
        assert!(back.iter().zip(&pts).all(|(a, b)| (0..3).all(|k| (a[k] - b[k]).abs() < 1e-6)), "{name}: values");
        for cut in truncations(good.len()) {
            case(&mut t, &format!("{name} truncated to {cut}"), bound(cut), || parse(&good[..cut]));
        }
        for (k, m) in flips(&mut rng, good, n).iter().enumerate() {
            case(&mut t, &format!("{name} flip case {k}"), bound(m.len()), || parse(m));
        }
    }
    // headers that claim far more than the file holds
    let bombs: Vec<(String, Vec<u8>)> = vec![
        (
            "ply ascii 10^12".into(),
            String::from_utf8(ply_ascii(&pts[..2])).unwrap().replace("vertex 2", "vertex 1000000000000").into_bytes(),
        ),
        ("ply binary 2^60".into(), {
            let mut b = ply_binary(&pts[..2], false);
            let s = String::from_utf8_lossy(&b).replace("vertex 2\n", "vertex 1152921504606846976\n");
            let end = s.find("end_header\n").unwrap() + 11;
            let mut h = s[..end].as_bytes().to_vec();
            h.extend(&b.split_off(b.len() - 26));
            h
        }),
        ("npy 10^12 rows".into(), npy(&pts[..2], "<f4", false, "(1000000000000, 3)")),
        ("npy 2^60 rows".into(), npy(&pts[..2], "<f8", false, "(1152921504606846976, 3)")),
        ("npy u32 header length 2^31".into(), {
            let mut b = npy(&pts[..2], "<f4", false, "(2, 3)");
            b[6] = 2;
            b.splice(8..10, [0, 0, 0, 0x80]);
            b
        }),
        ("npy 3-d shape".into(), npy(&pts[..2], "<f4", false, "(2, 3, 1)")),
        (
            "pcd ascii 10^12".into(),
            String::from_utf8(pcd(&pts[..2], false)).unwrap().replace("POINTS 2", "POINTS 1000000000000").into_bytes(),
        ),
        (
            "pcd binary 2^60".into(),
            String::from_utf8_lossy(&pcd(&pts[..2], true)).replace("POINTS 2", "POINTS 1152921504606846976").into_bytes(),
        ),
        ("npy N×4".into(), npy(&pts[..2], "<f4", false, "(1, 4)")),
    ];
    for (name, b) in &bombs {
        let parse = if name.starts_with("ply") {
            cloud::parse_ply
        } else if name.starts_with("pcd") {
            cloud::parse_pcd
        } else {
            cloud::parse_npy
        };
        case(&mut t, name, bound(b.len()), || parse(b));
    }
    // wrong dtypes
    for d in ["<i4", "<f2", "|u1", "<c8", "|b1", "O", "<U3", ""] {
        let b = npy(&pts[..4], d, false, "(4, 3)");
        case(&mut t, &format!("npy dtype {d:?}"), bound(b.len()), || cloud::parse_npy(&b));
    }
    for ty in ["char", "uchar", "short", "ushort", "int", "uint", "double", "int8", "float64", "list uchar int", "bogus"] {
        let s = String::from_utf8(ply_binary(&pts[..4], false)).unwrap_or_default();
        let b =
            String::from_utf8_lossy(&ply_binary(&pts[..4], false)).replace("property float y", &format!("property {ty} y")).into_bytes();
        let _ = s;
        case(&mut t, &format!("ply type {ty}"), bound(b.len()), || cloud::parse_ply(&b));
    }
    // NaN / inf / huge values in the text formats
    let ascii = String::from_utf8(ply_ascii(&pts[..8])).unwrap();
    let xyz: String = pts[..8].iter().map(|p| format!("{} {} {}\n", p[0], p[1], p[2])).collect();
    for m in numeric_swaps(&ascii, &["nan", "inf", "-inf", "1e39", "-0", "18446744073709551617"], 40) {
        case(&mut t, "ply ascii numeric", bound(m.len()), || cloud::parse_ply(m.as_bytes()));
    }
    for m in numeric_swaps(&xyz, &["nan", "inf", "-inf", "1e39"], 40) {
        case(&mut t, "xyz numeric", bound(m.len()), || cloud::parse_xyz(m.as_bytes()));
    }
    eprintln!("cloud readers: {} cases, {} Ok, {} Err", t.cases, t.ok, t.err);
    assert!(t.cases > 1500 && t.err > 0 && t.ok > 0, "the classes must produce both outcomes");
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pbg-readers-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn rgbd_reader_survives_every_mutation_class() {
    let demo = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/demo");
    let (depth, mask, camera) = (
        std::fs::read(demo.join("depth.png")).unwrap(),
        std::fs::read(demo.join("mask.png")).unwrap(),
        std::fs::read_to_string(demo.join("camera.json")).unwrap(),
    );
    let cam = rgbd::parse_camera(&camera).unwrap();
    let (w, h) = (cam.width.unwrap_or(rgbd::MAX_SIDE_UNKNOWN) as usize, cam.height.unwrap_or(rgbd::MAX_SIDE_UNKNOWN) as usize);
    let img_bound = 8 * w * h + (16 << 20);
    let d = tmp("rgbd");
    let (dp, mp, cp) = (d.join("depth.png"), d.join("mask.png"), d.join("camera.json"));
    let run = |dep: &[u8], msk: &[u8], cj: &str| {
        std::fs::write(&dp, dep).unwrap();
        std::fs::write(&mp, msk).unwrap();
        std::fs::write(&cp, cj).unwrap();
        rgbd::cloud_from_rgbd(&dp, Some(&mp), &cp)
    };
    assert!(!run(&depth, &mask, &camera).unwrap().is_empty(), "the demo reads");
    let mut t = Tally::default();
    let mut rng = SplitMix64::new(7);
    let n = 40 * reps();
    for cut in truncations(depth.len()) {
        case(&mut t, &format!("depth truncated to {cut}"), img_bound, || run(&depth[..cut], &mask, &camera));
    }
    for cut in truncations(mask.len()) {
        case(&mut t, &format!("mask truncated to {cut}"), img_bound, || run(&depth, &mask[..cut], &camera));
    }
    for (k, m) in flips(&mut rng, &depth, n).iter().enumerate() {
        case(&mut t, &format!("depth flip {k}"), img_bound, || run(m, &mask, &camera));
    }
    for (k, m) in flips(&mut rng, &mask, n).iter().enumerate() {
        case(&mut t, &format!("mask flip {k}"), img_bound, || run(&depth, m, &camera));
    }
    // a PNG header that claims 2^31 × 2^31 pixels (IHDR width/height at bytes 16..24)
    let mut bomb = depth.clone();
    bomb[16..24].copy_from_slice(&[0x7f, 0xff, 0xff, 0xff, 0x7f, 0xff, 0xff, 0xff]);
    case(&mut t, "depth IHDR 2^31 × 2^31", img_bound, || run(&bomb, &mask, &camera));
    // the camera without its size: the image still reads within the unknown-size cap
    let v: serde_json::Value = serde_json::from_str(&camera).unwrap();
    let mut nosize = v.clone();
    nosize.as_object_mut().unwrap().remove("width");
    nosize.as_object_mut().unwrap().remove("height");
    case(&mut t, "camera without width/height", 8 * 4096 * 4096 + (16 << 20), || run(&depth, &mask, &nosize.to_string()));
    // camera JSON: every numeric field NaN / inf / huge / negative, truncations, flips
    for m in numeric_swaps(&camera, &["NaN", "1e999", "-1e999", "1e39", "-5", "0", "4294967297", "18446744073709551616"], 30) {
        case(&mut t, "camera numeric", img_bound.max(bound(m.len())), || run(&depth, &mask, &m));
    }
    for cut in truncations(camera.len()) {
        case(&mut t, &format!("camera truncated to {cut}"), img_bound, || run(&depth, &mask, &camera[..cut]));
    }
    for m in flips(&mut rng, camera.as_bytes(), n) {
        let s = String::from_utf8_lossy(&m).into_owned();
        case(&mut t, "camera flip", img_bound, || run(&depth, &mask, &s));
    }
    eprintln!("rgbd reader: {} cases, {} Ok, {} Err", t.cases, t.ok, t.err);
    assert!(t.cases > 300 && t.err > 0 && t.ok > 0);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn config_and_weights_readers_survive_every_mutation_class() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("weights/default");
    let text = std::fs::read_to_string(dir.join("config.json")).unwrap();
    let bytes = std::fs::read(dir.join("model.safetensors")).unwrap();
    let cfg: Config = serde_json::from_str(&text).unwrap();
    let parse_cfg = |s: &str| -> Result<Config, String> {
        let c: Config = serde_json::from_str(s).map_err(|e| e.to_string())?;
        c.validate()?;
        Ok(c)
    };
    let mut t = Tally::default();
    let mut rng = SplitMix64::new(11);
    let n = 40 * reps();
    for m in numeric_swaps(&text, &["NaN", "1e999", "-1", "0", "1e30", "18446744073709551616", "4294967297"], 60) {
        case(&mut t, "config numeric", bound(m.len()), || parse_cfg(&m));
    }
    for cut in truncations(text.len()) {
        case(&mut t, &format!("config truncated to {cut}"), bound(cut), || parse_cfg(&text[..cut]));
    }
    for m in flips(&mut rng, text.as_bytes(), n) {
        let s = String::from_utf8_lossy(&m).into_owned();
        case(&mut t, "config flip", bound(s.len()), || parse_cfg(&s));
    }
    let load = |b: &[u8]| Weights::from_bytes(&cfg, b, "model.safetensors");
    for cut in truncations(bytes.len()) {
        case(&mut t, &format!("weights truncated to {cut}"), bound(cut), || load(&bytes[..cut]));
    }
    // byte flips: in the JSON header (names, dtypes, shapes, offsets) and in the data
    let hlen = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
    for k in 0..n {
        let mut m = bytes.clone();
        for _ in 0..1 + rng.below(4) {
            let i = if k % 2 == 0 { 8 + rng.below(hlen) } else { rng.below(m.len()) };
            m[i] = rng.below(256) as u8;
        }
        case(&mut t, &format!("weights flip {k}"), bound(m.len()), || load(&m));
    }
    for claim in [1u64 << 60, u64::MAX, (bytes.len() as u64) + 1, 0] {
        let mut m = bytes.clone();
        m[..8].copy_from_slice(&claim.to_le_bytes());
        case(&mut t, &format!("weights header length {claim}"), bound(m.len()), || load(&m));
    }
    // NaN / inf in the data: the loader checks finiteness and names the tensor
    let mut nan = bytes.clone();
    let last = nan.len() - 4;
    nan[last..].copy_from_slice(&f32::NAN.to_le_bytes());
    case(&mut t, "weights with a NaN", bound(nan.len()), || load(&nan));
    assert!(load(&nan).is_err(), "a NaN weight is refused");
    eprintln!("config + weights readers: {} cases, {} Ok, {} Err", t.cases, t.ok, t.err);
    assert!(t.cases > 300 && t.err > 0);
}
