//! The shader registry: every `shaders/<stem>.wgsl`, embedded with `include_str!`,
//! its entry points and the layout of its bind group.
//!
//! A kernel's source is its own file preceded by the `shaders/common/*.wgsl` files
//! it uses (plain concatenation, no templating), so naga validates exactly what runs.

const GEMM: &str = include_str!("../shaders/common/gemm.wgsl");
const TRIPLANE: &str = include_str!("../shaders/common/triplane.wgsl");
const RNG: &str = include_str!("../shaders/common/rng.wgsl");
const SE3: &str = include_str!("../shaders/common/se3.wgsl");
const ARGMAX: &str = include_str!("../shaders/common/argmax.wgsl");
const SCAN: &str = include_str!("../shaders/common/scan.wgsl");
const BILINEAR: &str = include_str!("../shaders/common/bilinear.wgsl");

/// One WGSL shader file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Shader {
    /// `vn_linear.wgsl`
    VnLinear,
    /// `vn_leaky_relu.wgsl`
    VnLeakyRelu,
    /// `linear.wgsl`
    Linear,
    /// `conv2d.wgsl`
    Conv2d,
    /// `conv_transpose.wgsl`
    ConvTranspose,
    /// `max_pool.wgsl`
    MaxPool,
    /// `concat.wgsl`
    Concat,
    /// `plane_index.wgsl`
    PlaneIndex,
    /// `csr.wgsl`
    Csr,
    /// `scatter_max.wgsl`
    ScatterMax,
    /// `scatter_mean.wgsl`
    ScatterMean,
    /// `triplane_query.wgsl`
    TriplaneQuery,
    /// `local_residual.wgsl`
    LocalResidual,
    /// `pose_points.wgsl`
    PosePoints,
    /// `grasp_pose.wgsl`
    GraspPose,
    /// `critic_pairs.wgsl`
    CriticPairs,
    /// `fps.wgsl`
    Fps,
    /// `gather_rows.wgsl`
    GatherRows,
    /// `pair_score.wgsl`
    PairScore,
    /// `topk.wgsl`
    TopK,
    /// `unique.wgsl`
    Unique,
    /// `mppi_sample.wgsl`
    MppiSample,
    /// `crop.wgsl`
    Crop,
    /// `crop_mask.wgsl`
    CropMask,
    /// `mppi_cost.wgsl`
    MppiCost,
    /// `mppi_update.wgsl`
    MppiUpdate,
    /// `final_pairs.wgsl`
    FinalPairs,
}

impl Shader {
    /// Every shader.
    pub const ALL: [Shader; 27] = [
        Shader::VnLinear,
        Shader::VnLeakyRelu,
        Shader::Linear,
        Shader::Conv2d,
        Shader::ConvTranspose,
        Shader::MaxPool,
        Shader::Concat,
        Shader::PlaneIndex,
        Shader::Csr,
        Shader::ScatterMax,
        Shader::ScatterMean,
        Shader::TriplaneQuery,
        Shader::LocalResidual,
        Shader::PosePoints,
        Shader::GraspPose,
        Shader::CriticPairs,
        Shader::Fps,
        Shader::GatherRows,
        Shader::PairScore,
        Shader::TopK,
        Shader::Unique,
        Shader::MppiSample,
        Shader::Crop,
        Shader::CropMask,
        Shader::MppiCost,
        Shader::MppiUpdate,
        Shader::FinalPairs,
    ];

