"""The browser viewer: one self-contained HTML file; checked in a real headless Chromium.

The Chromium checks drive the page with the Chrome DevTools protocol (``websocket-client``):
no console errors, no request other than the file itself and inline ``data:`` URIs, a
non-blank screenshot that differs between keyframes (``#t=0`` vs ``#t=1``), and the scrubber
moving the scene and the highlighted plan step. They are skipped, saying why, when Chromium
or ``websocket-client`` is missing (Debian: ``apt-get install chromium``).
"""

from __future__ import annotations

import base64
import io
import json
import re
import shutil
import subprocess
import tempfile
import threading
import time
import urllib.request

import numpy as np
import pytest

from ftamp.benchmarks import problem_path
from ftamp.errors import InputError
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.scene import load_problem
from ftamp.solution import Solution
from ftamp.solvers import SolverConfig, get_solver
from ftamp.viz.viewer import solution_frames, viewer_html, write_viewer

PLAN_STEPS = ("pick B Q B_init", "place B Q red_table")


@pytest.fixture(scope="module")
def problem():
    return load_problem(problem_path("pick_place"))


@pytest.fixture(scope="module")
def solution(problem):
    sol = get_solver("single_plan").solve(domain_from_problem(problem),
                                          SolverConfig(seed=0, waypoints=8),
                                          problem_name=problem.name)
    assert sol.solved, sol.message
    assert tuple(sol.plan) == PLAN_STEPS
    return sol


@pytest.fixture(scope="module")
def page(problem, solution, tmp_path_factory):
    return write_viewer(problem, solution, tmp_path_factory.mktemp("viewer") / "viewer.html")


# ---------------------------------------------------------------------------------------------
# without a browser

def test_frames_follow_keyframes_and_waypoints(problem, solution):
    frames = solution_frames(problem, solution)
    K = len(solution.keyframes) - 1
    W = len(solution.trajectories[0]["Q"])
    assert len(frames) == K + 1 + K * (W - 2)
    assert [f.t for f in frames] == sorted(f.t for f in frames)
    kfs = [f for f in frames if f.keyframe is not None]
    assert [f.keyframe for f in kfs] == list(range(K + 1)) and [f.t for f in kfs] == [0.0, 1.0, 2.0]
    for f in kfs:
        q = next(r.q for r in f.snapshot.robots if r.robot.name == "Q")
        np.testing.assert_allclose(q, solution.keyframes[f.keyframe]["robots"]["Q"])
    only_keyframes = solution_frames(problem, solution, trajectory=False)
    assert len(only_keyframes) == K + 1


def test_held_object_moves_with_the_gripper(problem, solution):
    dom = domain_from_problem(problem)
    ent = dom.world.robots["Q"]
    frames = solution_frames(dom, solution)

    def block(f):
        return next(b.pose for b in f.snapshot.bodies if b.name == "B")

    def grip(f):
        q = next(r.q for r in f.snapshot.robots)
        return ent.model.frame_pose(q, ent.gripper_frame).homogeneous

    phase1 = [f for f in frames if f.step == 1 and f.keyframe is None]
    phase2 = [f for f in frames if f.step == 2 and f.keyframe is None]
    assert phase1 and phase2
    # phase 1 (approach): the block stays where it is
    for f in phase1:
        np.testing.assert_allclose(block(f), block(frames[0]), atol=1e-9)
    # phase 2 (carry): constant pose relative to the gripper, and the block really moves
    rel = [np.linalg.solve(grip(f), block(f)) for f in phase2]
    for r in rel:
        np.testing.assert_allclose(r, rel[0], atol=1e-9)
    assert np.linalg.norm(block(phase2[-1])[:3, 3] - block(phase2[0])[:3, 3]) > 0.05


