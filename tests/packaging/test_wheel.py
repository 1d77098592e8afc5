"""Installing ftamp the way the Python ecosystem does (``pip install .``, no Makefile) gives a
working ``ftamp``: every runtime dependency is declared in ``pyproject.toml``, and an optional
output that fails (the viewer, the pictures) does not cost ``solution.json``.

* The fast tests compare what ``src/ftamp`` imports (top-level imports found with :mod:`ast`,
  plus the packages it finds on disk by name, mapped to distributions with
  :func:`importlib.metadata.packages_distributions`) with what the installed ``ftamp`` declares
  (:func:`importlib.metadata.requires`), both ways, and the declared ranges with the pins of
  ``requirements.lock``: packaging cannot drift from the code.
* The slow test (``-m slow``) builds the wheel, installs it into a fresh virtual environment
  (no system site-packages: only what the wheel declares gets installed, at the lock's
  versions) and runs ``ftamp solve two_robot_stack --out`` there.
"""

from __future__ import annotations

import ast
import functools
import importlib.metadata as md
import importlib.util
import logging
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

import ftamp

PKG = Path(ftamp.__file__).resolve().parent
ROOT = PKG.parent.parent           # the checkout (src layout), when ftamp runs from one
LOCK = ROOT / "requirements.lock"
PYPROJECT = ROOT / "pyproject.toml"

#: imports that only optional parts of ftamp make, and the extra that declares them
OPTIONAL = {"ray": "ray", "casadi": "peers", "robotic": "peers", "torch": "learning",
            "torch_geometric": "learning"}
#: declared dependencies that ftamp uses without importing them, and how
NOT_IMPORTED = {
    "example-robot-data": "the Panda URDF and meshes, found on disk (ftamp.robots.panda)",
}
#: calls whose first argument (a string) names a package that ftamp uses by name
_BY_NAME = {"find_spec", "import_module", "package_binary"}


def _canon(name: str) -> str:
    from packaging.utils import canonicalize_name

    return canonicalize_name(name)


@functools.cache
def _imports() -> dict[str, set[str]]:
    """{top-level module: files of src/ftamp that import it (or use it by name)}, without the
    standard library and ftamp itself."""
    found: dict[str, set[str]] = {}
    for f in sorted(PKG.rglob("*.py")):
        tree = ast.parse(f.read_text(encoding="utf-8"), str(f))
        for node in ast.walk(tree):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            elif isinstance(node, ast.Call) and node.args \
                    and isinstance(node.args[0], ast.Constant) \
                    and isinstance(node.args[0].value, str):
                fn = node.func
                fname = fn.attr if isinstance(fn, ast.Attribute) else getattr(fn, "id", None)
                if fname in _BY_NAME and node.args[0].value.replace(".", "").isidentifier():
                    names = [node.args[0].value]
            for n in names:
                top = n.split(".")[0]
                if top in sys.stdlib_module_names or top in ("ftamp", "__future__"):
                    continue
                found.setdefault(top, set()).add(str(f.relative_to(PKG)))
    return found


@functools.cache
def _packages_distributions() -> dict[str, list[str]]:
    return md.packages_distributions()


@functools.cache
def _distributions_of(module: str) -> frozenset[str]:
    """The distributions that install ``module`` (canonical names); empty if it is not
    installed. Packages installed outside site-packages proper (cmeel's prefix: pinocchio,
    coal) are not in ``packages_distributions()``; they are found through the files that each
    distribution lists."""
    dists = _packages_distributions().get(module)
    if dists:
        return frozenset(_canon(d) for d in dists)
    spec = importlib.util.find_spec(module)
    if spec is None:
        return frozenset()
    origin = spec.origin if spec.origin not in (None, "namespace") else \
        next(iter(spec.submodule_search_locations or []), None)
    if origin is None:
        return frozenset()
    origin = Path(origin).resolve()
    out = set()
    for dist in md.distributions():
        for f in dist.files or ():
            if f.name == origin.name and module in f.parts:
                try:
                    if Path(dist.locate_file(f)).resolve() == origin:
                        out.add(_canon(dist.metadata["Name"]))
                except OSError:
                    continue
    return frozenset(out)


def _declared() -> tuple[dict[str, str], dict[str, set[str]]]:
    """({canonical name: requirement} of the base dependencies, {extra: names}) of the
    installed ftamp."""
    from packaging.requirements import Requirement

    base: dict[str, str] = {}
    extras: dict[str, set[str]] = {}
    for line in md.requires("ftamp") or []:
        req = Requirement(line)
        if req.marker is None:
            base[_canon(req.name)] = line
            continue
        for extra in ("ray", "peers", "test", "learning"):
            if req.marker.evaluate({"extra": extra}):
                extras.setdefault(extra, set()).add(_canon(req.name))
    return base, extras


