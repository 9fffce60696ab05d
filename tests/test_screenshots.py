"""Every page and figure vsim writes, rendered in headless Chromium as a reader opens it.

Each page (a run's report.html, a campaign's summary.html) is opened from its file
by Chromium: it must render, log no console error, and every figure in it must be
drawn, not an empty box (its box on the page is large, and the screenshot's pixels
inside it are not blank). Chromium is not a vsim dependency: ``.ci/run`` installs
Debian's ``chromium`` where it is missing, and these tests skip, saying so, only on
a machine without one.
"""

from __future__ import annotations

import atexit
import json
import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest

from vsim.core.history import Event, TimeHistory
from vsim.outputs.write import write_outputs

CHROMIUM = next((p for p in (os.environ.get("VSIM_CHROMIUM"), shutil.which("chromium"),
                             shutil.which("chromium-browser"), shutil.which("google-chrome"))
                 if p), None)
#: Chromium's own temporary files (an ``org.chromium.Chromium.*`` folder, left in /tmp by
#: every session) go in a folder of this process's, removed as it ends. Not the test's
#: folder: its singleton socket's path must stay under the 108 bytes a socket's may have.
_CHROMIUM_TMP = tempfile.mkdtemp(prefix="vsim-chromium-")
atexit.register(shutil.rmtree, _CHROMIUM_TMP, ignore_errors=True)
CHROMIUM_ENV = {**os.environ, "TMPDIR": _CHROMIUM_TMP}
needs_chromium = pytest.mark.skipif(
    CHROMIUM is None, reason="no chromium on this machine (.ci/run installs Debian's chromium; "
    "or set VSIM_CHROMIUM to a Chrome or Chromium binary)")
# each page is two Chromium starts (about 2-4 s each): end to end, so the slow lane; the
# figures' content is checked in the fast lane by tests/test_report.py and test_summary.py
pytestmark = [needs_chromium, pytest.mark.slow]

#: Page width Chromium lays the pages out at, px (a laptop's window).
WIDTH_PX = 1280
#: What the page's script reports: console errors and uncaught errors (resource loads
#: too), the page's height, and each figure's box and what is drawn in it.
_PROBE = """<script>
window.__vsimErrors = [];
window.addEventListener('error', function (e) {
  window.__vsimErrors.push('error: ' + (e.message || (e.target && (e.target.src || e.target.href))
                           || 'resource'));
}, true);
(function () { var err = console.error; console.error = function () {
  window.__vsimErrors.push('console.error: ' + Array.prototype.join.call(arguments, ' '));
  return err.apply(console, arguments); }; })();
window.addEventListener('load', function () {
  var figs = Array.prototype.map.call(document.querySelectorAll('.figure'), function (f) {
    var r = f.getBoundingClientRect(), svg = f.querySelector('svg');
    var paths = svg ? svg.querySelectorAll('path').length : 0;
    var texts = svg ? svg.querySelectorAll('text').length : 0;
    return {label: f.getAttribute('aria-label'), x: r.left + window.scrollX,
            y: r.top + window.scrollY, w: r.width, h: r.height, paths: paths, texts: texts};
  });
  var pre = document.createElement('pre');
  pre.id = 'vsim-probe';
  pre.textContent = JSON.stringify({errors: window.__vsimErrors, figures: figs,
    height: document.documentElement.scrollHeight, width: document.documentElement.scrollWidth,
    title: document.title});
  document.body.appendChild(pre);
});
</script>"""


def _chromium(args: list[str], profile: Path) -> subprocess.CompletedProcess[str]:
    """Chromium headless, quiet and offline, with a profile of its own."""
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
           "--no-first-run", "--disable-background-networking", "--disable-component-update",
           "--disable-sync", "--hide-scrollbars", f"--user-data-dir={profile}",
           "--enable-logging=stderr", "--v=0", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=180, check=False,
                          env=CHROMIUM_ENV)


