//! `import partialbigrasp`: the engine from Python (pyo3 + rust-numpy).
//!
//! One [`Engine`] holds the weights on its device across calls; `grasp` takes
//! an `(N, 3)` float32/float64 array (C- or Fortran-ordered) and returns a
//! [`GraspResult`] of numpy arrays. The engine runs with the GIL released, so
//! other Python threads (a ROS executor) keep running. Errors: bad arrays and
//! unusable clouds raise `ValueError` (`TypeError` for a non-array), model and
//! device failures [`EngineError`], each with the engine's message.
use std::path::PathBuf;
use std::sync::Mutex;

use numpy::ndarray::{Array, ArrayViewD};
use numpy::{IntoPyArray, PyArrayDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use engine::io::rgbd::{cloud_from_depth, Camera};
use engine::model::config::{ComEstimateSource, Fallback, InferenceConfig, LocalField, Pairing, Refine};
use engine::model::Weights;
use engine::{Config, DeviceChoice};

create_exception!(
    partialbigrasp,
    EngineError,
    PyRuntimeError,
    "The engine could not load its model or run on its device; the message says why."
);

/// The shipped model and demo scene, embedded so they work from any install.
const DEFAULT_CONFIG: &str = include_str!("../../weights/default/config.json");
const DEFAULT_WEIGHTS: &[u8] = include_bytes!("../../weights/default/model.safetensors");
const DEFAULT_RANKER: &[u8] = include_bytes!("../../weights/default/ranker.safetensors");
const DEMO_DEPTH: &[u8] = include_bytes!("../../weights/demo/depth.png");
const DEMO_MASK: &[u8] = include_bytes!("../../weights/demo/mask.png");
const DEMO_CAMERA: &str = include_str!("../../weights/demo/camera.json");

fn engine_err(e: engine::Error) -> PyErr {
    match e {
        engine::Error::Input(m) => PyValueError::new_err(format!("invalid input: {m}")),
        e => EngineError::new_err(e.to_string()),
    }
}

fn device_choice(device: &str) -> PyResult<DeviceChoice> {
    match device {
        "auto" => Ok(DeviceChoice::Auto),
        "gpu" => Ok(DeviceChoice::Gpu),
        "cpu" => Ok(DeviceChoice::Cpu),
        d => Err(PyValueError::new_err(format!("device must be 'auto', 'gpu' or 'cpu', got {d:?}"))),
    }
}

/// The shipped default model (`weights/default`) from the embedded files.
fn default_engine(device: DeviceChoice) -> engine::Result<engine::Engine> {
    let cfg: Config = serde_json::from_str(DEFAULT_CONFIG)
        .map_err(|e| engine::ModelError::Config { path: "<embedded weights/default/config.json>".into(), reason: e.to_string() })?;
    let mut w = Weights::from_bytes(&cfg, DEFAULT_WEIGHTS, "<embedded weights/default/model.safetensors>")?;
    w.ranker_from_bytes(DEFAULT_RANKER, "<embedded weights/default/ranker.safetensors>")?;
    engine::Engine::from_parts(cfg, &w, device)
}

/// A `(N, 3)` float32/float64 numpy array (any memory order) as points.
fn points_of(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<[f32; 3]>> {
    let Ok(arr) = obj.cast::<PyUntypedArray>() else {
        let t = obj.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into());
        return Err(PyTypeError::new_err(format!("{what} must be a numpy array of shape (N, 3), float32 or float64; got a {t}")));
    };
    let shape = arr.shape().to_vec();
    if shape.len() != 2 || shape[1] != 3 {
        return Err(PyValueError::new_err(format!("{what} must have shape (N, 3); got shape {:?}", shape)));
    }
    fn rows<T: Copy + Into<f64>>(a: ArrayViewD<'_, T>) -> Vec<[f32; 3]> {
        (0..a.shape()[0]).map(|i| [0, 1, 2].map(|k| a[[i, k]].into() as f32)).collect()
    }
    if let Ok(a) = obj.cast::<PyArrayDyn<f32>>() {
        Ok(rows(a.readonly().as_array()))
    } else if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
        Ok(rows(a.readonly().as_array()))
    } else {
        Err(PyValueError::new_err(format!("{what} must be float32 or float64; got dtype {}", arr.dtype())))
    }
}