def _lock() -> dict[str, str]:
    pins = {}
    for line in LOCK.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if "==" in line:
            name, _, version = line.partition("==")
            pins[_canon(name.strip())] = version.strip()
    return pins


def test_the_installed_metadata_is_this_checkouts_pyproject():
    """The comparisons below read the installed metadata; after a change to pyproject.toml it
    is stale until ftamp is installed again (``make setup`` does; so does
    ``pip install --no-deps -e .``)."""
    if not PYPROJECT.is_file():
        pytest.skip("ftamp does not run from a checkout")
    from packaging.requirements import Requirement

    want = sorted(str(Requirement(r)) for r in
                  tomllib.loads(PYPROJECT.read_text())["project"]["dependencies"])
    have = sorted(str(Requirement(r)) for r in md.requires("ftamp") or []
                  if Requirement(r).marker is None)
    assert have == want, ("the installed ftamp's dependencies are not pyproject.toml's: "
                          "reinstall it (make setup, or pip install --no-deps -e .)")


def test_every_distribution_ftamp_imports_is_declared():
    base, extras = _declared()
    missing = []
    for module, files in sorted(_imports().items()):
        dists = _distributions_of(module)
        where = f"{module} (imported by {', '.join(sorted(files)[:3])})"
        if module in OPTIONAL:
            # an optional peer that could not install here is known by its own name
            if not (dists or {_canon(module)}) & extras.get(OPTIONAL[module], set()):
                missing.append(f"{where}: not in the extra [{OPTIONAL[module]}]")
            continue
        if not dists:
            missing.append(f"{where}: not installed here, so no distribution is known for it")
        elif not dists & set(base):
            missing.append(f"{where}: from {sorted(dists)}, none of them in "
                           f"[project] dependencies")
    assert not missing, "undeclared runtime dependencies:\n  " + "\n  ".join(missing)


def test_every_declared_dependency_is_used():
    base, _ = _declared()
    used = set(NOT_IMPORTED)
    for module in _imports():
        used |= _distributions_of(module)
    assert not sorted(set(base) - used), (
        "declared in [project] dependencies but neither imported by src/ftamp nor listed in "
        "NOT_IMPORTED with how it is used")


def test_the_declared_ranges_contain_the_locks_pins():
    if not LOCK.is_file():
        pytest.skip("ftamp does not run from a checkout (no requirements.lock)")
    from packaging.requirements import Requirement

    pins = _lock()
    base, _ = _declared()
    bad = []
    for name, line in sorted(base.items()):
        req = Requirement(line)
        if name not in pins:
            bad.append(f"{line}: not pinned in requirements.lock")
        elif not req.specifier.contains(pins[name], prereleases=True):
            bad.append(f"{line}: the lock pins {pins[name]}")
    assert not bad, "\n".join(bad)


def test_the_viewer_and_umsgpack_are_declared():
    """The two that ``pip install .`` used to leave out (the viewer crashed on ``import
    umsgpack``)."""
    base, _ = _declared()
    assert {"meshcat", "u-msgpack-python", "pillow", "coal"} <= set(base)


# ---------------------------------------------------------------------------------------------
# an optional output that fails does not cost solution.json

@pytest.fixture(scope="module")
def quick_solution():
    from ftamp import api

    sol = api.solve("pick_place", solver="single_plan", trajectory=False, time_limit=60)
    assert sol.solved and sol.keyframes
    return sol


@pytest.fixture
def viewer_breaks(monkeypatch):
    """``write_viewer`` fails as it did in a ``pip install .`` environment."""
    import ftamp.viz.viewer as viewer

    def broken(*a, **k):
        raise ModuleNotFoundError("No module named 'umsgpack'", name="umsgpack")

    monkeypatch.setattr(viewer, "write_viewer", broken)


