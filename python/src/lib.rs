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
use engine::model::config::InferenceConfig;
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
const DEMO_DEPTH: &[u8] = include_bytes!("../../assets/demo/depth.png");
const DEMO_MASK: &[u8] = include_bytes!("../../assets/demo/mask.png");
const DEMO_CAMERA: &str = include_str!("../../assets/demo/camera.json");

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

/// A keyword's value as the JSON the engine's override path reads: None →
/// null, bool, int, finite float, str, and dicts / sequences of those.
fn json_of(name: &str, v: &Bound<'_, PyAny>) -> PyResult<serde_json::Value> {
    use pyo3::types::{PyBool, PyString};
    if v.is_none() {
        return Ok(serde_json::Value::Null);
    }
    if let Ok(b) = v.cast::<PyBool>() {
        return Ok(b.is_true().into());
    }
    if let Ok(s) = v.cast::<PyString>() {
        return Ok(s.to_string().into());
    }
    if let Ok(i) = v.extract::<i64>() {
        return Ok(i.into());
    }
    if let Ok(f) = v.extract::<f64>() {
        if !f.is_finite() {
            return Err(PyValueError::new_err(format!("{name} is {f}: settings are finite numbers")));
        }
        return Ok(f.into());
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut m = serde_json::Map::new();
        for (k, x) in d.iter() {
            let k: String = k.extract().map_err(|_| PyTypeError::new_err(format!("{name}: keys must be strings")))?;
            let sub = json_of(&format!("{name}.{k}"), &x)?;
            m.insert(k, sub);
        }
        return Ok(m.into());
    }
    if let Ok(it) = v.try_iter() {
        return it.map(|x| json_of(name, &x?)).collect::<PyResult<Vec<_>>>().map(Into::into);
    }
    Err(PyTypeError::new_err(format!("{name}: a number, a string, a bool, None, a dict or a sequence, got {}", v.get_type().name()?)))
}

/// One call's settings: the model's `config.json` defaults with the call's
/// keywords applied through the engine's one override path
/// (`engine::model::overrides`: the names of config.json's `inference`
/// block and its short names, the same values and errors as the CLI's
/// `--set`). `validation=False` is the CLI's `--no-validation`. An unknown
/// name is a TypeError, a value that does not fit a ValueError; ranges are
/// the engine's to check (`validate_opts`), so its messages, which name the
/// setting, reach Python unchanged.
fn options(base: &InferenceConfig, kw: Option<&Bound<'_, PyDict>>) -> PyResult<InferenceConfig> {
    use engine::model::overrides::{apply, no_validation, OverrideError};
    let mut v = Vec::new();
    for (k, val) in kw.map(|d| d.iter().collect::<Vec<_>>()).unwrap_or_default() {
        let name: String = k.extract()?;
        if val.is_none() {
            // None keeps the model's setting (as every keyword's default did); inside a dict
            // (`physics={"com": None}`) it is JSON null
            continue;
        }
        if name == "validation" {
            let on: bool = val.extract().map_err(|_| PyTypeError::new_err("validation must be True or False"))?;
            if !on {
                v.extend(no_validation());
            }
            continue;
        }
        let j = json_of(&name, &val)?;
        v.push((name, j));
    }
    apply(base, &v).map_err(|e| match e {
        OverrideError::Unknown(m) => PyTypeError::new_err(m),
        OverrideError::Value(m) => PyValueError::new_err(m),
    })
}