/// A 2-D numpy array of any real dtype (or bool) as f32 values, row-major, with its shape.
fn image_of(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<(Vec<f32>, usize, usize)> {
    let Ok(arr) = obj.cast::<PyUntypedArray>() else {
        return Err(PyTypeError::new_err(format!("{what} must be a 2-D numpy array")));
    };
    let shape = arr.shape().to_vec();
    if shape.len() != 2 || shape[0] == 0 || shape[1] == 0 {
        return Err(PyValueError::new_err(format!("{what} must be a non-empty 2-D (H, W) array; got shape {shape:?}")));
    }
    fn flat<T: Copy>(a: ArrayViewD<'_, T>, f: impl Fn(T) -> f32) -> Vec<f32> {
        a.iter().map(|&v| f(v)).collect()
    }
    macro_rules! try_dtypes {
        ($($t:ty => $f:expr),*) => {
            $(if let Ok(a) = obj.cast::<PyArrayDyn<$t>>() { return Ok((flat(a.readonly().as_array(), $f), shape[0], shape[1])); })*
        };
    }
    try_dtypes!(u16 => |v| v as f32, f32 => |v| v, f64 => |v| v as f32, u8 => |v| v as f32, bool => |v| v as u8 as f32, u32 => |v| v as f32, i32 => |v| v as f32, i64 => |v| v as f32);
    Err(PyValueError::new_err(format!("{what}: unsupported dtype {}", arr.dtype())))
}

/// A row-major 4×4 or 3×3 array of floats.
fn matrix_of(obj: &Bound<'_, PyAny>, n: usize, what: &str) -> PyResult<Vec<f32>> {
    let (v, h, w) = image_of(obj, what)?;
    if (h, w) != (n, n) || v.iter().any(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!("{what} must be a finite {n}×{n} array; got shape ({h}, {w})")));
    }
    Ok(v)
}

/// A setting's value by its `config.json` name (the enums' serde names).
fn choice<T: serde::de::DeserializeOwned>(what: &str, v: &str, allowed: &str) -> PyResult<T> {
    serde_json::from_value(serde_json::Value::String(v.to_string()))
        .map_err(|_| PyValueError::new_err(format!("{what} must be {allowed}, got {v:?}")))
}

/// The keywords of one `grasp` / `grasp_rgbd` call (None = the model's setting).
struct Keywords<'a> {
    refine: Option<&'a str>,
    seed: Option<u64>,
    n_pairs: Option<usize>,
    max_outer: Option<f32>,
    min_inner: Option<f32>,
    validation: bool,
    pairing: Option<&'a str>,
    mass: Option<f32>,
    com_estimate: Option<&'a str>,
    local_field: Option<&'a str>,
    max_cloud_hits: Option<i64>,
    palm_margin: Option<f32>,
    k_inner: Option<usize>,
    standoff: Option<f32>,
    fallback: Option<&'a str>,
    validate_unrefined: Option<bool>,
}