def render(page: Path, tmp_path: Path) -> tuple[dict, np.ndarray, str]:
    """The page's probe (:data:`_PROBE`), its screenshot as an RGB array, Chromium's log.

    The probe goes into a copy beside the page (so its relative links still resolve).
    """
    from PIL import Image

    text = page.read_text()
    probed = page.with_name(f".probed-{page.name}")
    probed.write_text(text.replace("<head>", "<head>" + _PROBE, 1))
    profile = tmp_path / "chromium-profile"
    try:
        # laid out at the screenshot's width, so the figures' boxes are where it shows them
        dom = _chromium(["--dump-dom", f"--window-size={WIDTH_PX},1000", probed.as_uri()],
                        profile)
        match = re.search(r"<pre id=\"vsim-probe\">(.*?)</pre>", dom.stdout, re.S)
        assert match, f"the page did not load: {dom.stderr[-2000:]}"
        import html as html_lib

        probe = json.loads(html_lib.unescape(match.group(1)))
        height = min(int(probe["height"]) + 20, 30000)
        shot = tmp_path / f"{page.stem}.png"
        run = _chromium([f"--screenshot={shot}", f"--window-size={WIDTH_PX},{height}",
                         probed.as_uri()], profile)
        assert shot.is_file(), f"no screenshot: {run.stderr[-2000:]}"
        pixels = np.asarray(Image.open(shot).convert("RGB"))
    finally:
        probed.unlink(missing_ok=True)
    return probe, pixels, dom.stderr + run.stderr


def console_errors(probe: dict, log: str) -> list[str]:
    """The page's errors: its script's, and Chromium's log of the page's console."""
    logged = [ln for ln in log.splitlines() if "CONSOLE" in ln and ("rror" in ln or
                                                                   "Uncaught" in ln)]
    return list(probe["errors"]) + logged


def check_page(page: Path, tmp_path: Path, n_figures: int) -> dict:
    """A page renders, logs no error, fits its width, and each of its figures is drawn."""
    probe, pixels, log = render(page, tmp_path)
    assert not console_errors(probe, log)
    assert probe["width"] <= WIDTH_PX  # a wide table scrolls in its own box
    assert pixels.shape[0] > 200 and pixels.std() > 10  # rendered: not one flat colour
    figures = probe["figures"]
    assert len(figures) == n_figures, [f["label"] for f in figures]
    for f in figures:
        assert f["w"] > 300 and f["h"] > 150, f  # a figure's box, not an empty div
        assert f["paths"] > 20 and f["texts"] > 5, f  # axes, traces and labels in its SVG
        box = pixels[int(f["y"]) + 2:int(f["y"] + f["h"]) - 2,
                     int(f["x"]) + 2:int(f["x"] + f["w"]) - 2]
        inked = (box.min(axis=2) < 200).mean()  # pixels clearly darker than the page
        assert inked > 0.01, (f["label"], inked)  # drawn, not a blank box
    return probe


def _long_run(duration_s: float = 120.0) -> TimeHistory:
    """A run with every followed quantity, longitudinal and lateral, the VSS let go
    before the end (so the shading, the clipped error and the zooms are drawn)."""
    t = np.arange(0.0, duration_s, 1.0 / 30.0)
    sig: dict[str, np.ndarray] = {}
    for i, q in enumerate(("theta_deg", "q_deg_s", "alpha_deg", "gamma_deg", "h_dot_fps",
                           "n_z_g", "vt_fps", "beta_deg", "p_deg_s", "r_deg_s", "phi_deg")):
        model = (1.0 + i) * np.sin(0.1 * (i + 1) * t)
        sig[f"model/{q}"] = model
        sig[f"host/{q}"] = model - 0.05 * np.sin(1.3 * t + i)
        sig[f"error/{q}"] = sig[f"model/{q}"] - sig[f"host/{q}"]
    sig["vss/engaged"] = (t < 0.9 * duration_s).astype(float)
    for s in ("elevator", "aileron", "rudder"):
        sig[f"surfaces/{s}_cmd_deg"] = -2.0 + np.sin(0.5 * t)
        sig[f"surfaces/{s}_deg"] = -2.0 + np.sin(0.5 * t - 0.1)
    sig["pilot/stick_in"] = 0.3 * np.sin(0.2 * t)
    meta = {"scenario": "scenarios/long_run.toml", "long": "F", "lat": "T", "aircraft": "B26",
            "duration_s": duration_s, "engage_s": 0.0}
    events = [Event(0.0, "engage", "VSS engaged"),
              Event(0.9 * duration_s, "disengage", "safety pilot: bank 45 deg")]
    return TimeHistory(t, sig, events, meta)


