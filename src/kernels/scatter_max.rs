//! Scatter-max local pooling with gather-back (`shaders/scatter_max.wgsl`).
use super::plane_index::PlaneIndexParams;
use super::{f, groups_1d, Bindings, Kernel, Launch, Shader, Work};

/// `feat [batch][n][f]` → `pooled [batch][n][f]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ScatterParams {
    /// Points per batch element.
    pub n: u32,
    /// Batch elements.
    pub batch: u32,
    /// Plane resolution.
    pub res: u32,
    /// Scalar features per point.
    pub f: u32,
}

/// Scatter-max pooling: per-cell max (`cell_max`, into `scratch`), then
/// gathered back to the points and summed over the planes (`gather`).
#[derive(Clone, Copy, Debug)]
pub struct ScatterMax(pub ScatterParams);

impl Kernel for ScatterMax {
    type Params = ScatterParams;
    const SHADER: Shader = Shader::ScatterMax;
    /// `scratch [cells·f]` is the device's per-cell maximum; the twin keeps its own.
    const BINDINGS: Bindings = Bindings { read: &["feat", "idx", "offsets", "list"], write: &["scratch", "pooled"] };
    fn params(&self) -> ScatterParams {
        self.0
    }
    fn groups(&self) -> [u32; 3] {
        self.0.groups().1
    }
    fn launches(&self) -> Vec<Launch<ScatterParams>> {
        let (cell_max, gather, _) = self.0.groups();
        vec![Launch { entry: "cell_max", params: self.0, groups: cell_max }, Launch { entry: "gather", params: self.0, groups: gather }]
    }
    fn work(&self) -> Work {
        self.0.max_work()
    }
    fn twin(&self, r: &[&[f32]], w: &mut [&mut [f32]]) {
        let (&[feat, idx, _offsets, _list], [_scratch, pooled]) = (r, w) else { return };
        forward(&self.0, feat, super::as_u32(idx), pooled);
    }
}

impl ScatterParams {
    /// `f` features per point scattered on the planes of a point set indexed with `p`.
    pub fn on(p: &PlaneIndexParams, f: usize) -> Self {
        Self { n: p.n, batch: p.batch, res: p.res, f: f as u32 }
    }
    /// Plane cells `batch·3·R²`.
    pub fn cells(&self) -> usize {
        (self.batch * 3 * self.res * self.res) as usize
    }
    /// Elements of scatter-max's `pooled` (`[batch][n][f]`).
    pub fn pooled_len(&self) -> usize {
        (self.batch * self.n * self.f) as usize
    }
    /// Elements of scatter-mean's `planes` (`[batch][3][f][R][R]`).
    pub fn planes_len(&self) -> usize {
        self.cells() * self.f as usize
    }
    /// Workgroups of `cell_max`, `gather` and scatter-mean's `main`.
    pub fn groups(&self) -> ([u32; 3], [u32; 3], [u32; 3]) {
        (groups_1d(self.cells() * self.f as usize, 256), groups_1d(self.pooled_len(), 256), groups_1d(self.planes_len(), 256))
    }
    /// Work of scatter-max pooling (cell max and gather-back).
    pub fn max_work(&self) -> Work {
        let e = f(self.batch * 3 * self.n * self.f);
        Work::new(2.0 * e, 3.0 * self.pooled_len() as f64 + 2.0 * e)
    }
    /// Work of scatter-mean splatting.
    pub fn mean_work(&self) -> Work {
        Work::new(f(self.batch * 3 * self.n * self.f), (3 * self.pooled_len() + self.planes_len()) as f64)
    }
}

// ---- CPU twin ----

/// Per plane cell max of each feature over its points, gathered back to the
/// points and summed over the three planes. `idx` from [`super::plane_index`].
pub fn forward(p: &ScatterParams, feat: &[f32], idx: &[u32], pooled: &mut [f32]) {
    let (n, f) = (p.n as usize, p.f as usize);
    let total = p.batch as usize * 3 * (p.res * p.res) as usize;
    let mut cells = vec![f32::NEG_INFINITY; total * f];
    for b in 0..p.batch as usize {
        for pl in 0..3 {
            for i in 0..n {
                let g = idx[(b * 3 + pl) * n + i] as usize;
                for c in 0..f {
                    let v = feat[(b * n + i) * f + c];
                    let m = &mut cells[g * f + c];
                    *m = m.max(v);
                }
            }
        }
    }
    for b in 0..p.batch as usize {
        for i in 0..n {
            for c in 0..f {
                let mut s = 0.0;
                for pl in 0..3 {
                    s += cells[idx[(b * 3 + pl) * n + i] as usize * f + c];
                }
                pooled[(b * n + i) * f + c] = s;
            }
        }
    }
}