/// One call's settings: the model's `config.json` defaults, overridden by the
/// keywords. Ranges are the engine's to check (`validate_opts`), so its
/// messages, which name the setting, reach Python unchanged.
fn options(base: &InferenceConfig, k: &Keywords<'_>) -> PyResult<InferenceConfig> {
    let mut o = base.clone();
    if let Some(r) = k.refine {
        o.refine = choice::<Refine>("refine", r, "'local', 'global' or 'none'")?;
    }
    if let Some(p) = k.pairing {
        o.pairing = choice::<Pairing>("pairing", p, "'critic', 'physics', 'both' or 'learned'")?;
    }
    if let Some(c) = k.com_estimate {
        o.physics.com_estimate = choice::<ComEstimateSource>("com_estimate", c, "'box' or 'occupancy'")?;
    }
    if let Some(f) = k.fallback {
        o.fallback = choice::<Fallback>("fallback", f, "'none' or 'unrefined'")?;
    }
    if let Some(v) = k.validate_unrefined {
        o.validate_unrefined = v;
    }
    if let Some(f) = k.local_field {
        o.local_field = choice::<LocalField>("local_field", f, "'per_sample' or 'per_iteration'")?;
    }
    if let Some(s) = k.seed {
        o.seed = s;
    }
    if let Some(n) = k.n_pairs {
        if n == 0 {
            return Err(PyValueError::new_err("n_pairs must be at least 1"));
        }
        o.n_pairs_out = n;
    }
    if let Some(m) = k.mass {
        if !(m > 0.0 && m.is_finite()) {
            return Err(PyValueError::new_err(format!("mass must be a positive number of kg, got {m}")));
        }
        o.physics.mass = m;
    }
    for (name, v) in [("max_outer", k.max_outer), ("min_inner", k.min_inner)] {
        if v.is_some_and(|v| v.is_nan()) {
            return Err(PyValueError::new_err(format!("{name} is NaN")));
        }
    }
    if let Some(v) = k.max_outer {
        o.max_outer_occ = v;
    }
    if let Some(v) = k.min_inner {
        o.min_inner_occ = v;
    }
    match k.max_cloud_hits {
        None => {}
        Some(v) if v < 0 => o.max_cloud_hits = None,
        Some(v) => {
            o.max_cloud_hits = Some(u32::try_from(v).map_err(|_| PyValueError::new_err(format!("max_cloud_hits = {v} is too large")))?)
        }
    }
    if let Some(v) = k.palm_margin {
        o.palm_margin = v;
    }
    if let Some(v) = k.k_inner {
        o.k_inner = v;
    }
    if let Some(v) = k.standoff {
        o.standoff = v;
    }
    if !k.validation {
        o.max_outer_occ = f32::INFINITY;
        o.min_inner_occ = f32::NEG_INFINITY;
        o.max_cloud_hits = None;
    }
    Ok(o)
}

/// The engine: weights loaded once, kept on the device.
///
/// `Engine(weights=None, device="auto")`: `weights` is a model directory
/// (`config.json` + `model.safetensors`); `None` is the shipped default model.
/// `device`: `"auto"` (a GPU adapter if any, else the CPU reference path, said
/// on stderr), `"gpu"` (an adapter or an error) or `"cpu"`.
#[pyclass(frozen, module = "partialbigrasp")]
struct Engine {
    inner: Mutex<engine::Engine>,
    device: String,
    weights: String,
    defaults: InferenceConfig,
    config_json: String,
}

impl Engine {
    fn run(&self, py: Python<'_>, cloud: Vec<[f32; 3]>, o: InferenceConfig, input: String) -> PyResult<GraspResult> {
        let engine = &self.inner;
        let r = py
            .detach(move || {
                let e = engine.lock().unwrap_or_else(|p| p.into_inner());
                e.grasp(&cloud, Some(&o)).map(|mut r| {
                    r.device = e.device().to_string();
                    r.input_points = cloud.len();
                    r
                })
            })
            .map_err(engine_err)?;
        let gripper = self.inner.lock().unwrap_or_else(|p| p.into_inner()).config().gripper.clone();
        Ok(GraspResult { r, input, gripper })
    }
}

#[pymethods]
impl Engine {
    #[new]
    #[pyo3(signature = (weights = None, device = "auto"))]
    fn new(py: Python<'_>, weights: Option<PathBuf>, device: &str) -> PyResult<Self> {
        let dev = device_choice(device)?;
        let label = weights.as_ref().map(|w| w.display().to_string()).unwrap_or_else(|| "weights/default (embedded)".into());
        let engine = py
            .detach(|| match &weights {
                Some(dir) => engine::Engine::new(dir, dev),
                None => default_engine(dev),
            })
            .map_err(engine_err)?;
        let defaults = engine.config().inference.clone();
        let config_json = serde_json::to_string_pretty(engine.config()).unwrap_or_default();
        Ok(Self { device: engine.device().to_string(), inner: Mutex::new(engine), weights: label, defaults, config_json })
    }

    /// What runs: the adapter's name, or "CPU reference path".
    #[getter]
    fn device(&self) -> &str {
        &self.device
    }

    /// The model directory loaded (or the embedded default).
    #[getter]
    fn weights(&self) -> &str {
        &self.weights
    }