def test_a_long_runs_report_renders_with_every_figure_drawn(tmp_path):
    write_outputs(_long_run(), tmp_path, recording=False)
    probe = check_page(tmp_path / "report.html", tmp_path, n_figures=4)
    assert probe["title"] == "vsim report: long_run"


def test_the_ils_approach_report_renders_with_every_figure_drawn(tmp_path,
                                                                 ils_standard_linear):
    write_outputs(ils_standard_linear, tmp_path, recording=False)
    labels = [f["label"] for f in check_page(tmp_path / "report.html", tmp_path, 5)["figures"]]
    assert labels == ["Pitch following", "Responses not followed (Fig. 11)",
                      "Lateral-directional responses", "ILS approach", "Control activity"]


def test_a_campaign_summary_renders_with_its_figure_drawn(tmp_path):
    import sys

    sys.path.insert(0, str(Path(__file__).parent))
    from test_summary import following_outcome, programme

    from vsim.campaign.summary import write_summary

    runs = programme()
    for o in runs:
        o.metrics.update(gs_dev_max_dots=0.5, loc_dev_max_dots=0.4, touchdown_sink_fps=4.0,
                         disengaged_before_flare=False, phase_reached="touchdown",
                         stick_force_rms_lb=3.0 + o.metrics["gs_dev_rms_dots"],
                         wheel_force_rms_lb=2.0 + o.metrics["loc_dev_rms_dots"])
    (tmp_path / "ils").mkdir()
    write_summary(runs, tmp_path / "ils")
    check_page(tmp_path / "ils" / "summary.html", tmp_path, n_figures=1)
    runs = [following_outcome(lo, "C5A", "long_step_case5.toml", e)
            for lo, e in (("D", 0.1), ("J", 0.3), ("BASE", 0.05))]
    runs += [following_outcome("BASE", la, "lat_fig15_17_aileron.toml", e)
             for la, e in (("N", 0.9), ("T", 0.3))]
    (tmp_path / "following").mkdir()
    write_summary(runs, tmp_path / "following")
    check_page(tmp_path / "following" / "summary.html", tmp_path, n_figures=1)


def test_a_page_with_a_script_error_or_a_blank_figure_fails_the_check(tmp_path):
    """The check can fail: a console error, and a figure box with nothing drawn in it."""
    write_outputs(_long_run(), tmp_path, recording=False)
    page = tmp_path / "report.html"
    text = page.read_text()
    broken = tmp_path / "broken.html"
    broken.write_text(text.replace("</body>", "<script>console.error('boom')</script></body>"))
    probe, _, log = render(broken, tmp_path)
    assert any("boom" in e for e in console_errors(probe, log))
    # every trace and label removed from the first figure: its box stays, blank
    first = text.index("<div class='figure'")
    end = text.index("</svg>", first)
    svg = text[first:end]
    blank = re.sub(r"<(path|text|use)\b[^>]*/>|<text\b.*?</text>", "", svg, flags=re.S)
    (tmp_path / "blank.html").write_text(text[:first] + blank + text[end:])
    with pytest.raises(AssertionError):
        check_page(tmp_path / "blank.html", tmp_path, n_figures=4)


# --- the recording in a real Rerun web Viewer -------------------------------------------
#: Chromium's software WebGL (SwiftShader through ANGLE): the Viewer's wgpu takes its GL
#: backend there, with no GPU and no display (CI's case); WebGPU finds no adapter headless.
SOFTWARE_GL = ("--use-gl=angle", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
               "--enable-webgl", "--ignore-gpu-blocklist")
#: The Viewer's window, px (a laptop's screen).
VIEWER_PX = (1600, 1000)
#: Bounds on the Viewer's start, its wasm load and the recording's arrival, s (40-110 s
#: here, with four other engineers' jobs on two cores); past them the test stops Chromium.
VIEWER_START_S, VIEWER_LOAD_S = 30.0, 240.0


