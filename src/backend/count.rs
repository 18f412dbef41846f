//! A backend that computes nothing and counts: floating-point operations and
//! bytes moved per op, from each kernel's contract ([`crate::contract`]), so
//! the benchmark can state the work of each stage exactly for any config. It
//! also records the largest tensor it was asked for, which sizes the
//! refinement's crop chunks to the adapter's limits.
use std::cell::{Cell, RefCell};

use super::{Backend, PipeOp};
use crate::contract::{
    concat::ConcatParams, conv2d::Conv2dParams, conv_transpose::ConvTransposeParams, critic_pairs::CriticPairsParams,
    grasp_pose::GraspPoseParams, linear::LinearParams, local_residual::LocalResidualParams, max_pool::MaxPoolParams,
    plane_index::PlaneIndexParams, pose_points::PosePointsParams, scatter_max::ScatterParams, triplane_query::TriplaneQueryParams,
    vn_leaky_relu::VnLeakyReluParams, vn_linear::VnLinearParams, Contract, Work,
};
use crate::error::Result;

/// The counting backend; tensors are their lengths.
#[derive(Default)]
pub struct CountBackend {
    /// The value every element of a [`Backend::read`] has (the pipeline reads
    /// back only counters, so this sets e.g. the number of refined grasps).
    pub read_value: f32,
    w: RefCell<Work>,
    marks: RefCell<Vec<Work>>,
    largest: Cell<usize>,
}

impl CountBackend {
    /// A counter whose reads return `read_value` in every element.
    pub fn with_reads(read_value: f32) -> Self {
        Self { read_value, ..Default::default() }
    }
    /// Work so far.
    pub fn work(&self) -> Work {
        *self.w.borrow()
    }
    /// The running totals at every [`Backend::sync`] or [`Backend::flush`] (stage boundaries of the pipeline).
    pub fn marks(&self) -> Vec<Work> {
        self.marks.borrow().clone()
    }
    /// The largest tensor (elements) any op produced or was given so far.
    pub fn largest_tensor(&self) -> usize {
        self.largest.get()
    }
    /// Forget the largest tensor so far (e.g. after the weights were uploaded).
    pub fn reset_largest(&self) {
        self.largest.set(0);
    }
    fn add(&self, w: Work) {
        let mut t = self.w.borrow_mut();
        *t = *t + w;
    }
    fn out(&self, n: usize) -> Result<usize> {
        self.largest.set(self.largest.get().max(n));
        Ok(n)
    }
}

impl Backend for CountBackend {
    type T = usize;
    type Cells = (PlaneIndexParams, usize);
    fn name(&self) -> String {
        "counter".into()
    }
    fn upload(&self, data: &[f32]) -> Result<usize> {
        self.out(data.len())
    }
    fn read(&self, t: &usize) -> Result<Vec<f32>> {
        Ok(vec![self.read_value; *t])
    }
    fn vn_linear(&self, p: &VnLinearParams, _x: &usize, _w: &usize, add: Option<&usize>) -> Result<usize> {
        self.add(VnLinearParams { add: add.is_some() as u32, ..*p }.work());
        self.out(p.out_len())
    }
    fn vn_leaky_relu(&self, count: usize, _x: &usize, _d: &usize) -> Result<usize> {
        self.add(VnLeakyReluParams { count: count as u32, _p: [0; 3] }.work());
        self.out(3 * count)
    }
    fn cells(&self, p: &PlaneIndexParams, _pts: &usize) -> Result<Self::Cells> {
        self.add(p.work());
        Ok((*p, 0))
    }
    fn scatter_max(&self, c: &Self::Cells, f: usize, _feat: &usize) -> Result<usize> {
        let p = ScatterParams::on(&c.0, f);
        self.add(p.max_work());
        self.out(p.pooled_len())
    }
    fn scatter_mean(&self, c: &Self::Cells, f: usize, _feat: &usize) -> Result<usize> {
        let p = ScatterParams::on(&c.0, f);
        self.add(p.mean_work());
        self.out(p.planes_len())
    }
    fn conv2d(&self, p: &Conv2dParams, _x: &usize, _w: &usize, _b: &usize) -> Result<usize> {
        self.add(p.work());
        self.out(p.out_len())
    }
    fn max_pool(&self, p: &MaxPoolParams, _x: &usize) -> Result<usize> {
        self.add(p.work());
        self.out(p.out_len())
    }
    fn conv_transpose(&self, p: &ConvTransposeParams, _x: &usize, _w: &usize, _b: &usize) -> Result<usize> {
        self.add(p.work());
        self.out(p.out_len())
    }
    fn concat(&self, p: &ConcatParams, _a: &usize, _b: &usize) -> Result<usize> {
        self.add(p.work());
        self.out(p.out_len())
    }
    fn triplane_query(&self, p: &TriplaneQueryParams, _planes: &usize, _pts: &usize) -> Result<usize> {
        self.add(p.work());
        self.out(p.out_len())
    }
    fn linear(&self, p: &LinearParams, _x: &usize, _w: &usize, _b: &usize, add: Option<&usize>) -> Result<usize> {
        let flags = if add.is_some() { p.flags | crate::contract::linear::ADD } else { p.flags & !crate::contract::linear::ADD };
        self.add(LinearParams { flags, ..*p }.work());
        self.out(p.out_len())
    }
    fn local_residual(&self, p: &LocalResidualParams, _c: &usize, _s: &usize, _g: &usize, _local: &usize) -> Result<()> {
        self.add(p.work());
        Ok(())
    }
    fn pose_points(&self, p: &PosePointsParams, _poses: &usize, _pts: &usize, _scene: &usize) -> Result<usize> {
        self.add(p.work());
        self.out(p.out_len())
    }
    fn grasp_pose(&self, p: &GraspPoseParams, _c: &usize, _h: &usize) -> Result<usize> {
        self.add(p.work());
        self.out(p.out_len())
    }
    fn critic_pairs(&self, p: &CriticPairsParams, _pairs: &usize, _u: &usize, _v: &usize) -> Result<usize> {
        self.add(p.work());
        self.out(p.out_len())
    }
    fn alloc(&self, n: usize) -> Result<usize> {
        self.out(n)
    }
    fn sync(&self) {
        let w = self.work();
        self.marks.borrow_mut().push(w);
    }
    fn flush(&self) {
        self.sync();
    }
    fn pipe(&self, op: PipeOp<'_, usize>) -> Result<()> {
        self.add(op.work());
        Ok(())
    }
}
