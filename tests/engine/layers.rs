//! The layer rules of the crate, checked on its sources (no GPU needed):
//! the kernels (contract and CPU twin) share nothing with the device path; the
//! model is composition only; no module circles in the engine or the tools;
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
fn kernels_import_no_device_code() {
    let files = sources("src/kernels");
    assert!(files.len() >= 33, "expected every kernel's module, found {} files", files.len());
    for (p, text) in &files {
        let hits = uses_of(text, &["gpu", "backend", "pipeline", "model", "io"]);
        assert!(hits.is_empty(), "{} reaches the device side (a CPU twin uses no GPU type): {hits:?}", p.display());
    }
}

#[test]
fn model_is_composition_only() {
    for (p, text) in sources("src/model") {
        let c = code(&text);
        for banned in ["impl Backend for", "crate::gpu", "Stream", "::forward(", ".twin("] {
            assert!(!c.contains(banned), "{} holds `{banned}`: the model composes Backend ops; kernels run in src/backend", p.display());
        }
    }
}

/// The top-level modules of the crate whose sources are under `dir`, and the
/// ones each names (`crate::m`, `crate::{m, …}`, `super::m` reaching the root).
fn module_graph(dir: &str) -> std::collections::BTreeMap<String, std::collections::BTreeSet<String>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
    let mut tops = std::collections::BTreeSet::new();
    for e in std::fs::read_dir(&root).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_stem().unwrap().to_string_lossy().to_string();
        if p.is_dir() || (p.extension().is_some_and(|x| x == "rs") && name != "main" && name != "lib") {
            tops.insert(name);
        }
    }
    let mut graph = std::collections::BTreeMap::<String, std::collections::BTreeSet<String>>::new();
    for (p, text) in sources(dir) {
        let rel: Vec<String> = p.strip_prefix(&root).unwrap().iter().map(|s| s.to_string_lossy().to_string()).collect();
        let node = rel[0].trim_end_matches(".rs").to_string();
        if !tops.contains(&node) {
            continue; // main.rs / lib.rs: the root
        }
        let depth = rel.len() - 1 - usize::from(rel.last().is_some_and(|f| f == "mod.rs"));
        let c = code(&text);
        for prefix in ["crate::".to_string(), "super::".repeat(depth + 1)] {
            let mut rest = c.as_str();
            while let Some(i) = rest.find(&prefix) {
                let before = rest[..i].chars().last();
                rest = &rest[i + prefix.len()..];
                if before.is_some_and(|ch| ch.is_alphanumeric() || ch == '_' || ch == ':') {
                    continue;
                }
                let names: Vec<String> = if let Some(group) = rest.strip_prefix('{') {
                    let (mut depth, mut end) = (1, 0);
                    for (k, ch) in group.char_indices() {
                        depth += match ch {
                            '{' => 1,
                            '}' => -1,
                            _ => 0,
                        };
                        if depth == 0 {
                            end = k;
                            break;
                        }
                    }
                    let (mut items, mut d, mut cur) = (Vec::new(), 0, String::new());
                    for ch in group[..end].chars() {
                        d += (ch == '{') as i32 - (ch == '}') as i32;
                        if ch == ',' && d == 0 {
                            items.push(std::mem::take(&mut cur));
                        } else {
                            cur.push(ch);
                        }
                    }
                    items.push(cur);
                    items
                        .iter()
                        .map(|s| s.trim().split(|ch: char| !ch.is_alphanumeric() && ch != '_').next().unwrap_or("").to_string())
                        .collect()
                } else {
                    vec![rest.split(|ch: char| !ch.is_alphanumeric() && ch != '_').next().unwrap_or("").to_string()]
                };
                for n in names {
                    if tops.contains(&n) && n != node {
                        graph.entry(node.clone()).or_default().insert(n);
                    }
                }
            }
        }
    }
    graph
}

/// A cycle in `graph`, if there is one.
fn find_cycle(graph: &std::collections::BTreeMap<String, std::collections::BTreeSet<String>>) -> Option<Vec<String>> {
    fn dfs(
        u: &str,
        g: &std::collections::BTreeMap<String, std::collections::BTreeSet<String>>,
        state: &mut std::collections::HashMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(u.to_string(), 1);
        stack.push(u.to_string());
        for v in g.get(u).into_iter().flatten() {
            match state.get(v.as_str()) {
                Some(1) => {
                    let i = stack.iter().position(|s| s == v).unwrap();
                    let mut c = stack[i..].to_vec();
                    c.push(v.clone());
                    return Some(c);
                }
                Some(_) => {}
                None => {
                    if let Some(c) = dfs(v, g, state, stack) {
                        return Some(c);
                    }
                }
            }
        }
        stack.pop();
        state.insert(u.to_string(), 2);
        None
    }
    let mut state = std::collections::HashMap::new();
    for u in graph.keys() {
        if !state.contains_key(u.as_str()) {
            if let Some(c) = dfs(u, graph, &mut state, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

/// Issue 31: no two top-level modules of a crate import each other, directly
/// or around a loop, in the engine and in every tool.
#[test]
fn no_module_import_circles_in_src_or_tools() {
    for dir in ["src", "tools/train/src", "tools/eval/src", "tools/data/src", "python/src"] {
        let g = module_graph(dir);
        if let Some(c) = find_cycle(&g) {
            panic!("{dir}: modules import each other in a circle: {}", c.join(" → "));
        }
    }
    // the graph is real: the pipeline names the backend and the kernels, the backend the kernels
    let g = module_graph("src");
    assert!(g["pipeline"].contains("backend") && g["backend"].contains("kernels"), "{g:?}");
    let mut circle = std::collections::BTreeMap::new();
    circle.insert("a".to_string(), ["b".to_string()].into());
    circle.insert("b".to_string(), ["a".to_string()].into());
    assert!(find_cycle(&circle).is_some(), "the cycle check finds a two-module circle");
}

#[test]
fn the_rule_test_catches_an_import() {
    // The checks above would pass vacuously if `uses_of` never matched.
    assert_eq!(uses_of("use crate::gpu::Stream;", &["gpu"]).len(), 1);
    assert_eq!(uses_of("use crate::{error, kernels::linear};", &["kernels"]).len(), 1);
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
    use partialbigrasp::kernels::layout::WGSL_MIRROR;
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
/// written through the layout module's names (`src/kernels/layout.rs`,
/// `shaders/common/layout.wgsl`). No shader or CPU twin spells a record's
/// stride or one of its field offsets as a number.
#[test]
fn no_shader_or_twin_spells_a_record_offset_as_a_number() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut seen = 0;
    for (dir, ext, pats) in [
        ("shaders", "wgsl", &["16u * ", "12u * ", "+ 12u]", "+ 13u]", "+ 14u]", "+ 15u]", "+ 9u]", "+ 9u + "][..]),
        (
            "src/kernels",
            "rs",
            &["16 * ", "12 * ", "[12]", "[13]", "[14]", "[15]", "+ 12]", "+ 13]", "[9 + ", "[24 + ", "[26 + ", "[29 + "][..],
        ),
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
                    assert!(!code.contains(pat), "{}:{}: `{pat}` — name the record field (kernels::layout): {line}", p.display(), n + 1);
                }
            }
        }
    }
    assert!(seen > 50, "scanned only {seen} files");
}