def _rerun_binary() -> Path | None:
    """The rerun-sdk wheel's ``rerun`` executable itself (``bin/rerun`` is a Python shim
    whose child would outlive a kill of the shim)."""
    try:
        import rerun_cli
    except ImportError:
        return None
    exe = Path(rerun_cli.__file__).with_name("rerun")
    return exe if exe.is_file() else None


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _serve_web_viewer(rrd: Path | None, log: Path) -> tuple[subprocess.Popen, str]:
    """``rerun --serve-web [rrd]`` on free ports; the process and the Viewer's address.

    Skips (naming why) when the wheel has no executable or it never says it is hosting."""
    import time
    from urllib.parse import quote

    exe = _rerun_binary()
    if exe is None:
        pytest.skip("the rerun-sdk wheel has no rerun executable (rerun_cli) to serve the "
                    "web Viewer")
    web, grpc = _free_port(), _free_port()
    out = log.open("w")
    proc = subprocess.Popen([str(exe), "--serve-web", "--web-viewer-port", str(web), "--port",
                             str(grpc), *([str(rrd)] if rrd else [])], stdout=out,
                            stderr=subprocess.STDOUT, env={**os.environ, "RUST_LOG": "info"})
    deadline = time.monotonic() + VIEWER_START_S
    while "Hosting a web-viewer" not in log.read_text() and time.monotonic() < deadline:
        if proc.poll() is not None:
            break
        time.sleep(0.2)
    if "Hosting a web-viewer" not in log.read_text():
        _stop(proc)
        pytest.skip(f"rerun --serve-web did not start: {log.read_text()[-500:]}")
    relay = quote(f"rerun+http://127.0.0.1:{grpc}/relay", safe="")
    return proc, f"http://127.0.0.1:{web}/?url={relay}"


def _stop(proc: subprocess.Popen) -> None:
    proc.terminate()
    try:
        proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(timeout=10)


