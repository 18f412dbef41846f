//! A backend that computes nothing and counts: floating-point operations and
//! bytes moved (reads + writes of every kernel's buffers) per op, so the
//! benchmark can state the work of each stage exactly for any config.
use std::cell::RefCell;

use super::backend::{Backend, PipeOp};
use crate::error::Result;
use crate::kernels::{
    concat::ConcatParams, conv2d::Conv2dParams, conv_transpose::ConvTransposeParams, critic_pairs::CriticPairsParams,
    grasp_pose::GraspPoseParams, linear::LinearParams, local_residual::LocalResidualParams, max_pool::MaxPoolParams,
    plane_index::PlaneIndexParams, pose_points::PosePointsParams, triplane_query::TriplaneQueryParams, vn_linear::VnLinearParams,
};

/// FLOPs and bytes counted so far.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Work {
    /// Floating-point operations (a multiply-add counts 2).
    pub flops: f64,
    /// Bytes read and written by the kernels (each buffer once per call).
    pub bytes: f64,
}

/// The counting backend; tensors are their lengths.
#[derive(Default)]
pub struct CountBackend {
    /// The value every element of a [`Backend::read`] has (the pipeline reads
    /// back only counters, so this sets e.g. the number of refined grasps).
    pub read_value: f32,
    w: RefCell<Work>,
    marks: RefCell<Vec<Work>>,
}

impl CountBackend {
    /// A counter whose reads return `read_value` in every element.
    pub fn with_reads(read_value: f32) -> Self {
        Self { read_value, w: Default::default(), marks: Default::default() }
    }
    /// Work so far.
    pub fn work(&self) -> Work {
        *self.w.borrow()
    }
    /// The running totals at every [`Backend::sync`] (stage boundaries of the pipeline).
    pub fn marks(&self) -> Vec<Work> {
        self.marks.borrow().clone()
    }
    fn add(&self, flops: f64, floats: f64) -> usize {
        let mut w = self.w.borrow_mut();
        w.flops += flops;
        w.bytes += 4.0 * floats;
        0
    }
}

fn f(x: u32) -> f64 {
    x as f64
}

