"""The type stubs (python/partialbigrasp.pyi, shipped with py.typed): they name what the
extension has, and mypy checks user code against them (it accepts correct calls and
rejects a wrong keyword value and a wrong argument type)."""
import inspect
import pathlib
import subprocess
import sys

import partialbigrasp as pbg

STUB = pathlib.Path(__file__).resolve().parents[1] / "partialbigrasp.pyi"


def public(obj):
    return {n for n in dir(obj) if not n.startswith("_")}


def test_the_stubs_name_what_the_module_has():
    import ast
    tree = ast.parse(STUB.read_text())
    top = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    top |= {t.id for n in tree.body if isinstance(n, ast.AnnAssign) for t in [n.target] if isinstance(t, ast.Name)}
    assert public(pbg) - {"partialbigrasp"} <= top | {"__version__"}, public(pbg) - top
    for cls in (pbg.Engine, pbg.GraspResult):
        node = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == cls.__name__)
        members = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
        assert public(cls) <= members, f"{cls.__name__}: not in the stubs: {public(cls) - members}"
    # the package ships them: the installed module's directory holds the stub and the marker
    pkg = pathlib.Path(inspect.getfile(pbg)).parent
    assert (pkg / "py.typed").exists() and any(pkg.glob("*.pyi")), sorted(p.name for p in pkg.iterdir())


GOOD = """
import numpy as np
import partialbigrasp as pbg
e = pbg.Engine(device="cpu")
r = e.grasp(np.zeros((100, 3), np.float32), refine="none", seed=3, pairing="physics")
poses: np.ndarray = r.poses
n: int = len(r)
text: str = r.to_json(frame_id="base_link")
cfg: dict = e.config
why: str | None = r.reason
"""

BAD = """
import numpy as np
import partialbigrasp as pbg
e = pbg.Engine()
e.grasp(np.zeros((100, 3)), refine="sideways")
pbg.GraspResult.to_json(e.grasp(np.zeros((9, 3))), frame_id=3)
"""


def mypy(tmp_path, name, src):
    f = tmp_path / name
    f.write_text(src)
    return subprocess.run([sys.executable, "-m", "mypy", "--no-incremental", "--python-version", "3.10", str(f)],
                          capture_output=True, text=True, cwd=tmp_path)


def test_mypy_checks_user_code_against_the_stubs(tmp_path):
    ok = mypy(tmp_path, "good.py", GOOD)
    assert ok.returncode == 0, ok.stdout + ok.stderr
    bad = mypy(tmp_path, "bad.py", BAD)
    assert bad.returncode == 1, bad.stdout + bad.stderr
    assert "'sideways'" in bad.stdout and '"frame_id"' in bad.stdout, bad.stdout


def test_the_public_callables_have_numpydoc_docstrings():
    """Every parameter of the public functions and methods is documented in a numpydoc
    Parameters section, and what they return in a Returns section (numpydoc's own parser)."""
    import inspect

    import partialbigrasp as pbg
    from numpydoc.docscrape import FunctionDoc

    checked = 0
    for obj, returns in [
        (pbg.Engine.grasp, True), (pbg.Engine.grasp_rgbd, True), (pbg.Engine.occupancy, True),
        (pbg.GraspResult.to_json, True), (pbg.setting_key, True), (pbg.demo_cloud, True),
        (pbg.read_cloud, True), (pbg.read_image16, True),
    ]:
        doc = FunctionDoc(obj)
        documented = {p.name.lstrip("*") for p in doc["Parameters"]}
        for name, prm in inspect.signature(obj).parameters.items():
            if name in ("self", "py"):
                continue
            assert name in documented, f"{obj.__qualname__}: parameter {name!r} is not in its Parameters section"
        if returns:
            assert doc["Returns"], f"{obj.__qualname__}: no Returns section"
        checked += 1
    doc = inspect.getdoc(pbg.Engine)
    assert "Parameters\n----------" in doc and "device" in doc
    assert checked == 8