    /// The model's `config.json` as a dict: the network, the gripper and the
    /// default of every inference setting.
    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?.call_method1("loads", (self.config_json.as_str(),))
    }

    /// Grasp pairs for one partial cloud: `points` `(N, 3)` float32/float64 in
    /// a gravity-aligned world frame (+z up), metres. Keywords override the
    /// model's settings for this call: `refine` ('local' | 'global' | 'none'),
    /// `seed`, `n_pairs`, `max_outer` / `min_inner` (validation thresholds),
    /// `validation=False` (keep every refined pair), `pairing` ('critic' |
    /// 'physics' | 'both' | 'learned'), `mass` (kg, for the physics score),
    /// `com_estimate` ('box' | 'occupancy': the centre of mass it assumes), `local_field`,
    /// `max_cloud_hits` (keep a grasp only if at most this many observed points
    /// lie inside its open gripper; -1 = no cloud check), `palm_margin` (m: the
    /// palm's box in the cloud check and cost reaches this far in front of the
    /// palm face), `k_inner` (the contact term's K; 0 = N_inner / 4),
    /// `standoff` (m: final poses backed off along their approach),
    /// `fallback` ('none' | 'unrefined': when no refined pair passes
    /// validation, return the pairs that pass it at their unrefined poses) and
    /// `validate_unrefined` (keep a refined pair only if it also passes
    /// validation at its unrefined poses).
    #[pyo3(signature = (points, *, refine = None, seed = None, n_pairs = None, max_outer = None, min_inner = None, validation = true, pairing = None, mass = None, com_estimate = None, local_field = None, max_cloud_hits = None, palm_margin = None, k_inner = None, standoff = None, fallback = None, validate_unrefined = None))]
    #[allow(clippy::too_many_arguments)]
    fn grasp(
        &self,
        py: Python<'_>,
        points: &Bound<'_, PyAny>,
        refine: Option<&str>,
        seed: Option<u64>,
        n_pairs: Option<usize>,
        max_outer: Option<f32>,
        min_inner: Option<f32>,
        validation: bool,
        pairing: Option<&str>,
        mass: Option<f32>,
        com_estimate: Option<&str>,
        local_field: Option<&str>,
        max_cloud_hits: Option<i64>,
        palm_margin: Option<f32>,
        k_inner: Option<usize>,
        standoff: Option<f32>,
        fallback: Option<&str>,
        validate_unrefined: Option<bool>,
    ) -> PyResult<GraspResult> {
        let k = Keywords {
            refine,
            seed,
            n_pairs,
            max_outer,
            min_inner,
            validation,
            pairing,
            mass,
            com_estimate,
            local_field,
            max_cloud_hits,
            palm_margin,
            k_inner,
            standoff,
            fallback,
            validate_unrefined,
        };
        let o = options(&self.defaults, &k)?;
        let cloud = points_of(points, "points")?;
        self.run(py, cloud, o, format!("numpy array ({} points)", points.len().unwrap_or(0)))
    }

    /// The completed shape: global occupancy logits `(Q,)` float32 (> 0 is
    /// occupied) at world points `query` `(Q, 3)`, for the scene of the partial
    /// cloud `points` `(N, 3)` (same frame, metres; resampled with `seed` as `grasp` does).
    #[pyo3(signature = (points, query, *, seed = None))]
    fn occupancy<'py>(
        &self,
        py: Python<'py>,
        points: &Bound<'py, PyAny>,
        query: &Bound<'py, PyAny>,
        seed: Option<u64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (cloud, q) = (points_of(points, "points")?, points_of(query, "query")?);
        let mut o = self.defaults.clone();
        if let Some(s) = seed {
            o.seed = s;
        }
        let engine = &self.inner;
        let l = py.detach(move || engine.lock().unwrap_or_else(|p| p.into_inner()).occupancy(&cloud, &q, Some(&o))).map_err(engine_err)?;
        Ok(l.into_pyarray(py).into_any())
    }

    /// Grasp pairs from a depth image: `depth` `(H, W)` in depth units (uint16
    /// or float; × `depth_scale` → metres; 0 = no reading), `mask` `(H, W)`
    /// (non-zero = the object) or None, `intrinsics` the 3×3 K matrix,
    /// `cam_to_world` the 4×4 camera-to-world transform (the world must be
    /// gravity-aligned, +z up). Keywords as for `grasp`.
    #[pyo3(signature = (depth, mask, intrinsics, cam_to_world, depth_scale = 0.001, *, refine = None, seed = None, n_pairs = None, max_outer = None, min_inner = None, validation = true, pairing = None, mass = None, com_estimate = None, local_field = None, max_cloud_hits = None, palm_margin = None, k_inner = None, standoff = None, fallback = None, validate_unrefined = None))]
    #[allow(clippy::too_many_arguments)]
    fn grasp_rgbd(
        &self,
        py: Python<'_>,
        depth: &Bound<'_, PyAny>,
        mask: Option<&Bound<'_, PyAny>>,
        intrinsics: &Bound<'_, PyAny>,
        cam_to_world: &Bound<'_, PyAny>,
        depth_scale: f32,
        refine: Option<&str>,
        seed: Option<u64>,
        n_pairs: Option<usize>,
        max_outer: Option<f32>,
        min_inner: Option<f32>,
        validation: bool,
        pairing: Option<&str>,
        mass: Option<f32>,
        com_estimate: Option<&str>,
        local_field: Option<&str>,
        max_cloud_hits: Option<i64>,
        palm_margin: Option<f32>,
        k_inner: Option<usize>,
        standoff: Option<f32>,
        fallback: Option<&str>,
        validate_unrefined: Option<bool>,
    ) -> PyResult<GraspResult> {
        let k = Keywords {
            refine,
            seed,
            n_pairs,
            max_outer,
            min_inner,
            validation,
            pairing,
            mass,
            com_estimate,
            local_field,
            max_cloud_hits,
            palm_margin,
            k_inner,
            standoff,
            fallback,
            validate_unrefined,
        };
        let o = options(&self.defaults, &k)?;
        let cloud = rgbd_cloud(depth, mask, intrinsics, cam_to_world, depth_scale)?;
        let n = cloud.len();
        self.run(py, cloud, o, format!("depth image ({n} masked points)"))
    }

    fn __repr__(&self) -> String {
        format!("partialbigrasp.Engine(weights={:?}, device={:?})", self.weights, self.device)
    }
}