impl Backend for CountBackend {
    type T = usize;
    type Cells = (PlaneIndexParams, usize);
    fn name(&self) -> String {
        "counter".into()
    }
    fn upload(&self, data: &[f32]) -> Result<usize> {
        Ok(data.len())
    }
    fn read(&self, t: &usize) -> Result<Vec<f32>> {
        Ok(vec![self.read_value; *t])
    }
    fn vn_linear(&self, p: &VnLinearParams, x: &usize, w: &usize, _add: Option<&usize>) -> Result<usize> {
        let out = (p.n * p.cout * 3) as usize;
        self.add(p.flops(), (*x + *w + out) as f64);
        Ok(out)
    }
    fn vn_leaky_relu(&self, count: usize, _x: &usize, _d: &usize) -> Result<usize> {
        self.add(14.0 * count as f64, 9.0 * count as f64);
        Ok(3 * count)
    }
    fn cells(&self, p: &PlaneIndexParams, pts: &usize) -> Result<Self::Cells> {
        let e = f(p.batch * 3 * p.n);
        self.add(12.0 * e, *pts as f64 + 4.0 * e);
        Ok((*p, 0))
    }
    fn scatter_max(&self, c: &Self::Cells, fe: usize, feat: &usize) -> Result<usize> {
        let e = f(c.0.batch * 3 * c.0.n) * fe as f64;
        self.add(2.0 * e, 3.0 * *feat as f64 + 2.0 * e);
        Ok(*feat)
    }
    fn scatter_mean(&self, c: &Self::Cells, fe: usize, feat: &usize) -> Result<usize> {
        let out = (c.0.batch * 3 * c.0.res * c.0.res) as usize * fe;
        self.add(f(c.0.batch * 3 * c.0.n) * fe as f64, (3 * *feat + out) as f64);
        Ok(out)
    }
    fn conv2d(&self, p: &Conv2dParams, x: &usize, w: &usize, b: &usize) -> Result<usize> {
        let out = (p.batch * p.cout * p.h * p.w) as usize;
        self.add(p.flops(), (*x + *w + *b + out) as f64);
        Ok(out)
    }
    fn max_pool(&self, p: &MaxPoolParams, x: &usize) -> Result<usize> {
        let out = (p.planes * (p.h / 2) * (p.w / 2)) as usize;
        self.add(3.0 * out as f64, (*x + out) as f64);
        Ok(out)
    }
    fn conv_transpose(&self, p: &ConvTransposeParams, x: &usize, w: &usize, b: &usize) -> Result<usize> {
        let out = (p.batch * p.cout * 4 * p.h * p.w) as usize;
        self.add(p.flops(), (*x + *w + *b + out) as f64);
        Ok(out)
    }
    fn concat(&self, p: &ConcatParams, a: &usize, b: &usize) -> Result<usize> {
        let out = (p.outer * (p.na + p.nb)) as usize;
        self.add(0.0, (*a + *b + out) as f64);
        Ok(out)
    }
    fn triplane_query(&self, p: &TriplaneQueryParams, _planes: &usize, pts: &usize) -> Result<usize> {
        let out = (p.q * p.batch * p.c) as usize;
        self.add(24.0 * out as f64, (*pts + 13 * out) as f64);
        Ok(out)
    }
    fn linear(&self, p: &LinearParams, x: &usize, w: &usize, b: &usize, add: Option<&usize>) -> Result<usize> {
        let out = (p.rows * p.fout) as usize;
        self.add(p.flops(), (*x + *w + *b + out + add.copied().unwrap_or(0)) as f64);
        Ok(out)
    }
    fn local_residual(&self, p: &LocalResidualParams, _c: &usize, _s: &usize, _g: &usize, local: &usize) -> Result<()> {
        self.add(f(p.crops * 3 * p.res_l * p.res_l) * (f(p.c) * 24.0 + 40.0), (2 * *local) as f64 + 12.0 * *local as f64);
        Ok(())
    }
    fn pose_points(&self, p: &PosePointsParams, poses: &usize, pts: &usize, _scene: &usize) -> Result<usize> {
        let out = (p.m * p.nq * 3) as usize;
        self.add(f(p.m * p.nq) * 21.0, (*poses + *pts + out) as f64);
        Ok(out)
    }
    fn grasp_pose(&self, p: &GraspPoseParams, c: &usize, h: &usize) -> Result<usize> {
        self.add(f(p.m) * 60.0, (*c + *h + 16 * p.m as usize) as f64);
        Ok(16 * p.m as usize)
    }
    fn critic_pairs(&self, p: &CriticPairsParams, pairs: &usize, _u: &usize, _v: &usize) -> Result<usize> {
        let out = (p.pairs * p.hid) as usize;
        self.add(2.0 * out as f64, (*pairs + 3 * out) as f64);
        Ok(out)
    }
    fn alloc(&self, n: usize) -> Result<usize> {
        Ok(n)
    }
    fn sync(&self) {
        let w = self.work();
        self.marks.borrow_mut().push(w);
    }
    fn pipe(&self, op: PipeOp<'_, usize>) -> Result<()> {
        let (fl, fb) = match op {
            PipeOp::Fps { p, records, contacts, .. } => (f(p.n) * f(p.k) * 8.0, (*records + *contacts) as f64 + f(p.n) * f(p.k) * 4.0),
            PipeOp::GatherRows { p, .. } => (0.0, 2.0 * f(p.rows * p.width)),
            PipeOp::PairScore { p, .. } => (f(p.pairs) * 40.0, f(p.pairs) * 40.0),
            PipeOp::TopK { p, .. } => (f(p.n) * f(p.k), f(p.n) * f(p.k)),
            PipeOp::Unique { p, .. } => (0.0, 6.0 * f(p.k)),
            PipeOp::MppiSample { p, .. } => (f(p.grasps * p.samples) * 400.0, f(p.grasps * p.samples) * 100.0),
            PipeOp::Crop { p, crops, cloud, .. } => {
                (crops as f64 * f(p.n) * 30.0, crops as f64 * (*cloud as f64 * 2.0 + f(p.n_local) * 3.0))
            }
            PipeOp::CropMask { p, .. } => (0.0, 2.0 * f(p.crops * p.per)),
            PipeOp::MppiCost { p, .. } => {
                (f(p.crops) * f(p.n_inner * p.n_inner + 10 * (p.n_outer + p.n_inner)), f(p.crops * (p.n_outer + p.n_inner + 10)))
            }
            PipeOp::MppiUpdate { p, .. } => (f(p.grasps * p.samples) * 120.0, f(p.grasps * p.samples) * 10.0 + f(p.grasps) * 84.0),
            PipeOp::FinalPairs { p, .. } => (f(p.k) * 20.0, f(p.k) * 80.0),
        };
        self.add(fl, fb);
        Ok(())
    }
}
