"""Type stubs of the `partialbigrasp` extension (src/lib.rs); maturin ships them
with a `py.typed` marker. `python/tests/test_typing.py` type-checks a script
against them with mypy and checks that they name what the module has."""

from os import PathLike
from typing import Any, Literal, Optional, Union

import numpy as np
import numpy.typing as npt

__version__: str

_Path = Union[str, PathLike[str]]
_Refine = Literal["local", "global", "none"]
_Pairing = Literal["critic", "physics", "both", "learned"]
_ComEstimate = Literal["box", "occupancy"]
_LocalField = Literal["per_sample", "per_iteration"]
_Fallback = Literal["none", "unrefined"]

class EngineError(Exception):
    """An input, model or device error of the engine (its message says which and why)."""

class GraspResult:
    """The pairs of one call, best first (M pairs). In every pair, grasp 0 (`a`) is the one whose
    centre has the smaller world y: the right arm of a robot facing +x."""

    @property
    def poses(self) -> npt.NDArray[np.float32]:
        """`(M, 2, 4, 4)` gripper-to-world poses (columns of R: baseline, approach, baseline × approach; t at the palm)."""
    @property
    def widths(self) -> npt.NDArray[np.float32]:
        """`(M, 2)` predicted opening widths (m)."""
    @property
    def scores(self) -> npt.NDArray[np.float32]:
        """`(M,)` pair scores, best first."""
    @property
    def graspability(self) -> npt.NDArray[np.float32]:
        """`(M, 2)` graspability p_g of each grasp's contact."""
    @property
    def cost_before(self) -> npt.NDArray[np.float32]:
        """`(M, 2)` refinement cost at the initial pose."""
    @property
    def cost_after(self) -> npt.NDArray[np.float32]:
        """`(M, 2)` refinement cost at the refined pose."""
    @property
    def max_outer_occupancy(self) -> npt.NDArray[np.float32]:
        """`(M, 2)` max predicted occupancy at the outer (collision) points."""
    @property
    def max_inner_occupancy(self) -> npt.NDArray[np.float32]:
        """`(M, 2)` max predicted occupancy at the inner (contact) points."""
    @property
    def cloud_hits(self) -> npt.NDArray[np.float32]:
        """`(M, 2)` observed points inside each open gripper (a seen collision)."""
    @property
    def cloud_between(self) -> npt.NDArray[np.float32]:
        """`(M, 2)` observed points between each gripper's open fingers."""
    @property
    def contact_index(self) -> npt.NDArray[np.int64]:
        """`(M, 2)` index of each grasp's contact in the resampled cloud."""
    @property
    def fallback(self) -> bool:
        """True when the pairs are the unrefined fallback (`fallback='unrefined'`)."""
    @property
    def reason(self) -> Optional[str]:
        """Why fewer than the requested pairs came out, or None."""
    @property
    def device(self) -> str:
        """What ran: the adapter, or "CPU reference path"."""
    @property
    def counts(self) -> dict[str, int]:
        """How many items each stage kept."""
    @property
    def timings(self) -> dict[str, float]:
        """Wall seconds per stage, or `{"total": s}`."""
    def gripper_corners(self) -> npt.NDArray[np.float32]:
        """`(M, 2, B, 8, 3)` world corners of every grasp's gripper boxes at its opening."""
    def to_json(self, frame_id: str = "world") -> str:
        """The CLI's grasps JSON (schema `partialbigrasp.grasps/2`), with `frame_id` naming the cloud's frame."""
    def __len__(self) -> int: ...