fn rgbd_cloud(
    depth: &Bound<'_, PyAny>,
    mask: Option<&Bound<'_, PyAny>>,
    intrinsics: &Bound<'_, PyAny>,
    cam_to_world: &Bound<'_, PyAny>,
    depth_scale: f32,
) -> PyResult<Vec<[f32; 3]>> {
    let (d, h, w) = image_of(depth, "depth")?;
    let m = match mask {
        Some(m) => {
            let (mv, mh, mw) = image_of(m, "mask")?;
            if (mh, mw) != (h, w) {
                return Err(PyValueError::new_err(format!("mask is {mh}×{mw} (H×W) but depth is {h}×{w}")));
            }
            Some(mv.iter().map(|&v| v != 0.0).collect::<Vec<bool>>())
        }
        None => None,
    };
    let k = matrix_of(intrinsics, 3, "intrinsics (K)")?;
    let t = matrix_of(cam_to_world, 4, "cam_to_world")?;
    let cam = Camera::new(k[0], k[4], k[2], k[5], depth_scale, glam::Mat4::from_cols_slice(&t).transpose(), None, None)
        .map_err(PyValueError::new_err)?;
    if k[1] != 0.0 || k[3] != 0.0 || k[6] != 0.0 || k[7] != 0.0 || k[8] != 1.0 {
        return Err(PyValueError::new_err(format!("intrinsics must be a pinhole K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]; got {k:?}")));
    }
    cloud_from_depth(&d, m.as_deref(), w, h, &cam).map_err(PyValueError::new_err)
}

/// The pairs of one call, best first, as numpy arrays (M pairs).
#[pyclass(frozen, module = "partialbigrasp")]
struct GraspResult {
    r: engine::GraspResult,
    input: String,
    gripper: engine::geometry::gripper::GripperConfig,
}

impl GraspResult {
    fn per_grasp<'py>(&self, py: Python<'py>, f: impl Fn(&engine::Grasp) -> f32) -> Bound<'py, PyAny> {
        let v: Vec<f32> = self.r.pairs.iter().flat_map(|p| [f(&p.a), f(&p.b)]).collect();
        Array::from_shape_vec((self.r.pairs.len(), 2), v).expect("M × 2").into_pyarray(py).into_any()
    }
}

