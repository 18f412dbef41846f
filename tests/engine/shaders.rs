//! Every shader parses and validates with naga (no GPU needed), and each
//! `Params` struct in WGSL matches its Rust `#[repr(C)]` mirror member by member.
use partialbigrasp::kernels::*;
use partialbigrasp::kernels::Shader;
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

/// Scalar kind of a `Params` member, flattened over vectors and arrays.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    U32,
    I32,
    F32,
}

/// A Rust type that can mirror a WGSL uniform member: its scalar kind and how
/// many scalars it holds (`[u32; 3]` is `(U32, 3)`, like `array<u32, 3>` or `vec3<u32>`).
trait Mirror {
    const KIND: Kind;
    const COUNT: u32;
}
impl Mirror for u32 {
    const KIND: Kind = Kind::U32;
    const COUNT: u32 = 1;
}
impl Mirror for i32 {
    const KIND: Kind = Kind::I32;
    const COUNT: u32 = 1;
}
impl Mirror for f32 {
    const KIND: Kind = Kind::F32;
    const COUNT: u32 = 1;
}
impl<E: Mirror, const N: usize> Mirror for [E; N] {
    const KIND: Kind = E::KIND;
    const COUNT: u32 = E::COUNT * N as u32;
}

/// Kind, scalar count and size of the Rust member a (never called) accessor names.
fn rust_shape<T, F: Mirror>(_field: impl Fn(&T) -> &F) -> (Kind, u32, usize) {
    (F::KIND, F::COUNT, std::mem::size_of::<F>())
}

/// One WGSL `Params` member and the Rust field (or array element) that mirrors it.
struct Member {
    wgsl: &'static str,
    rust: &'static str,
    offset: usize,
    size: usize,
    kind: Kind,
    count: u32,
}

/// The Rust side of one member: `name` (same name both sides), `wgsl = rust`
/// (an explicitly mapped rename) or `wgsl = rust[i]` (element `i` of a Rust array).
macro_rules! member {
    ($T:ty, $w:ident) => {{
        let (kind, count, size) = rust_shape(|p: &$T| &p.$w);
        Member { wgsl: stringify!($w), rust: stringify!($w), offset: std::mem::offset_of!($T, $w), size, kind, count }
    }};
    ($T:ty, $w:ident, $r:ident) => {{
        let (kind, count, size) = rust_shape(|p: &$T| &p.$r);
        Member { wgsl: stringify!($w), rust: stringify!($r), offset: std::mem::offset_of!($T, $r), size, kind, count }
    }};
    ($T:ty, $w:ident, $r:ident [$i:literal]) => {{
        let (kind, count, size) = rust_shape(|p: &$T| &p.$r[$i]);
        Member {
            wgsl: stringify!($w),
            rust: concat!(stringify!($r), "[", stringify!($i), "]"),
            offset: std::mem::offset_of!($T, $r) + $i * size,
            size,
            kind,
            count,
        }
    }};
}

/// `check!(covered, Shader::X, module::XParams { a, b, _p0 = _p[0], _p1 = _p0 })`:
/// the Rust fields in WGSL member order, each optionally mapped to a differently
/// named Rust field or array element.
macro_rules! check {
    ($covered:ident, $s:expr, $T:ty { $( $w:ident $( = $r:ident $( [$i:literal] )? )? ),* $(,)? }) => {
        check_params(
            &mut $covered,
            $s,
            stringify!($T),
            std::mem::size_of::<$T>(),
            &[ $( member!($T, $w $( , $r $( [$i] )? )? ) ),* ],
        )
    };
}