    /// File stem under `shaders/`.
    pub fn stem(self) -> &'static str {
        match self {
            Shader::VnLinear => "vn_linear",
            Shader::VnLeakyRelu => "vn_leaky_relu",
            Shader::Linear => "linear",
            Shader::Conv2d => "conv2d",
            Shader::ConvTranspose => "conv_transpose",
            Shader::MaxPool => "max_pool",
            Shader::Concat => "concat",
            Shader::PlaneIndex => "plane_index",
            Shader::Csr => "csr",
            Shader::ScatterMax => "scatter_max",
            Shader::ScatterMean => "scatter_mean",
            Shader::TriplaneQuery => "triplane_query",
            Shader::LocalResidual => "local_residual",
            Shader::PosePoints => "pose_points",
            Shader::GraspPose => "grasp_pose",
            Shader::CriticPairs => "critic_pairs",
            Shader::Fps => "fps",
            Shader::GatherRows => "gather_rows",
            Shader::PairScore => "pair_score",
            Shader::TopK => "topk",
            Shader::Unique => "unique",
            Shader::MppiSample => "mppi_sample",
            Shader::Crop => "crop",
            Shader::CropMask => "crop_mask",
            Shader::MppiCost => "mppi_cost",
            Shader::MppiUpdate => "mppi_update",
            Shader::FinalPairs => "final_pairs",
        }
    }

    fn own_source(self) -> &'static str {
        match self {
            Shader::VnLinear => include_str!("../shaders/vn_linear.wgsl"),
            Shader::VnLeakyRelu => include_str!("../shaders/vn_leaky_relu.wgsl"),
            Shader::Linear => include_str!("../shaders/linear.wgsl"),
            Shader::Conv2d => include_str!("../shaders/conv2d.wgsl"),
            Shader::ConvTranspose => include_str!("../shaders/conv_transpose.wgsl"),
            Shader::MaxPool => include_str!("../shaders/max_pool.wgsl"),
            Shader::Concat => include_str!("../shaders/concat.wgsl"),
            Shader::PlaneIndex => include_str!("../shaders/plane_index.wgsl"),
            Shader::Csr => include_str!("../shaders/csr.wgsl"),
            Shader::ScatterMax => include_str!("../shaders/scatter_max.wgsl"),
            Shader::ScatterMean => include_str!("../shaders/scatter_mean.wgsl"),
            Shader::TriplaneQuery => include_str!("../shaders/triplane_query.wgsl"),
            Shader::LocalResidual => include_str!("../shaders/local_residual.wgsl"),
            Shader::PosePoints => include_str!("../shaders/pose_points.wgsl"),
            Shader::GraspPose => include_str!("../shaders/grasp_pose.wgsl"),
            Shader::CriticPairs => include_str!("../shaders/critic_pairs.wgsl"),
            Shader::Fps => include_str!("../shaders/fps.wgsl"),
            Shader::GatherRows => include_str!("../shaders/gather_rows.wgsl"),
            Shader::PairScore => include_str!("../shaders/pair_score.wgsl"),
            Shader::TopK => include_str!("../shaders/topk.wgsl"),
            Shader::Unique => include_str!("../shaders/unique.wgsl"),
            Shader::MppiSample => include_str!("../shaders/mppi_sample.wgsl"),
            Shader::Crop => include_str!("../shaders/crop.wgsl"),
            Shader::CropMask => include_str!("../shaders/crop_mask.wgsl"),
            Shader::MppiCost => include_str!("../shaders/mppi_cost.wgsl"),
            Shader::MppiUpdate => include_str!("../shaders/mppi_update.wgsl"),
            Shader::FinalPairs => include_str!("../shaders/final_pairs.wgsl"),
        }
    }

    fn commons(self) -> &'static [&'static str] {
        match self {
            Shader::Linear | Shader::ConvTranspose => &[GEMM],
            Shader::PlaneIndex => &[TRIPLANE],
            Shader::TriplaneQuery | Shader::LocalResidual => &[TRIPLANE, BILINEAR],
            Shader::Fps | Shader::TopK => &[ARGMAX],
            Shader::MppiSample => &[RNG, SE3],
            Shader::Crop => &[RNG, SCAN],
            Shader::Csr => &[SCAN],
            _ => &[],
        }
    }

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

    /// Entry points of this shader.
    pub fn entries(self) -> &'static [&'static str] {
        match self {
            Shader::Csr => &["scan_blocks", "scan_totals", "scan_add", "clear", "fill", "sort"],
            Shader::ScatterMax => &["cell_max", "gather"],
            _ => &["main"],
        }
    }

    /// (read-only, read-write) storage buffers after the uniform at binding 0.
    pub fn layout(self, _entry: &str) -> (u32, u32) {
        match self {
            Shader::VnLinear => (3, 1),
            Shader::VnLeakyRelu => (2, 1),
            Shader::Linear => (4, 1),
            Shader::Conv2d => (3, 1),
            Shader::ConvTranspose => (3, 1),
            Shader::MaxPool => (1, 1),
            Shader::Concat => (2, 1),
            Shader::PlaneIndex => (1, 2),
            Shader::Csr => (1, 4),
            Shader::ScatterMax => (4, 2),
            Shader::ScatterMean => (3, 1),
            Shader::TriplaneQuery => (2, 1),
            Shader::LocalResidual => (3, 1),
            Shader::PosePoints => (3, 1),
            Shader::GraspPose => (2, 1),
            Shader::CriticPairs => (3, 1),
            Shader::Fps => (2, 3),
            Shader::GatherRows => (2, 1),
            Shader::PairScore => (4, 1),
            Shader::TopK => (1, 3),
            Shader::Unique => (2, 4),
            Shader::MppiSample => (4, 3),
            Shader::Crop => (2, 4),
            Shader::CropMask => (1, 1),
            Shader::MppiCost => (2, 1),
            Shader::MppiUpdate => (3, 2),
            Shader::FinalPairs => (6, 2),
        }
    }
}