#[pymethods]
impl GraspResult {
    /// `(M, 2, 4, 4)` float32 world poses (gripper → world; columns of R:
    /// baseline, approach, baseline × approach; t at the palm).
    #[getter]
    fn poses<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        let v: Vec<f32> = self.r.pairs.iter().flat_map(|p| [&p.a, &p.b]).flat_map(|g| g.pose.into_iter().flatten()).collect();
        Array::from_shape_vec((self.r.pairs.len(), 2, 4, 4), v).expect("M × 2 × 4 × 4").into_pyarray(py).into_any()
    }
    /// `(M, 2)` opening widths (m).
    #[getter]
    fn widths<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        self.per_grasp(py, |g| g.width)
    }
    /// `(M,)` pair scores.
    #[getter]
    fn scores<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        self.r.pairs.iter().map(|p| p.score).collect::<Vec<f32>>().into_pyarray(py).into_any()
    }
    /// `(M, 2)` graspability p_g of each grasp's contact.
    #[getter]
    fn graspability<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        self.per_grasp(py, |g| g.graspability)
    }
    /// `(M, 2)` refinement cost at the initial pose.
    #[getter]
    fn cost_before<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        self.per_grasp(py, |g| g.cost_before)
    }
    /// `(M, 2)` refinement cost at the refined pose.
    #[getter]
    fn cost_after<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        self.per_grasp(py, |g| g.cost_after)
    }
    /// `(M, 2)` max predicted occupancy at each gripper's outer (collision) points, refined pose.
    #[getter]
    fn max_outer_occupancy<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        self.per_grasp(py, |g| g.max_outer_occupancy)
    }
    /// `(M, 2)` max predicted occupancy at each gripper's inner (contact) points, refined pose.
    #[getter]
    fn max_inner_occupancy<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        self.per_grasp(py, |g| g.max_inner_occupancy)
    }
    /// `(M, 2)` observed points between each gripper's open fingers at its refined pose.
    #[getter]
    fn cloud_between<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        self.per_grasp(py, |g| g.cloud_between as f32)
    }
    /// `(M, 2)` int64 index of each grasp's contact in the resampled cloud.
    #[getter]
    fn contact_index<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        let v: Vec<i64> = self.r.pairs.iter().flat_map(|p| [p.a.contact_index as i64, p.b.contact_index as i64]).collect();
        Array::from_shape_vec((self.r.pairs.len(), 2), v).expect("M × 2").into_pyarray(py).into_any()
    }
    /// `(M, 2)` observed points inside each open gripper at its refined pose (a seen collision).
    #[getter]
    fn cloud_hits<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        self.per_grasp(py, |g| g.cloud_hits as f32)
    }
    /// True when the pairs are the unrefined fallback (`fallback='unrefined'`:
    /// no pair passed validation at its refined poses).
    #[getter]
    fn fallback(&self) -> bool {
        self.r.fallback
    }
    /// Why fewer than the requested pairs came out, or None.
    #[getter]
    fn reason(&self) -> Option<&str> {
        self.r.reason.as_deref()
    }
    /// What ran.
    #[getter]
    fn device(&self) -> &str {
        &self.r.device
    }
    /// Per-stage counts (dict).
    #[getter]
    fn counts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = &self.r.counts;
        let d = PyDict::new(py);
        d.set_item("graspable_contacts", c.graspable_contacts)?;
        d.set_item("candidates", c.candidates)?;
        d.set_item("top_pairs", c.top_pairs)?;
        d.set_item("refined_grasps", c.refined_grasps)?;
        d.set_item("valid_pairs", c.valid_pairs)?;
        Ok(d)
    }
    /// Wall time (s) per stage, or `{"total": s}` (dict).
    #[getter]
    fn timings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in &self.r.timings {
            d.set_item(k, v)?;
        }
        Ok(d)
    }
    /// The gripper boxes (palm, fingers, stem) of every grasp at its pose and
    /// opening: `(M, 2, B, 8, 3)` corner points (world), for drawing.
    fn gripper_corners<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        let mut v = Vec::new();
        let mut nb = 0;
        for p in &self.r.pairs {
            for g in [&p.a, &p.b] {
                let boxes = engine::io::output::gripper_boxes(&self.gripper, g);
                nb = boxes.len();
                v.extend(boxes.iter().flat_map(|b| b.iter().flat_map(|c| c.to_array())));
            }
        }
        Array::from_shape_vec((self.r.pairs.len(), 2, nb, 8, 3), v).expect("M × 2 × B × 8 × 3").into_pyarray(py).into_any()
    }
    /// The CLI's grasps JSON (schema `partialbigrasp.grasps/2`, docs/grasps-json.md), as text,
    /// with `frame_id` naming the input cloud's frame (default `world`).
    #[pyo3(signature = (frame_id = "world"))]
    fn to_json(&self, frame_id: &str) -> String {
        serde_json::to_string_pretty(&engine::io::output::to_json(&self.r, &self.input, &self.gripper, frame_id)).expect("JSON serializes")
    }
    fn __len__(&self) -> usize {
        self.r.pairs.len()
    }
    fn __repr__(&self) -> String {
        let best = self.r.pairs.first().map(|p| format!(", best score {:.3}", p.score)).unwrap_or_default();
        let why = self.r.reason.as_ref().map(|r| format!(" ({r})")).unwrap_or_default();
        format!(
            "GraspResult({} pairs{best}, refine {}, pairing {}, on {}){why}",
            self.r.pairs.len(),
            self.r.refine,
            self.r.pairing,
            self.r.device
        )
    }
}