/// Flattened kind and scalar count of a WGSL member type.
fn wgsl_shape(m: &naga::Module, ty: naga::Handle<naga::Type>) -> (Kind, u32) {
    let kind = |sc: naga::Scalar| match (sc.kind, sc.width) {
        (naga::ScalarKind::Uint, 4) => Kind::U32,
        (naga::ScalarKind::Sint, 4) => Kind::I32,
        (naga::ScalarKind::Float, 4) => Kind::F32,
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
fn check_params(covered: &mut HashSet<Shader>, s: Shader, rust_ty: &str, rust_size: usize, rust: &[Member]) {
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
    assert_eq!(wgsl_names, rust_names, "{ctx}: member names in order (left WGSL, right the check! list)");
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
    let mut c = HashSet::new();
    check!(c, Shader::VnLinear, vn_linear::VnLinearParams { n, cin, cout, add });
    check!(c, Shader::VnLeakyRelu, vn_leaky_relu::VnLeakyReluParams { count, _p0 = _p[0], _p1 = _p[1], _p2 = _p[2] });
    check!(c, Shader::Linear, linear::LinearParams { rows, fin, fout, flags });
    check!(c, Shader::Conv2d, conv2d::Conv2dParams { batch, cin, cout, h, w, ksize, relu, _pad });
    check!(c, Shader::ConvTranspose, conv_transpose::ConvTransposeParams { batch, cin, cout, h, w, _p0 = _p[0], _p1 = _p[1], _p2 = _p[2] });
    check!(c, Shader::MaxPool, max_pool::MaxPoolParams { planes, h, w, _pad });
    check!(c, Shader::Concat, concat::ConcatParams { outer, na, nb, _pad });
    check!(c, Shader::PlaneIndex, plane_index::PlaneIndexParams { n, batch, res, _pad });
    check!(c, Shader::Csr, csr::CsrParams { total, n, entries, nblocks });
    check!(c, Shader::ScatterMax, scatter_max::ScatterParams { n, batch, res, f });
    check!(c, Shader::ScatterMean, scatter_max::ScatterParams { n, batch, res, f });
    check!(c, Shader::TriplaneQuery, triplane_query::TriplaneQueryParams { q, batch, res, c });
    check!(c, Shader::LocalResidual, local_residual::LocalResidualParams { crops, res_l, c, res_g });
    check!(c, Shader::PosePoints, pose_points::PosePointsParams { m, nq, mode, stride });
    check!(c, Shader::GraspPose, grasp_pose::GraspPoseParams { m, depth, _p0 = _p[0], _p1 = _p[1] });
    check!(c, Shader::CriticPairs, critic_pairs::CriticPairsParams { pairs, hid, _p0 = _p[0], _p1 = _p[1] });
    check!(c, Shader::Fps, fps::FpsParams { n, k, thr, _pad });
    check!(c, Shader::GatherRows, gather_rows::GatherRowsParams { rows, width, _p0, _p1 });
    check!(c, Shader::PairScore, pair_score::PairScoreParams { pairs, depth, min_dist, _pad });
    check!(c, Shader::TopK, topk::TopKParams { n, k, slot, start });
    check!(c, Shader::Unique, unique::UniqueParams { k, kc, _p0, _p1 });
    check!(c, Shader::MppiSample, mppi_sample::MppiSampleParams { grasps, samples, iter, seed, mode, d_crop, crop_size, standoff });
    check!(c, Shader::Crop, crop::CropParams { n, n_local, first, seed });
    check!(c, Shader::CropMask, crop_mask::CropMaskParams { crops, per, _p0, _p1 });
    check!(
        c,
        Shader::MppiCost,
        mppi_cost::MppiCostParams { crops, first, n_outer, n_inner, k_top, w_free, w_contact, w_reg, k_outer, w_collide, _p0, _p1 }
    );
    check!(c, Shader::MppiUpdate, mppi_update::MppiUpdateParams { grasps, samples, lambda, decay, floor, stride, _p1, _p2 });
    // WGSL numbers this struct's padding from 1, Rust from 0.
    check!(c, Shader::FinalPairs, final_pairs::FinalPairsParams { k, validate, max_outer, min_inner, max_width, grasps, max_hits, _p1 = _p0 });
    check!(c, Shader::CloudHits, cloud_hits::CloudHitsParams { m, n, nb, stride, w, _p0, _p1, _p2 });
    check!(c, Shader::FramePoints, frame_points::FramePointsParams { grasps, samples, nq, _pad });
    check!(c, Shader::PairPhysics, pair_physics::PairPhysicsParams { pairs, ncom, iters, mode, mu, fmax, weight, tau, soft, _p0 = _pad[0], _p1 = _pad[1], _p2 = _pad[2] });
    check!(c, Shader::GraspContacts, grasp_contacts::GraspContactsParams { k, samples, fallback, _p1 = _pad, depth, half, thr, _p3 = _pad2 });
    check!(c, Shader::PairRank, pair_rank::PairRankParams { pairs, hidden, depth, max_width });
    check!(c, Shader::OccupancyCom, occupancy_com::OccupancyComParams { q, n, ncom, mode, offset, weight, thr, _p2 = _pad2 });

    // Every shader with a uniform Params struct has a check above.
    for s in Shader::ALL {
        let m = module(s);
        let has_params = m.types.iter().any(|(_, t)| t.name.as_deref() == Some("Params"))
            || m.global_variables.iter().any(|(_, g)| g.space == naga::AddressSpace::Uniform);
        assert!(!has_params || c.contains(&s), "{}: its Params struct has no check! above", s.stem());
    }
    assert_eq!(c.len(), Shader::ALL.len(), "every shader in Shader::ALL is checked");
}
