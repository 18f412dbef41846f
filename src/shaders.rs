//! The shader registry: every `shaders/<stem>.wgsl`, embedded with `include_str!`,
//! with the `shaders/common/*.wgsl` files it uses, its entry points and the
//! buffers of its bind group (from its contract in [`crate::contract`]).
//!
//! A kernel's source is its own file preceded by the commons it uses (plain
//! concatenation, no templating), so naga validates exactly what runs. Adding a
//! shader is one line of the table below.

use crate::contract::{self as c, Bindings, Contract};

const GEMM: &str = include_str!("../shaders/common/gemm.wgsl");
const TRIPLANE: &str = include_str!("../shaders/common/triplane.wgsl");
const RNG: &str = include_str!("../shaders/common/rng.wgsl");
const SE3: &str = include_str!("../shaders/common/se3.wgsl");
const ARGMAX: &str = include_str!("../shaders/common/argmax.wgsl");
const SCAN: &str = include_str!("../shaders/common/scan.wgsl");
const BILINEAR: &str = include_str!("../shaders/common/bilinear.wgsl");
const LAYOUT: &str = include_str!("../shaders/common/layout.wgsl");

macro_rules! registry {
    ($($v:ident => $stem:literal, [$($common:ident),*], [$($entry:literal),+], $bind:expr;)+) => {
        /// One WGSL shader file.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Shader {
            $(#[doc = concat!("`shaders/", $stem, ".wgsl`")] $v,)+
        }

        impl Shader {
            /// Every shader.
            pub const ALL: [Shader; [$($stem),+].len()] = [$(Shader::$v),+];

            /// File stem under `shaders/`.
            pub fn stem(self) -> &'static str {
                match self { $(Shader::$v => $stem,)+ }
            }

            fn own_source(self) -> &'static str {
                match self { $(Shader::$v => include_str!(concat!("../shaders/", $stem, ".wgsl")),)+ }
            }

            fn commons(self) -> &'static [&'static str] {
                match self { $(Shader::$v => &[$($common),*],)+ }
            }

            /// Entry points of this shader.
            pub fn entries(self) -> &'static [&'static str] {
                match self { $(Shader::$v => &[$($entry),+],)+ }
            }

            /// The storage buffers after the uniform at binding 0 (every entry
            /// point of a shader shares one layout).
            pub fn bindings(self) -> Bindings {
                match self { $(Shader::$v => $bind,)+ }
            }
        }
    };
}

registry! {
    VnLinear => "vn_linear", [], ["main"], c::vn_linear::VnLinearParams::BINDINGS;
    VnLeakyRelu => "vn_leaky_relu", [], ["main"], c::vn_leaky_relu::VnLeakyReluParams::BINDINGS;
    Linear => "linear", [GEMM], ["main"], c::linear::LinearParams::BINDINGS;
    Conv2d => "conv2d", [], ["main"], c::conv2d::Conv2dParams::BINDINGS;
    ConvTranspose => "conv_transpose", [GEMM], ["main"], c::conv_transpose::ConvTransposeParams::BINDINGS;
    MaxPool => "max_pool", [], ["main"], c::max_pool::MaxPoolParams::BINDINGS;
    Concat => "concat", [], ["main"], c::concat::ConcatParams::BINDINGS;
    PlaneIndex => "plane_index", [TRIPLANE], ["main"], c::plane_index::PlaneIndexParams::BINDINGS;
    Csr => "csr", [SCAN], ["scan_blocks", "scan_totals", "scan_add", "clear", "fill", "sort"], c::csr::BINDINGS;
    ScatterMax => "scatter_max", [], ["cell_max", "gather"], c::scatter_max::BINDINGS;
    ScatterMean => "scatter_mean", [], ["main"], c::scatter_max::MEAN_BINDINGS;
    TriplaneQuery => "triplane_query", [TRIPLANE, BILINEAR], ["main"], c::triplane_query::TriplaneQueryParams::BINDINGS;
    LocalResidual => "local_residual", [LAYOUT, TRIPLANE, BILINEAR], ["main"], c::local_residual::LocalResidualParams::BINDINGS;
    PosePoints => "pose_points", [LAYOUT], ["main"], c::pose_points::PosePointsParams::BINDINGS;
    GraspPose => "grasp_pose", [LAYOUT], ["main"], c::grasp_pose::GraspPoseParams::BINDINGS;
    CriticPairs => "critic_pairs", [], ["main"], c::critic_pairs::CriticPairsParams::BINDINGS;
    Fps => "fps", [LAYOUT, ARGMAX], ["main"], c::fps::FpsParams::BINDINGS;
    GatherRows => "gather_rows", [], ["main"], c::gather_rows::GatherRowsParams::BINDINGS;
    PairScore => "pair_score", [LAYOUT], ["main"], c::pair_score::PairScoreParams::BINDINGS;
    TopK => "topk", [LAYOUT, ARGMAX], ["main"], c::topk::TopKParams::BINDINGS;
    Unique => "unique", [LAYOUT], ["main"], c::unique::UniqueParams::BINDINGS;
    MppiSample => "mppi_sample", [LAYOUT, RNG, SE3], ["main"], c::mppi_sample::MppiSampleParams::BINDINGS;
    Crop => "crop", [LAYOUT, RNG, SCAN], ["main"], c::crop::BINDINGS;
    CropMask => "crop_mask", [], ["main"], c::crop_mask::CropMaskParams::BINDINGS;
    MppiCost => "mppi_cost", [], ["main"], c::mppi_cost::MppiCostParams::BINDINGS;
    MppiUpdate => "mppi_update", [LAYOUT], ["main"], c::mppi_update::MppiUpdateParams::BINDINGS;
    FinalPairs => "final_pairs", [LAYOUT], ["main"], c::final_pairs::FinalPairsParams::BINDINGS;
    FramePoints => "frame_points", [LAYOUT], ["main"], c::frame_points::FramePointsParams::BINDINGS;
    PairPhysics => "pair_physics", [LAYOUT], ["main"], c::pair_physics::PairPhysicsParams::BINDINGS;
    GraspContacts => "grasp_contacts", [LAYOUT], ["main"], c::grasp_contacts::GraspContactsParams::BINDINGS;
    OccupancyCom => "occupancy_com", [LAYOUT], ["main"], c::occupancy_com::OccupancyComParams::BINDINGS;
    CloudHits => "cloud_hits", [LAYOUT], ["main"], c::cloud_hits::CloudHitsParams::BINDINGS;
    PairRank => "pair_rank", [LAYOUT], ["main"], c::pair_rank::PairRankParams::BINDINGS;
}

impl Shader {
    /// The full WGSL source handed to the device (commons first, then the file).
    pub fn source(self) -> String {
        let mut s = String::new();
        for c in self.commons() {
            s.push_str(c);
            s.push('\n');
        }
        s.push_str(self.own_source());
        s
    }

    /// (read-only, read-write) storage buffers after the uniform at binding 0
    /// (the same for every entry point of a shader).
    pub fn layout(self, _entry: &str) -> (u32, u32) {
        self.bindings().counts()
    }
}
