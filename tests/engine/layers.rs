//! The layer rules of the crate, checked on its sources (no GPU needed):
//! the CPU reference shares nothing with the device path but the kernel
//! contracts; the contracts import neither side; the model is composition only;
//! the pipeline's functions stay short enough to read.
use std::path::{Path, PathBuf};

fn sources(dir: &str) -> Vec<(PathBuf, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
    let mut out = Vec::new();
    let mut stack = vec![root];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap_or_else(|e| panic!("{}: {e}", d.display())) {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let text = std::fs::read_to_string(&p).unwrap();
                out.push((p, text));
            }
        }
    }
    assert!(!out.is_empty(), "no sources under {dir}");
    out
}

/// Code lines only (comments dropped), so a doc link does not count as an import.
fn code(text: &str) -> String {
    text.lines().filter(|l| !l.trim_start().starts_with("//")).collect::<Vec<_>>().join("\n")
}

/// Every path into `modules` that a file names, as `(line, text)`.
fn uses_of(text: &str, modules: &[&str]) -> Vec<String> {
    let c = code(text);
    let mut hits = Vec::new();
    for (i, line) in c.lines().enumerate() {
        let l = line.replace(' ', "");
        for m in modules {
            // `crate::gpu`, `super::super::gpu`, or `crate::{gpu, …}` / `crate::{…, kernels::x}`
            let direct = l.contains(&format!("crate::{m}")) || l.contains(&format!("super::super::{m}"));
            let grouped = l.contains("crate::{") && (l.contains(&format!("{{{m}")) || l.contains(&format!(",{m}")));
            if direct || grouped {
                hits.push(format!("line {}: {}", i + 1, line.trim()));
            }
        }
        if l.contains("wgpu::") {
            hits.push(format!("line {}: {}", i + 1, line.trim()));
        }
    }
    hits
}

#[test]
fn cpu_reference_imports_only_the_contracts() {
    let files = sources("src/cpu");
    assert!(files.len() >= 27, "expected every kernel's CPU twin, found {} files", files.len());
    for (p, text) in &files {
        let hits = uses_of(text, &["gpu", "kernels", "backend", "pipeline", "model"]);
        assert!(hits.is_empty(), "{} reaches past the contracts: {hits:?}", p.display());
    }
}

#[test]
fn contracts_import_neither_side() {
    for (p, text) in sources("src/contract") {
        let hits = uses_of(&text, &["gpu", "kernels", "cpu", "backend", "pipeline", "model"]);
        assert!(hits.is_empty(), "{} imports a layer above the contracts: {hits:?}", p.display());
    }
}

#[test]
fn model_is_composition_only() {
    for (p, text) in sources("src/model") {
        let c = code(&text);
        for banned in ["enum PipeOp", "fn pipe(", "impl Backend for", "crate::kernels", "crate::gpu", "Stream"] {
            assert!(!c.contains(banned), "{} holds `{banned}`: pipeline operations and backends live in src/backend", p.display());
        }
    }
}

#[test]
fn the_rule_test_catches_an_import() {
    // The checks above would pass vacuously if `uses_of` never matched.
    assert_eq!(uses_of("use crate::gpu::Stream;", &["gpu"]).len(), 1);
    assert_eq!(uses_of("use crate::{contract, kernels::linear};", &["kernels"]).len(), 1);
    assert_eq!(uses_of("/// see [`crate::gpu`]", &["gpu"]).len(), 0);
}

/// (name, first line, lines) of every `fn` in `text`, by brace matching.
fn functions(text: &str) -> Vec<(String, usize, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        let t = l.trim_start();
        let is_fn = ["fn ", "pub fn ", "pub(crate) fn ", "async fn "].iter().any(|p| t.starts_with(p));
        if !is_fn || t.ends_with(';') {
            continue;
        }
        let name = t.split("fn ").nth(1).unwrap_or("").split(['(', '<']).next().unwrap_or("").to_string();
        let (mut depth, mut opened) = (0i32, false);
        for (j, body) in lines.iter().enumerate().skip(i) {
            for ch in code(body).chars() {
                match ch {
                    '{' => {
                        depth += 1;
                        opened = true;
                    }
                    '}' => depth -= 1,
                    _ => {}
                }
            }
            if opened && depth == 0 {
                out.push((name.clone(), i + 1, j - i + 1));
                break;
            }
        }
    }
    out
}

#[test]
fn pipeline_functions_are_short() {
    let mut seen = 0;
    for (p, text) in sources("src/pipeline") {
        for (name, line, len) in functions(&text) {
            seen += 1;
            assert!(len <= 80, "{}:{line}: fn {name} is {len} lines (the rule: at most ~80)", p.display());
        }
    }
    assert!(seen > 20, "found only {seen} functions in src/pipeline: the scanner is broken");
}

#[test]
fn shared_layouts_mirror_their_wgsl_constants() {
    use partialbigrasp::contract::layout::WGSL_MIRROR;
    let src = include_str!("../../shaders/common/layout.wgsl");
    let m = naga::front::wgsl::parse_str(src).unwrap_or_else(|e| panic!("layout.wgsl: {}", e.emit_to_string(src)));
    let mut wgsl = std::collections::BTreeMap::new();
    for (_, c) in m.constants.iter() {
        let v = match m.global_expressions[c.init] {
            naga::Expression::Literal(naga::Literal::U32(v)) => v as usize,
            ref e => panic!("{:?}: not a u32 literal: {e:?}", c.name),
        };
        wgsl.insert(c.name.clone().unwrap_or_default(), v);
    }
    for (name, rust) in WGSL_MIRROR {
        assert_eq!(wgsl.get(*name), Some(rust), "{name}: WGSL {:?} vs Rust {rust}", wgsl.get(*name));
    }
    assert_eq!(wgsl.len(), WGSL_MIRROR.len(), "layout.wgsl has constants the Rust mirror lacks: {wgsl:?}");
}

/// Issue 31: the pose, grasp, crop, contact and pair records are read and
/// written through the layout module's names (`src/contract/layout.rs`,
/// `shaders/common/layout.wgsl`). No shader or CPU twin spells a record's
/// stride or one of its field offsets as a number.
#[test]
fn no_shader_or_twin_spells_a_record_offset_as_a_number() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut seen = 0;
    for (dir, ext, pats) in [
        ("shaders", "wgsl", &["16u * ", "12u * ", "+ 12u]", "+ 13u]", "+ 14u]", "+ 15u]", "+ 9u]", "+ 9u + "][..]),
        ("src/cpu", "rs", &["16 * ", "12 * ", "[12]", "[13]", "[14]", "[15]", "+ 12]", "+ 13]", "[9 + ", "[24 + ", "[26 + ", "[29 + "][..]),
    ] {
        for e in std::fs::read_dir(root.join(dir)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_none_or(|x| x != ext) {
                continue;
            }
            let text = std::fs::read_to_string(&p).unwrap();
            seen += 1;
            for (n, line) in text.lines().enumerate() {
                let code = line.split("//").next().unwrap_or("");
                for pat in pats {
                    assert!(!code.contains(pat), "{}:{}: `{pat}` — name the record field (contract::layout): {line}", p.display(), n + 1);
                }
            }
        }
    }
    assert!(seen > 50, "scanned only {seen} files");
}