def test_write_outputs_keeps_solution_json_when_the_viewer_fails(tmp_path, quick_solution,
                                                                viewer_breaks, caplog):
    from ftamp import api

    out = tmp_path / "run"
    with caplog.at_level(logging.WARNING, logger="ftamp.api"), \
            pytest.raises(api.OutputError, match="viewer.html") as info:
        api.write_outputs("pick_place", quick_solution, out, validated=None)
    assert "umsgpack" in str(info.value) and set(info.value.failed) == {"viewer.html"}
    assert info.value.solution is quick_solution and info.value.out == out
    names = {p.name for p in out.iterdir()}
    assert {"solution.json", "summary.txt"} <= names and "viewer.html" not in names
    assert api.load_solution(out / "solution.json").plan == quick_solution.plan
    summary = (out / "summary.txt").read_text()
    assert "viewer.html" in summary and "umsgpack" in summary
    assert any("viewer.html" in r.getMessage() for r in caplog.records
               if r.levelno == logging.WARNING)
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".run.")]


def test_write_outputs_keeps_solution_json_when_the_pictures_fail(tmp_path, quick_solution,
                                                                 monkeypatch):
    from ftamp import api

    def broken(*a, **k):
        raise RuntimeError("the renderer crashed")

    monkeypatch.setattr(api, "render", broken)
    out = tmp_path / "run"
    with pytest.raises(api.OutputError, match="keyframe pictures") as info:
        api.write_outputs("pick_place", quick_solution, out, validated=None)
    assert "the renderer crashed" in str(info.value)
    names = {p.name for p in out.iterdir()}
    assert {"solution.json", "summary.txt", "viewer.html"} <= names
    assert not [n for n in names if n.endswith(".png")]
    assert "the renderer crashed" in (out / "summary.txt").read_text()


def test_the_cli_exits_3_naming_the_failed_output_and_keeps_the_solution(tmp_path, capsys,
                                                                         viewer_breaks):
    from ftamp import api
    from ftamp.cli import EXIT_FAILED, main

    out = tmp_path / "run"
    code = main(["solve", "pick_place", "--solver", "single_plan", "--no-trajectory",
                 "--out", str(out), "-q"])
    err = capsys.readouterr().err
    assert code == EXIT_FAILED, err
    assert "viewer.html" in err and "umsgpack" in err and "solution.json" in err
    assert "internal error" not in err and "Traceback" not in err
    assert api.load_solution(out / "solution.json").status == "solved"


# ---------------------------------------------------------------------------------------------
# the wheel in a fresh virtual environment

def _clean_env() -> dict[str, str]:
    """This environment without PYTHONPATH: with it, pip would take a source tree on it for an
    installed ftamp (the wheel build leaves ``src/ftamp.egg-info`` there) and skip the wheel."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    env["OPENBLAS_NUM_THREADS"] = "1"
    return env


def _run(cmd, **kw) -> subprocess.CompletedProcess:
    cp = subprocess.run([str(c) for c in cmd], capture_output=True, text=True,
                        stdin=subprocess.DEVNULL, env=_clean_env(), **kw)
    assert cp.returncode == 0, f"{' '.join(map(str, cmd))} -> {cp.returncode}\n" \
                               f"{cp.stdout[-3000:]}\n{cp.stderr[-5000:]}"
    return cp


@pytest.mark.slow
def test_the_wheel_installs_and_solves_in_a_fresh_virtualenv(tmp_path):
    """``pip wheel`` → fresh venv (``--system-site-packages`` off) → ``pip install`` the wheel
    with the lock as constraints (pip fetches the declared dependencies, from its cache where
    it can) → ``ftamp solve two_robot_stack --out``: exit 0, the viewer written. Several
    minutes: most of it is pip installing ~40 distributions."""
    if not PYPROJECT.is_file():
        pytest.skip("needs the checkout (pyproject.toml)")
    wheels = tmp_path / "wheels"
    _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", ROOT, "-w", wheels],
         timeout=900)
    (wheel,) = wheels.glob("ftamp-*.whl")
    venv = tmp_path / "venv"
    _run([sys.executable, "-m", "venv", venv], timeout=300)
    py = venv / "bin" / "python"
    _run([py, "-m", "pip", "install", "-q", wheel, "-c", LOCK], timeout=1800)
    # only what the wheel declares is there: nothing of this checkout's environment leaks in
    cp = _run([py, "-c", "import ftamp; print(ftamp.__file__)"], cwd=tmp_path)
    assert cp.stdout.startswith(str(venv)), cp.stdout
    out = tmp_path / "out"
    cp = subprocess.run([venv / "bin" / "ftamp", "solve", "two_robot_stack", "--out", out,
                         "--quiet"], capture_output=True, text=True, cwd=tmp_path,
                        env=_clean_env(), stdin=subprocess.DEVNULL, timeout=600)
    assert cp.returncode == 0, cp.stderr[-5000:]
    assert {"solution.json", "summary.txt", "viewer.html"} <= {p.name for p in out.iterdir()}