class _Cdp:
    """Chromium driven through the DevTools protocol on a pipe (``--remote-debugging-pipe``:
    file descriptors 3 and 4, NUL-ended JSON), so no websocket library is needed."""

    def __init__(self, profile: Path) -> None:
        to_child_r, self._to_child = os.pipe()
        self._from_child, from_child_w = os.pipe()

        def wire() -> None:  # in the child: the pipe ends Chromium expects, as 3 and 4
            # copied first: an end that already is 3 or 4 must still lose its close-on-exec
            ends = os.dup(to_child_r), os.dup(from_child_w)
            os.dup2(ends[0], 3)
            os.dup2(ends[1], 4)

        w, h = VIEWER_PX
        self.proc = subprocess.Popen(
            [CHROMIUM, "--headless", "--no-sandbox", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             "--hide-scrollbars", f"--user-data-dir={profile}", "--remote-debugging-pipe",
             f"--window-size={w},{h}", *SOFTWARE_GL, "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, preexec_fn=wire,
            close_fds=False, env=CHROMIUM_ENV)
        os.close(to_child_r)
        os.close(from_child_w)
        self._buf, self._n, self.console = b"", 0, []
        self.session: str | None = None

    def call(self, method: str, timeout_s: float = 30.0, **params: object) -> dict:
        """Send one command (to the page's session once attached); its result."""
        import select
        import time

        self._n += 1
        msg = {"id": self._n, "method": method, "params": params}
        if self.session:
            msg["sessionId"] = self.session
        os.write(self._to_child, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout_s
        while True:
            while b"\0" not in self._buf:
                left = deadline - time.monotonic()
                if left <= 0 or not select.select([self._from_child], [], [], left)[0]:
                    raise TimeoutError(f"Chromium did not answer {method} in {timeout_s} s")
                chunk = os.read(self._from_child, 1 << 20)
                if not chunk:
                    raise RuntimeError(f"Chromium closed the pipe during {method}")
                self._buf += chunk
            raw, self._buf = self._buf.split(b"\0", 1)
            reply = json.loads(raw)
            if reply.get("id") == self._n:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self._note(reply)

    def _note(self, event: dict) -> None:
        """Keep the page's console errors and uncaught exceptions."""
        params = event.get("params", {})
        if event.get("method") == "Runtime.consoleAPICalled" and params.get("type") == "error":
            self.console.append(" ".join(str(a.get("value", a.get("description", "")))
                                         for a in params.get("args", [])))
        elif event.get("method") == "Runtime.exceptionThrown":
            self.console.append(str(params.get("exceptionDetails", {}).get("text")))

    def open(self, url: str) -> None:
        """A page at the Viewer's size, navigated to ``url``."""
        # the page Chromium opened (a created one is a background tab: never painted)
        pages = [t for t in self.call("Target.getTargets")["targetInfos"] if t["type"] == "page"]
        target = pages[0]["targetId"]
        self.session = self.call("Target.attachToTarget", targetId=target,
                                 flatten=True)["sessionId"]
        self.call("Runtime.enable")
        self.call("Page.enable")
        self.call("Page.bringToFront")
        w, h = VIEWER_PX
        self.call("Emulation.setDeviceMetricsOverride", width=w, height=h,
                  deviceScaleFactor=1, mobile=False)
        self.call("Page.navigate", url=url)

    def screenshot(self) -> np.ndarray:
        """The page as an RGB array."""
        import base64
        import io

        from PIL import Image

        shot = self.call("Page.captureScreenshot", timeout_s=60.0, format="png")
        data = base64.b64decode(shot["data"])
        return np.asarray(Image.open(io.BytesIO(data)).convert("RGB"))

    def close(self) -> None:
        for fd in (self._to_child, self._from_child):
            os.close(fd)
        _stop(self.proc)


#: Where the Viewer draws its views at :data:`VIEWER_PX` (left of the selection panel,
#: right of the blueprint tree, between the tab bar and the time panel), px: x0, x1, y0, y1.
VIEWS_BOX = (200, 1300, 60, 850)


def series_pixels(pixels: np.ndarray, color: tuple[int, int, int], tol: int = 30) -> int:
    """How many pixels in :data:`VIEWS_BOX` are within ``tol`` of a series colour: a
    plotted line, not the Viewer's own chrome (its greys, its selection blue)."""
    x0, x1, y0, y1 = VIEWS_BOX
    box = pixels[y0:y1, x0:x1].astype(int)
    return int((np.abs(box - np.array(color)).max(axis=2) < tol).sum())


def _viewer_drew(pixels: np.ndarray) -> bool:
    """The opening tab's pitch views are drawn: the model's and the host's colours in
    hundreds of pixels each (a 1,000-pixel-wide view's line is thousands)."""
    from vsim.outputs.recording_layout import GROUP_COLORS

    return all(series_pixels(pixels, GROUP_COLORS[g]) > 200 for g in ("model", "host"))


def test_the_series_check_fails_on_a_blank_or_one_colour_frame():
    from vsim.outputs.recording_layout import GROUP_COLORS

    w, h = VIEWER_PX
    frame = np.full((h, w, 3), 250, np.uint8)
    assert not _viewer_drew(frame)
    frame[400:403, 300:1200] = GROUP_COLORS["host"]  # a host line, no model line
    assert not _viewer_drew(frame)
    frame[500:503, 300:1200] = GROUP_COLORS["model"]
    assert _viewer_drew(frame)


def test_a_recording_opens_in_the_rerun_web_viewer_with_its_views_drawn(tmp_path):
    """The recording served by ``rerun --serve-web`` and opened in headless Chromium on
    software WebGL: within :data:`VIEWER_LOAD_S` its opening tab draws the model's and
    the host's theta, and the page logs no panic. Skips, saying why, when the Viewer
    cannot get a WebGL context here."""
    import time

    from PIL import Image

    from vsim.outputs.recording import write_recording

    rrd = write_recording(_long_run(30.0), tmp_path)
    server, url = _serve_web_viewer(rrd, tmp_path / "rerun-serve.log")
    cdp, pixels = None, np.zeros((1, 1, 3), np.uint8)
    try:
        cdp = _Cdp(tmp_path / "chromium-profile")
        cdp.open(url)
        deadline = time.monotonic() + VIEWER_LOAD_S
        while time.monotonic() < deadline:
            time.sleep(3.0)
            pixels = cdp.screenshot()
            if _viewer_drew(pixels):
                break
        console = list(cdp.console)
    finally:
        if cdp is not None:
            cdp.close()
        _stop(server)
    Image.fromarray(pixels).save(tmp_path / "viewer.png")  # for a look when it fails
    no_gl = [c for c in console if "WebGL" in c or "adapter" in c.lower()]
    if not _viewer_drew(pixels) and no_gl:
        pytest.skip(f"the Rerun web Viewer got no WebGL context here: {no_gl[:3]}")
    assert _viewer_drew(pixels), (tmp_path / "viewer.png", console[-5:])
    assert not [c for c in console if "panicked" in c], console
