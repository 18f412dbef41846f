//! Every shader parses and validates with naga (no GPU needed), and each
//! `Params` struct in WGSL has the size of its Rust mirror.
use partialbigrasp::kernels::*;
use partialbigrasp::shaders::Shader;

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

fn params_size(s: Shader) -> u32 {
    let m = module(s);
    let (_, ty) = m.types.iter().find(|(_, t)| t.name.as_deref() == Some("Params")).expect("Params struct");
    match &ty.inner {
        naga::TypeInner::Struct { span, .. } => *span,
        _ => panic!("Params is not a struct"),
    }
}

#[test]
fn params_structs_match_their_wgsl_mirror() {
    use std::mem::size_of;
    let cases = [
        (Shader::VnLinear, size_of::<vn_linear::VnLinearParams>()),
        (Shader::VnLeakyRelu, size_of::<vn_leaky_relu::VnLeakyReluParams>()),
        (Shader::Linear, size_of::<linear::LinearParams>()),
        (Shader::Conv2d, size_of::<conv2d::Conv2dParams>()),
        (Shader::ConvTranspose, size_of::<conv_transpose::ConvTransposeParams>()),
        (Shader::MaxPool, size_of::<max_pool::MaxPoolParams>()),
        (Shader::Concat, size_of::<concat::ConcatParams>()),
        (Shader::PlaneIndex, size_of::<plane_index::PlaneIndexParams>()),
        (Shader::Csr, size_of::<csr::CsrParams>()),
        (Shader::ScatterMax, size_of::<scatter_max::ScatterParams>()),
        (Shader::ScatterMean, size_of::<scatter_max::ScatterParams>()),
        (Shader::TriplaneQuery, size_of::<triplane_query::TriplaneQueryParams>()),
        (Shader::LocalResidual, size_of::<local_residual::LocalResidualParams>()),
    ];
    for (s, rust) in cases {
        assert_eq!(params_size(s) as usize, rust, "{}: WGSL Params vs Rust size", s.stem());
        assert_eq!(rust % 16, 0, "{}: uniform size must be a multiple of 16", s.stem());
    }
}