/// The shipped demo scene (a crate seen by a depth camera) as an `(N, 3)` float32 cloud (world, m).
#[pyfunction]
fn demo_cloud<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
    let cam = engine::io::rgbd::parse_camera(DEMO_CAMERA).map_err(EngineError::new_err)?;
    let dec = |b: &[u8], what: &str| -> PyResult<(u32, u32, Vec<f32>)> {
        let img = image::load_from_memory(b).map_err(|e| EngineError::new_err(format!("embedded demo {what}: {e}")))?;
        Ok((img.width(), img.height(), img.into_luma16().into_raw().into_iter().map(f32::from).collect()))
    };
    let (w, h, d) = dec(DEMO_DEPTH, "depth")?;
    let (_, _, m) = dec(DEMO_MASK, "mask")?;
    let mask: Vec<bool> = m.iter().map(|&v| v != 0.0).collect();
    let pts = cloud_from_depth(&d, Some(&mask), w as usize, h as usize, &cam).map_err(EngineError::new_err)?;
    let n = pts.len();
    Ok(Array::from_shape_vec((n, 3), pts.into_iter().flatten().collect()).expect("N × 3").into_pyarray(py).into_any())
}

/// Read a point cloud file the CLI reads (PLY ascii/binary, NPY, "x y z" text) as `(N, 3)` float32.
#[pyfunction]
fn read_cloud<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyAny>> {
    let pts = engine::io::cloud::read_cloud(&path).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let n = pts.len();
    Ok(Array::from_shape_vec((n, 3), pts.into_iter().flatten().collect()).expect("N × 3").into_pyarray(py).into_any())
}

/// Read a PNG (or any image the engine's reader decodes) as a `(H, W)` uint16
/// array (16-bit depth in its units; 8-bit masks scaled by 257).
#[pyfunction]
fn read_image16<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyAny>> {
    let img = image::ImageReader::open(&path)
        .map_err(|e| PyValueError::new_err(format!("cannot open {}: {e}", path.display())))?
        .with_guessed_format()
        .map_err(|e| PyValueError::new_err(format!("cannot read {}: {e}", path.display())))?
        .decode()
        .map_err(|e| PyValueError::new_err(format!("cannot decode {}: {e}", path.display())))?;
    let (w, h) = (img.width() as usize, img.height() as usize);
    Ok(Array::from_shape_vec((h, w), img.into_luma16().into_raw()).expect("H × W").into_pyarray(py).into_any())
}

#[pymodule]
fn partialbigrasp(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Engine>()?;
    m.add_class::<GraspResult>()?;
    m.add_function(wrap_pyfunction!(demo_cloud, m)?)?;
    m.add_function(wrap_pyfunction!(read_cloud, m)?)?;
    m.add_function(wrap_pyfunction!(read_image16, m)?)?;
    m.add("EngineError", m.py().get_type::<EngineError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