/// The engine: weights loaded once, kept on the device.
///
/// Parameters
/// ----------
/// weights : str or os.PathLike, optional
///     A model directory (``config.json`` + ``model.safetensors``); None is
///     the shipped default model.
/// device : {"auto", "gpu", "cpu"}
///     ``"auto"``: a GPU adapter if any, else the CPU reference path (said on
///     stderr); ``"gpu"``: an adapter or an error; ``"cpu"``: the CPU path.
///
/// Raises
/// ------
/// EngineError
///     The model directory cannot be read, or no adapter for ``"gpu"``.
/// ValueError
///     An unknown ``device``.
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

    /// The effective inference settings of a call with these overrides, without running it.
    ///
    /// Parameters
    /// ----------
    /// **overrides
    ///     As ``grasp``'s keywords (``units_check`` aside): the same names,
    ///     values and errors, through the same code.
    ///
    /// Returns
    /// -------
    /// dict
    ///     ``config["inference"]`` after the overrides, as ``grasp`` would run it.
    ///
    /// Raises
    /// ------
    /// TypeError
    ///     An override names no setting.
    /// ValueError
    ///     A bad setting value; the message names it.
    #[pyo3(signature = (**overrides))]
    fn settings<'py>(&self, py: Python<'py>, overrides: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
        let o = options(&self.defaults, overrides)?;
        let s = serde_json::to_string(&o).map_err(|e| PyValueError::new_err(e.to_string()))?;
        py.import("json")?.call_method1("loads", (s,))
    }

    /// Grasp pairs for one partial cloud.
    ///
    /// Parameters
    /// ----------
    /// points : numpy.ndarray, shape (N, 3)
    ///     float32 or float64 points in a gravity-aligned world frame (+z up), metres.
    /// **overrides
    ///     The model's settings for this call: any key of
    ///     ``config["inference"]`` by its name (``refine="none"``,
    ///     ``n_pairs_out=5``, ``physics={"mass": 8.0}``) or a short name
    ///     (``n_pairs``, ``threshold``, ``max_outer``, ``min_inner``, ``mass``,
    ///     ``com_estimate``), exactly as the CLI's ``--set``.
    ///     None keeps the model's setting. ``max_cloud_hits=-1`` (or ``"off"``)
    ///     turns the cloud check off;
    ///     ``validation=False`` keeps every refined pair; ``units_check=False``
    ///     takes a cloud of any size as metres.
    ///
    /// Returns
    /// -------
    /// GraspResult
    ///     The pairs, best first, and why there are fewer than asked for.
    ///
    /// Raises
    /// ------
    /// TypeError
    ///     ``points`` is not a numpy array, or an override names no setting.
    /// ValueError
    ///     A bad cloud (shape, dtype, too few points, not finite, centimetres
    ///     or millimetres) or a bad setting value; the message names it.
    #[pyo3(signature = (points, **overrides))]
    fn grasp(&self, py: Python<'_>, points: &Bound<'_, PyAny>, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<GraspResult> {
        // `units_check=False` is the CLI's `--units-check off`, not an inference setting
        let mut units_check = true;
        if let Some(d) = overrides {
            if let Some(v) = d.get_item("units_check")? {
                units_check = v.extract().map_err(|_| PyTypeError::new_err("units_check must be True or False"))?;
                d.del_item("units_check")?;
            }
        }
        let o = options(&self.defaults, overrides)?;
        let cloud = points_of(points, "points")?;
        if units_check {
            engine::io::cloud::check_units_with(&cloud, |f| format!("rescale it (points * {f}), or pass units_check=False"))
                .map_err(PyValueError::new_err)?;
        }
        self.run(py, cloud, o, format!("numpy array ({} points)", points.len().unwrap_or(0)))
    }

    /// The completed shape: the global field's occupancy logits at query points.
    ///
    /// Parameters
    /// ----------
    /// points : numpy.ndarray, shape (N, 3)
    ///     The partial cloud (world frame, metres), resampled as ``grasp`` does.
    /// query : numpy.ndarray, shape (Q, 3)
    ///     World points to decode (same frame, metres).
    /// seed : int, optional
    ///     The resampling seed (default: the model's).
    ///
    /// Returns
    /// -------
    /// numpy.ndarray, shape (Q,)
    ///     float32 logits; > 0 is occupied.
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

    /// Grasp pairs from one depth image.
    ///
    /// Parameters
    /// ----------
    /// depth : numpy.ndarray, shape (H, W)
    ///     Depth in depth units (uint16 or float; 0 = no reading).
    /// mask : numpy.ndarray, shape (H, W), or None
    ///     Non-zero = the object.
    /// intrinsics : numpy.ndarray, shape (3, 3)
    ///     The camera matrix K.
    /// cam_to_world : numpy.ndarray, shape (4, 4)
    ///     Camera-to-world transform; the world must be gravity-aligned, +z up.
    /// depth_scale : float
    ///     Metres per depth unit (0.001 for millimetre depth).
    /// **overrides
    ///     Settings for this call, as for ``grasp``.
    ///
    /// Returns
    /// -------
    /// GraspResult
    #[pyo3(signature = (depth, mask, intrinsics, cam_to_world, depth_scale = 0.001, **overrides))]
    fn grasp_rgbd(
        &self,
        py: Python<'_>,
        depth: &Bound<'_, PyAny>,
        mask: Option<&Bound<'_, PyAny>>,
        intrinsics: &Bound<'_, PyAny>,
        cam_to_world: &Bound<'_, PyAny>,
        depth_scale: f32,
        overrides: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<GraspResult> {
        let o = options(&self.defaults, overrides)?;
        let cloud = rgbd_cloud(depth, mask, intrinsics, cam_to_world, depth_scale)?;
        let n = cloud.len();
        self.run(py, cloud, o, format!("depth image ({n} masked points)"))
    }

    fn __repr__(&self) -> String {
        format!("partialbigrasp.Engine(weights={:?}, device={:?})", self.weights, self.device)
    }
}

/// The dotted config key that a keyword (or a CLI ``--set`` name) sets.
///
/// Parameters
/// ----------
/// name : str
///     A setting's name or short name, e.g. ``"mass"``.
///
/// Returns
/// -------
/// str
///     The dotted key, e.g. ``"physics.mass"``.
///
/// Raises
/// ------
/// TypeError
///     The name is no setting (the message lists them).
#[pyfunction]
fn setting_key(name: &str) -> PyResult<String> {
    engine::model::overrides::resolve(name).map_err(|e| PyTypeError::new_err(e.to_string()))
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
    /// The CLI's grasps JSON (schema ``partialbigrasp.grasps/2``, docs/grasps-json.md).
    ///
    /// Parameters
    /// ----------
    /// frame_id : str
    ///     The name of the input cloud's frame (e.g. a ROS tf frame).
    ///
    /// Returns
    /// -------
    /// str
    ///     The document as JSON text.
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

/// The shipped demo scene: a crate seen by a depth camera.
///
/// Returns
/// -------
/// numpy.ndarray, shape (N, 3)
///     float32 world-frame points, metres.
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

/// Read a point cloud file the CLI reads.
///
/// Parameters
/// ----------
/// path : str or os.PathLike
///     A .ply (ascii/binary), .npy, .pcd (ascii/binary) or "x y z" text file.
///
/// Returns
/// -------
/// numpy.ndarray, shape (N, 3)
///     float32 points.
///
/// Raises
/// ------
/// ValueError
///     The file cannot be read; the message names the file and the reason.
#[pyfunction]
fn read_cloud<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyAny>> {
    let pts = engine::io::cloud::read_cloud(&path).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let n = pts.len();
    Ok(Array::from_shape_vec((n, 3), pts.into_iter().flatten().collect()).expect("N × 3").into_pyarray(py).into_any())
}

/// Read a PNG (or any image the engine's reader decodes) as 16-bit values.
///
/// Parameters
/// ----------
/// path : str or os.PathLike
///     The image file.
///
/// Returns
/// -------
/// numpy.ndarray, shape (H, W)
///     uint16: 16-bit depth in its units; 8-bit images scaled by 257.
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
    m.add_function(wrap_pyfunction!(setting_key, m)?)?;
    m.add_function(wrap_pyfunction!(demo_cloud, m)?)?;
    m.add_function(wrap_pyfunction!(read_cloud, m)?)?;
    m.add_function(wrap_pyfunction!(read_image16, m)?)?;
    m.add("EngineError", m.py().get_type::<EngineError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
