//! Every shader parses and validates with naga (no GPU needed), and each
//! `Params` struct in WGSL matches its Rust `#[repr(C)]` mirror member by member.
use partialbigrasp::kernels::{ParamsMember, ScalarKind, Shader};
use std::collections::HashSet;

fn module(s: Shader) -> naga::Module {
    let src = s.source();
    let m = naga::front::wgsl::parse_str(&src).unwrap_or_else(|e| panic!("{}: {}", s.stem(), e.emit_to_string(&src)));
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::empty())
        .validate(&m)
        .unwrap_or_else(|e| panic!("{}: {}", s.stem(), e.emit_to_string(&src)));
    m
}

#[test]
fn every_shader_validates_with_naga() {
    for s in Shader::ALL {
        let m = module(s);
        for e in s.entries() {
            let ep = m.entry_points.iter().find(|ep| ep.name == *e).unwrap_or_else(|| panic!("{} lacks entry {e}", s.stem()));
            assert_eq!(ep.stage, naga::ShaderStage::Compute);
            assert!(ep.workgroup_size.iter().product::<u32>() >= 64, "{}::{e}: tiny workgroup", s.stem());
        }
        assert_eq!(m.entry_points.len(), s.entries().len(), "{}: registry lists every entry point", s.stem());
        // binding count matches the registry layout
        let (r, w) = s.layout("main");
        let bound = m.global_variables.iter().filter(|(_, g)| g.binding.is_some()).count() as u32;
        assert_eq!(bound, 1 + r + w, "{}: bindings vs registry layout", s.stem());
    }
}

/// Flattened kind and scalar count of a WGSL member type.
fn wgsl_shape(m: &naga::Module, ty: naga::Handle<naga::Type>) -> (ScalarKind, u32) {
    let kind = |sc: naga::Scalar| match (sc.kind, sc.width) {
        (naga::ScalarKind::Uint, 4) => ScalarKind::U32,
        (naga::ScalarKind::Sint, 4) => ScalarKind::I32,
        (naga::ScalarKind::Float, 4) => ScalarKind::F32,
        other => panic!("no Rust mirror for WGSL scalar {other:?}"),
    };
    match &m.types[ty].inner {
        naga::TypeInner::Scalar(sc) => (kind(*sc), 1),
        naga::TypeInner::Vector { size, scalar } => (kind(*scalar), *size as u32),
        naga::TypeInner::Array { base, size: naga::ArraySize::Constant(n), .. } => {
            let (k, c) = wgsl_shape(m, *base);
            (k, c * n.get())
        }
        other => panic!("no Rust mirror for WGSL member type {other:?}"),
    }
}

/// The `Params` struct of `s` (which must be the type of its uniform binding),
/// laid out by naga, against the Rust members listed for it.
fn check_params(covered: &mut HashSet<Shader>, s: Shader, rust_ty: &str, rust_size: usize, rust: &[ParamsMember]) {
    let stem = s.stem();
    assert!(covered.insert(s), "{stem}: checked twice");
    let m = module(s);
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(m.to_ctx()).unwrap_or_else(|e| panic!("{stem}: layout: {e}"));
    let (h, ty) = m.types.iter().find(|(_, t)| t.name.as_deref() == Some("Params")).unwrap_or_else(|| panic!("{stem}: no Params struct"));
    let uniforms: Vec<_> = m.global_variables.iter().filter(|(_, g)| g.space == naga::AddressSpace::Uniform).collect();
    assert_eq!(uniforms.len(), 1, "{stem}: one uniform binding");
    assert_eq!(uniforms[0].1.ty, h, "{stem}: the uniform binding is of type Params");
    let naga::TypeInner::Struct { members, span } = &ty.inner else { panic!("{stem}: Params is not a struct") };

    let ctx = format!("{stem}: WGSL Params vs {rust_ty}");
    assert_eq!(*span, layouter[h].size, "{ctx}: naga span vs layouter size");
    assert_eq!(*span as usize, rust_size, "{ctx}: total size");
    assert_eq!(rust_size % 16, 0, "{ctx}: uniform size must be a multiple of 16");
    let wgsl_names: Vec<_> = members.iter().map(|w| w.name.as_deref().unwrap_or("?")).collect();
    let rust_names: Vec<_> = rust.iter().map(|r| r.wgsl).collect();
    assert_eq!(wgsl_names, rust_names, "{ctx}: member names in order (left WGSL, right its registry line in src/kernels/mod.rs)");
    for (w, r) in members.iter().zip(rust) {
        let name = r.wgsl;
        let here = format!("{ctx}: member `{name}` (Rust `{}`)", r.rust);
        if r.rust != r.wgsl {
            assert!(name.starts_with('_') && r.rust.starts_with('_'), "{here}: only padding may be renamed");
        }
        assert_eq!(w.offset as usize, r.offset, "{here}: byte offset (left WGSL, right Rust)");
        assert_eq!(layouter[w.ty].size as usize, r.size, "{here}: size (left WGSL, right Rust)");
        assert_eq!(wgsl_shape(&m, w.ty), (r.kind, r.count), "{here}: scalar kind and count (left WGSL, right Rust)");
    }
    // The listed Rust members tile the Rust struct, so none of its fields goes unlisted.
    let mut ranges: Vec<_> = rust.iter().map(|r| (r.offset, r.offset + r.size, r.rust)).collect();
    ranges.sort();
    let mut end = 0;
    for (start, stop, name) in ranges {
        assert_eq!(start, end, "{ctx}: Rust bytes {end}..{start} (before `{name}`) are not a listed field, or fields overlap");
        end = stop;
    }
    assert_eq!(end, rust_size, "{ctx}: Rust bytes {end}..{rust_size} are not a listed field");
}

#[test]
fn params_structs_match_their_wgsl_mirror() {
    // every shader's Params, against the members its registry line lists (src/kernels/mod.rs)
    let mut c = HashSet::new();
    for s in Shader::ALL {
        let (size, name) = s.params_type();
        check_params(&mut c, s, name, size, &s.params_members());
    }
    assert_eq!(c.len(), Shader::ALL.len(), "every shader in Shader::ALL is checked");
}