def test_html_is_self_contained_and_deterministic(problem, solution, page):
    text = page.read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>")
    assert "MeshCat.Viewer" in text                           # the inlined meshcat bundle
    assert not re.search(r"<script[^>]+src=", text)
    assert not re.search(r"<link[^>]+href=", text)
    assert "fetch(" not in text.split("</script>", 1)[1]      # our own code fetches nothing
    assert not re.search(r"(src|href)=[\"']https?:", text)
    for step in PLAN_STEPS:
        assert step in text
    assert viewer_html(problem, solution) == viewer_html(problem, solution)


def test_unsolved_solution_shows_the_initial_scene(problem, tmp_path):
    sol = Solution("pick_place", "single_plan", 0, "timeout", message="no plan in 1 s")
    p = write_viewer(problem, sol, tmp_path / "v.html")
    assert "not solved" in p.read_text()


def test_solution_of_another_problem_is_rejected(solution):
    other = load_problem(problem_path("two_robot_stack"))
    with pytest.raises(InputError, match="keyframes"):
        solution_frames(other, solution)


# ---------------------------------------------------------------------------------------------
# in headless Chromium

def _chromium():
    for n in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        p = shutil.which(n)
        if p:
            return p
    return None


class _Browser:
    """A headless Chromium page driven over the DevTools protocol."""

    def __init__(self, url: str, width: int = 1000, height: int = 700, timeout: float = 60.0):
        import websocket

        self.profile = tempfile.mkdtemp(prefix="ftamp-chromium-")
        args = [_chromium(), "--headless", "--no-sandbox", "--disable-gpu",
                "--disable-background-networking", "--disable-component-update",
                "--no-first-run", "--disable-sync", f"--user-data-dir={self.profile}",
                # WebGL on the CPU (SwiftShader); recent Chromium needs the explicit opt-in
                "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
                "--remote-debugging-port=0", f"--window-size={width},{height}", "about:blank"]
        self.ws = None
        self.proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                     text=True)
        try:
            port = None
            t0 = time.monotonic()
            while time.monotonic() - t0 < timeout:
                line = self.proc.stderr.readline()
                if not line and self.proc.poll() is not None:
                    break
                m = re.search(r"DevTools listening on ws://[^:]+:(\d+)/", line)
                if m:
                    port = int(m.group(1))
                    break
            if port is None:
                raise RuntimeError("chromium did not open its DevTools port")
            threading.Thread(target=lambda: [None for _ in self.proc.stderr], daemon=True).start()
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=10) as r:
                target = next(p for p in json.load(r) if p.get("type") == "page")
            self.ws = websocket.create_connection(target["webSocketDebuggerUrl"],
                                                  timeout=timeout, suppress_origin=True)
            self.n = 0
            self.events: list[dict] = []
            for m in ("Runtime.enable", "Log.enable", "Page.enable", "Network.enable"):
                self.send(m)
            self.send("Page.navigate", url=url)
            self.wait_for("document.body && document.body.dataset.ready === '1'", timeout)
        except BaseException:
            self.close()
            raise

    def send(self, method: str, **params):
        self.n += 1
        mid = self.n
        self.ws.send(json.dumps({"id": mid, "method": method, "params": params}))
        while True:
            msg = json.loads(self.ws.recv())
            if msg.get("id") == mid:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})
            self.events.append(msg)

    def eval(self, expr: str):
        r = self.send("Runtime.evaluate", expression=expr, returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in r:
            raise RuntimeError(f"{expr}: {r['exceptionDetails']}")
        return r["result"].get("value")

    def wait_for(self, expr: str, timeout: float = 30.0) -> None:
        t0 = time.monotonic()
        while time.monotonic() - t0 < timeout:
            try:
                if self.eval(expr):
                    return
            except RuntimeError:
                pass
            time.sleep(0.05)
        raise TimeoutError(expr)

    def screenshot(self) -> np.ndarray:
        from PIL import Image

        self.eval("new Promise(r => requestAnimationFrame(() => requestAnimationFrame(() => r(1))))")
        data = self.send("Page.captureScreenshot", format="png")["data"]
        return np.asarray(Image.open(io.BytesIO(base64.b64decode(data))).convert("RGB"))

    def console_errors(self) -> list[str]:
        out = []
        for e in self.events:
            m, p = e.get("method"), e.get("params", {})
            if m == "Runtime.exceptionThrown":
                out.append(json.dumps(p.get("exceptionDetails", {}))[:400])
            elif m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                out.append(json.dumps(p.get("args", []))[:400])
            elif m == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
                out.append(p["entry"].get("text", "")[:400])
        return out

    def requests(self) -> list[str]:
        return [e["params"]["request"]["url"] for e in self.events
                if e.get("method") == "Network.requestWillBeSent"]

    def close(self) -> None:
        try:
            if self.ws is not None:
                self.ws.close()
        finally:
            if self.proc.poll() is None:
                self.proc.terminate()
                try:
                    self.proc.wait(10)
                except subprocess.TimeoutExpired:
                    self.proc.kill()
                    self.proc.wait(10)
            shutil.rmtree(self.profile, ignore_errors=True)


@pytest.fixture(scope="module")
def browser(page):
    if _chromium() is None:
        pytest.skip("chromium is not installed (Debian: apt-get install chromium)")
    pytest.importorskip("websocket", reason="websocket-client is not installed")
    b = _Browser(page.resolve().as_uri() + "#t=0")
    yield b
    b.close()


def _scene(img: np.ndarray) -> np.ndarray:
    return img[:, : img.shape[1] - 340]          # the 3D pane (the plan list is 320 px wide)


def test_page_loads_offline_without_console_errors(browser):
    assert browser.console_errors() == []
    urls = browser.requests()
    assert urls and all(u.startswith(("file:", "data:")) for u in urls), urls
    assert browser.eval("!!document.querySelector('#meshcat-pane canvas')")
    assert browser.eval("document.querySelectorAll('#plan li').length") == 1 + len(PLAN_STEPS)


def test_screenshots_differ_between_keyframes(browser):
    browser.eval("location.hash = '#t=0'")
    browser.wait_for("document.body.dataset.frame === '0'")
    a = _scene(browser.screenshot()).astype(int)
    assert a.std() > 10.0, "blank scene"
    assert browser.eval("document.querySelector('#plan li.current').textContent").startswith("s0")
    browser.eval("location.hash = '#t=2'")
    browser.wait_for("document.body.dataset.step === '2'")
    b = _scene(browser.screenshot()).astype(int)
    assert np.mean(np.any(np.abs(a - b) > 25, axis=-1)) > 0.002, "keyframes 0 and 2 look the same"
    assert "place" in browser.eval("document.querySelector('#plan li.current').textContent")
    assert browser.console_errors() == []


def test_scrubber_moves_the_scene(browser):
    browser.eval("location.hash = '#frame=0'")
    browser.wait_for("document.body.dataset.frame === '0'")
    a = _scene(browser.screenshot()).astype(int)
    n = browser.eval("window.ftampViewer.frames.length")
    mid = n // 2
    browser.eval(f"(function(){{var s=document.getElementById('scrub'); s.value='{mid}';"
                 "s.dispatchEvent(new Event('input', {bubbles: true})); return 1;})()")
    assert browser.eval("window.ftampViewer.frame()") == mid
    b = _scene(browser.screenshot()).astype(int)
    assert np.mean(np.any(np.abs(a - b) > 25, axis=-1)) > 0.002, "the scrubber did not move it"
    assert browser.eval("document.getElementById('time').textContent").startswith("t = ")
    assert browser.console_errors() == []


def test_play_advances_the_animation(browser):
    browser.eval("window.ftampViewer.setFrame(0); window.ftampViewer.play(); 1")
    browser.wait_for("window.ftampViewer.frame() > 0", timeout=20)
    browser.eval("window.ftampViewer.pause(); 1")
    assert browser.eval("document.getElementById('play').textContent") == "Play"