class Engine:
    """The engine with a model on a device (a wgpu adapter, or the CPU reference path).

    Parameters
    ----------
    weights : str or path, optional
        A model directory (config.json + model.safetensors); the shipped default when omitted.
    device : {"auto", "gpu", "cpu"}
        A wgpu adapter if any (auto), only an adapter (gpu), or the CPU reference path.
    """

    def __init__(self, weights: Optional[_Path] = None, device: Literal["auto", "gpu", "cpu"] = "auto") -> None: ...
    @property
    def device(self) -> str:
        """What runs: the adapter's name, or "CPU reference path"."""
    @property
    def weights(self) -> str:
        """The model directory loaded (or the embedded default)."""
    @property
    def config(self) -> dict[str, Any]:
        """The model's config.json: network, gripper and every inference setting's default."""
    def grasp(
        self,
        points: npt.ArrayLike,
        *,
        refine: Optional[_Refine] = None,
        seed: Optional[int] = None,
        n_pairs: Optional[int] = None,
        max_outer: Optional[float] = None,
        min_inner: Optional[float] = None,
        validation: bool = True,
        pairing: Optional[_Pairing] = None,
        mass: Optional[float] = None,
        com_estimate: Optional[_ComEstimate] = None,
        local_field: Optional[_LocalField] = None,
        max_cloud_hits: Optional[int] = None,
        palm_margin: Optional[float] = None,
        k_inner: Optional[int] = None,
        standoff: Optional[float] = None,
        fallback: Optional[_Fallback] = None,
        validate_unrefined: Optional[bool] = None,
        units_check: bool = True,
        **overrides: Any,
    ) -> GraspResult:
        """Grasp pairs for one partial cloud.

        Parameters
        ----------
        points : array_like, shape (N, 3)
            float32/float64 points in a gravity-aligned world frame (+z up), metres.
        refine, seed, n_pairs, ... : optional
            Override the model's settings for this call: the keywords typed here
            are the common ones; ``**overrides`` takes any key of
            ``config["inference"]`` by its name (``physics={"iters": 32}``), the
            same names, values and errors as the CLI's ``--set``
            (:func:`setting_key` resolves a name).
        units_check : bool
            Refuse a cloud whose size says centimetres or millimetres (default).

        Returns
        -------
        GraspResult
        """
    def grasp_rgbd(
        self,
        depth: npt.ArrayLike,
        mask: Optional[npt.ArrayLike],
        intrinsics: npt.ArrayLike,
        cam_to_world: npt.ArrayLike,
        depth_scale: float = 0.001,
        *,
        refine: Optional[_Refine] = None,
        seed: Optional[int] = None,
        n_pairs: Optional[int] = None,
        max_outer: Optional[float] = None,
        min_inner: Optional[float] = None,
        validation: bool = True,
        pairing: Optional[_Pairing] = None,
        mass: Optional[float] = None,
        com_estimate: Optional[_ComEstimate] = None,
        local_field: Optional[_LocalField] = None,
        max_cloud_hits: Optional[int] = None,
        palm_margin: Optional[float] = None,
        k_inner: Optional[int] = None,
        standoff: Optional[float] = None,
        fallback: Optional[_Fallback] = None,
        validate_unrefined: Optional[bool] = None,
        **overrides: Any,
    ) -> GraspResult:
        """Grasp pairs for one RGB-D view: `depth` (H, W) in depth units, `mask` (H, W) non-zero = object
        (or None), `intrinsics` 3×3, `cam_to_world` 4×4 row-major; the keywords as in `grasp`."""
    def settings(self, **overrides: Any) -> dict[str, Any]:
        """``config["inference"]`` after ``grasp``'s keyword overrides, without running (the same code path)."""
    def occupancy(self, points: npt.ArrayLike, query: npt.ArrayLike, *, seed: Optional[int] = None) -> npt.NDArray[np.float32]:
        """Global occupancy logits `(Q,)` (> 0 is occupied) at world points `query` for the scene of `points`."""

def setting_key(name: str) -> str:
    """The dotted config key a keyword / ``--set`` name sets (``"mass"`` → ``"physics.mass"``); TypeError if none."""

def demo_cloud() -> npt.NDArray[np.float32]:
    """The shipped demo scene as an `(N, 3)` world-frame cloud (m)."""

def read_cloud(path: _Path) -> npt.NDArray[np.float32]:
    """A cloud file the CLI reads (.ply, .npy, .pcd, x y z text) as `(N, 3)` float32."""

def read_image16(path: _Path) -> npt.NDArray[np.uint16]:
    """A PNG as an `(H, W)` uint16 array (16-bit depth in its units; 8-bit images scaled by 257)."""
