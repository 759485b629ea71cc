"""The live viewer (issue 16): the session's physics and refusals, the server's threads and sessions,
the command, and the page in headless Chromium (the Stepper it drives: tests/test_stepper.py)."""

from __future__ import annotations

import base64
import http.client
import io
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import tyre_ring as tr
from tyre_ring.live import LiveServer, LiveSession
from tyre_ring.live.server import TOKEN_HEADER
from tyre_ring.live.session import order_amplitudes

PRESET = "pirelli-175-70-r13"


@pytest.fixture(scope="module")
def tyre() -> tr.Tyre:
    return tr.Tyre.preset(PRESET)


# ---- a viewer's session -------------------------------------------------------------------------
def _roll(session: LiveSession, frames: int) -> dict[str, Any]:
    for _ in range(frames):
        session.advance(0.1)
    return session.frame()


@pytest.mark.parametrize("speed_kmh", [150.0, 230.0])
def test_a_rolling_session_finds_the_standing_wave_steady_wave_predicts(
    tyre: tr.Tyre, speed_kmh: float
) -> None:
    session = LiveSession(tyre)
    session.apply([{"action": "time_scale", "scale": 1.0}, {"action": "speed", "kmh": speed_kmh}])
    frame = _roll(session, 6)  # 0.6 s: the ramps and the start transient have died out
    wave = tr.steady_wave(tyre, speed_kmh / 3.6)
    assert frame["wave"]["standing"] == wave.standing_wave
    if wave.standing_wave:
        assert frame["wave"]["dominant_order"] == wave.dominant_order
    # the stepped state is the frequency domain's wave, order by order
    got = order_amplitudes(np.array(frame["x_m"]))[2:10]
    assert np.allclose(got, wave.order_amplitude[2:10], rtol=0.05, atol=0.02 * wave.amplitude)


def test_a_session_refuses_bad_commands_and_keeps_running(tyre: tr.Tyre) -> None:
    session = LiveSession(tyre)
    bad = [
        {"action": "param", "name": "s_f_scale", "value": -1},
        {"action": "param", "name": "s_f_scale", "value": "NaN"},
        {"action": "param", "name": "mass", "value": 2},
        {"action": "hit", "element": 999},
        {"action": "hit", "element": True},
        {"action": "mode", "order": 99},
        {"action": "speed", "kmh": -5},
        {"action": "time_scale", "scale": 100},
        {"action": "launch"},
        "hit",
    ]
    session.apply(bad)
    session.advance(0.05)
    frame = session.frame()
    assert len(frame["messages"]) == len(bad)
    assert all(m["level"] == "error" and m["text"].startswith("refused") for m in frame["messages"])
    assert frame["t_s"] > 0 and session.controls == type(session.controls)()
    with pytest.raises(tr.InvalidParameterError):
        session.advance(math.nan)


def test_a_blow_up_after_a_slider_change_resets_with_a_message(tyre: tr.Tyre) -> None:
    coarse = 0.8 * tyre.stability_limit()  # stable for the tyre, not for a stiffer one
    session = LiveSession(tyre, dt=coarse, allow_unstable=True)
    session.apply([{"action": "time_scale", "scale": 1.0}, {"action": "hit", "element": 0}])
    session.advance(0.1)
    assert not session.frame()["messages"]
    session.apply([{"action": "param", "name": "s_n_scale", "value": 2}])
    for _ in range(20):
        session.advance(0.1)
        frame = session.frame()
        if frame["messages"]:
            break
    assert "blew up" in frame["messages"][-1]["text"]
    assert not np.any(frame["x_m"])
    session.apply([{"action": "hit", "element": 0}])
    session.advance(0.001)  # it runs on (and would blow up again: the step is kept, as asked)
    # a guarded session takes the stiffer tyre's safe step instead
    safe = LiveSession(tyre, dt=coarse)
    safe.apply([{"action": "param", "name": "s_n_scale", "value": 2}])
    assert safe.stepper.dt < coarse
    assert safe.frame()["messages"][0]["level"] == "info"


# ---- the server ---------------------------------------------------------------------------------
@pytest.fixture
def server(tyre: tr.Tyre) -> Iterator[LiveServer]:
    srv = LiveServer(("127.0.0.1", 0), tyre, idle_s=60.0)
    thread = threading.Thread(target=srv.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True)
    thread.start()
    yield srv
    srv.shutdown()
    srv.server_close()
    thread.join(timeout=5)


def _post(srv: LiveServer, path: str, body: object) -> tuple[int, dict[str, Any]]:
    """A POST as the page sends it: with the server's token (the page reads it from its meta tag)."""
    data = body if isinstance(body, bytes) else json.dumps(body).encode()
    request = urllib.request.Request(
        srv.url + path.lstrip("/"), data=data, method="POST", headers={TOKEN_HEADER: srv.token}
    )
    try:
        with urllib.request.urlopen(request, timeout=10) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read())


def _wait(condition: Callable[[], bool], tries: int = 100) -> bool:
    for _ in range(tries):
        if condition():
            return True
        time.sleep(0.02)
    return condition()


def test_the_server_binds_loopback_and_answers_bad_requests(server: LiveServer) -> None:
    assert server.server_address[0] == "127.0.0.1"
    with urllib.request.urlopen(server.url, timeout=10) as r:
        assert b"tyre-ring live" in r.read()
    assert _post(server, "/api/frame", {"session": "nope"})[0] == 404
    status, body = _post(server, "/api/frame", b"{not json")
    assert status == 400 and "JSON" in body["error"]
    assert _post(server, "/api/frame", b"[1, 2]")[0] == 400
    assert _post(server, "/api/teleport", {})[0] == 404


def _raw(
    srv: LiveServer, method: str, path: str, headers: dict[str, str], body: bytes | None = None
) -> tuple[int, str]:
    """A request with exactly these headers (Host included), to the server on loopback."""
    conn = http.client.HTTPConnection("127.0.0.1", srv.server_address[1], timeout=10)
    try:
        conn.putrequest(method, path, skip_host=True, skip_accept_encoding=True)
        for name, value in {**headers, "Content-Length": str(len(body or b""))}.items():
            conn.putheader(name, value)
        conn.endheaders(body)
        r = conn.getresponse()
        return r.status, r.read().decode()
    finally:
        conn.close()


def test_the_server_answers_its_own_origin_only(
    server: LiveServer, capfd: pytest.CaptureFixture[str]
) -> None:
    port = server.server_address[1]
    own = f"127.0.0.1:{port}"
    page = _raw(server, "GET", "/", {"Host": own})
    assert page[0] == 200 and f'content="{server.token}"' in page[1]  # the page holds the token
    for name in ("localhost", "127.0.0.1", "[::1]", "LOCALHOST"):
        assert _raw(server, "GET", "/api/status", {"Host": f"{name}:{port}"})[0] == 200, name
    capfd.readouterr()
    # DNS rebinding: a foreign name that resolves here is refused, page and API alike
    for path in ("/", "/live.js", "/api/status"):
        status, body = _raw(server, "GET", path, {"Host": f"attacker.example:{port}"})
        assert status == 403 and "attacker.example" in body and "--allow-host" in body
    assert _raw(server, "GET", "/", {})[0] == 403  # no Host at all
    forged = {"Host": own, "Content-Type": "text/plain"}
    json_body = b"{}"
    # a cross-origin form or fetch (text/plain needs no preflight): refused by its Origin, token or not
    for origin in ("http://attacker.example", "null", f"http://localhost:{port}", f"https://{own}"):
        for token in ({}, {TOKEN_HEADER: server.token}):
            headers = {**forged, "Origin": origin, **token}
            assert _raw(server, "POST", "/api/session", headers, json_body)[0] == 403, headers
    # no Origin (a non-browser client, or an old browser's form): the token decides
    assert _raw(server, "POST", "/api/session", forged, json_body)[0] == 403
    assert _raw(server, "POST", "/api/session", {**forged, TOKEN_HEADER: "guess"}, json_body)[0] == 403
    assert (
        _raw(server, "POST", "/api/session", {**forged, "Host": "evil.test", TOKEN_HEADER: server.token})[0]
        == 403
    )
    assert len(server.sessions) == 0  # nothing refused opened a session
    err = capfd.readouterr().err
    assert err.count("tyre-ring live: refused ") == 4 + 8 + 3 and "attacker.example" in err
    # the page's own requests: same Origin and the token
    good = {**forged, "Origin": f"http://{own}", TOKEN_HEADER: server.token}
    status, body = _raw(server, "POST", "/api/session", good, json_body)
    assert status == 200 and json.loads(body)["session"] in server.sessions
    assert (
        _raw(
            server,
            "POST",
            "/api/session",
            {**good, "Origin": f"http://LOCALHOST:{port}", "Host": f"localhost:{port}"},
            json_body,
        )[0]
        == 200
    )
    assert capfd.readouterr().err == ""


def test_allow_host_adds_a_name(tyre: tr.Tyre) -> None:
    srv = LiveServer(("127.0.0.1", 0), tyre, allow_hosts=["Ring.Local"])
    thread = threading.Thread(target=srv.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True)
    thread.start()
    try:
        host = f"ring.local:{srv.server_address[1]}"
        assert _raw(srv, "GET", "/", {"Host": host})[0] == 200
        headers = {"Host": host, "Origin": f"http://{host}", TOKEN_HEADER: srv.token}
        assert _raw(srv, "POST", "/api/session", headers, b"{}")[0] == 200
        assert _raw(srv, "GET", "/", {"Host": "other.local"})[0] == 403
    finally:
        srv.shutdown()
        srv.server_close()
        thread.join(timeout=5)


def test_twenty_viewers_come_and_go_without_leaking(server: LiveServer) -> None:
    def rss_kib() -> int:
        return int(Path("/proc/self/statm").read_text().split()[1]) * os.sysconf("SC_PAGE_SIZE") // 1024

    threads = threading.active_count()
    sizes = []
    for _ in range(3):
        for _ in range(20):
            status, first = _post(server, "/api/session", {})
            assert status == 200
            key = first["session"]
            for _ in range(3):
                status, frame = _post(server, "/api/frame", {"session": key, "wall_s": 0.02, "commands": []})
                assert status == 200 and len(frame["x_m"]) == 72
            _post(server, "/api/close", {"session": key})
        assert _wait(lambda: threading.active_count() <= threads)
        assert len(server.sessions) == 0
        sizes.append(rss_kib())
    assert sizes[2] - sizes[1] < 8 * 1024  # KiB: a leak of a session a viewer would show here
    # sessions nobody closes expire
    server.idle_s = 0.05
    for _ in range(5):
        _post(server, "/api/session", {})
    assert _wait(lambda: server.session("any") is None and len(server.sessions) == 0)


def _start_cli(*args: str) -> tuple[subprocess.Popen[str], str]:
    # the package the tests run against (the installed wheel in CI), not the source tree
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "tyre_ring", "live", "--port", "0", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    assert proc.stdout is not None
    line = proc.stdout.readline()
    if "http://" not in line:
        proc.kill()
        _, err = proc.communicate()  # waits and closes the pipes: no process or file left behind
        raise AssertionError(f"tyre-ring live did not print its URL: {line!r} {err}")
    return proc, line.split()[2]


def _stop(proc: subprocess.Popen[str]) -> tuple[int, str]:
    """Ctrl-C, then wait (bounded) and read what is left; the pipes are closed after."""
    proc.send_signal(signal.SIGINT)
    try:
        _, err = proc.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        _, err = proc.communicate()
    return proc.returncode, err


def test_the_command_serves_and_stops_on_ctrl_c() -> None:
    proc, url = _start_cli()
    with urllib.request.urlopen(url, timeout=10) as r:
        assert r.status == 200
    started = time.monotonic()
    code, _ = _stop(proc)
    print(f"stopped {time.monotonic() - started:.3f} s after Ctrl-C")
    assert code == 0 and url.startswith("http://127.0.0.1:")
    proc, url = _start_cli("--host", "127.0.0.2")
    code, err = _stop(proc)
    assert url.startswith("http://127.0.0.2:") and "warning" in err and code == 0


# ---- the page in headless Chromium ----------------------------------------------------------------
class Chromium:
    """Headless Chromium driven over the DevTools protocol on a pipe (no network, no driver)."""

    #: the server whose page it shows (set by the fixture)
    server: LiveServer | None = None

    def __init__(self, binary: str, width: int = 1200, height: int = 760) -> None:
        theirs_in, self._to_browser = os.pipe()
        self._from_browser, theirs_out = os.pipe()

        def plug() -> None:
            # the browser reads commands on fd 3 and writes answers on fd 4
            # (through fds no pipe end can hold, so neither dup2 overwrites the other's source)
            os.dup2(os.dup2(theirs_in, 200), 3)
            os.dup2(os.dup2(theirs_out, 201), 4)

        self.proc = subprocess.Popen(
            [binary, "--headless", "--no-sandbox", "--disable-gpu", "--remote-debugging-pipe",
             "--no-first-run", "--hide-scrollbars", f"--window-size={width},{height}", "about:blank"],
            pass_fds=(3, 4), stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            preexec_fn=plug,
        )  # fmt: skip
        os.close(theirs_in)
        os.close(theirs_out)
        self._id = 0
        self._buffer = b""
        self.session = ""
        target = self.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        self.session = self.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]

    def call(self, method: str, params: dict[str, Any] | None = None) -> dict[str, Any]:
        self._id += 1
        message: dict[str, Any] = {"id": self._id, "method": method, "params": params or {}}
        if self.session:
            message["sessionId"] = self.session
        os.write(self._to_browser, json.dumps(message).encode() + b"\0")
        while True:
            while b"\0" not in self._buffer:
                chunk = os.read(self._from_browser, 1 << 16)
                if not chunk:
                    raise RuntimeError("Chromium closed the pipe")
                self._buffer += chunk
            raw, self._buffer = self._buffer.split(b"\0", 1)
            answer = json.loads(raw)
            if answer.get("id") == self._id:
                if "error" in answer:
                    raise RuntimeError(f"{method}: {answer['error']}")
                result: dict[str, Any] = answer["result"]
                return result

    def js(self, expression: str) -> Any:
        result = self.call(
            "Runtime.evaluate", {"expression": expression, "returnByValue": True, "awaitPromise": True}
        )
        if "exceptionDetails" in result:
            raise RuntimeError(f"{expression}: {result['exceptionDetails']}")
        return result["result"].get("value")

    def until(self, expression: str, tries: int = 300) -> Any:
        """Wait (at most tries × 20 ms) for a JS expression to be truthy; return its value."""
        for _ in range(tries):
            value = self.js(expression)
            if value:
                return value
            time.sleep(0.02)
        raise AssertionError(f"never true: {expression}")

    def screenshot(self, path: Path) -> Path:
        data = self.call("Page.captureScreenshot", {"format": "png"})["data"]
        path.write_bytes(base64.b64decode(data))
        return path

    def close(self) -> None:
        self.proc.terminate()
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        os.close(self._from_browser)
        os.close(self._to_browser)


@pytest.fixture(scope="module")
def page(tyre: tr.Tyre) -> Iterator[Chromium]:
    binary = next((shutil.which(n) for n in ("chromium", "chromium-browser") if shutil.which(n)), None)
    if binary is None:
        pytest.skip("no Chromium on the PATH (scripts/test installs it when run as root with apt-get)")
    srv = LiveServer(("127.0.0.1", 0), tyre)
    thread = threading.Thread(target=srv.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True)
    thread.start()
    browser = Chromium(binary)
    browser.server = srv
    try:
        browser.call("Page.enable")
        browser.call("Page.navigate", {"url": srv.url})
        browser.until("window.tyreRingLive && window.tyreRingLive.frames > 2")
        yield browser
    finally:
        browser.close()
        srv.shutdown()
        srv.server_close()


def _non_blank(png: Path) -> tuple[float, float]:
    from PIL import Image

    with Image.open(io.BytesIO(png.read_bytes())) as im:
        grey = np.asarray(im.convert("L"), dtype=np.float64)
    return float(np.mean(grey < 200)), float(grey.std())


def test_the_page_times_a_hit_as_the_kernel_does(page: Chromium, tyre: tr.Tyre, tmp_path: Path) -> None:
    hook = "window.tyreRingLive"
    page.js(f"{hook}.setTimeScale(0.1)")
    page.until(f"{hook}.lastFrame.time_scale === 0.1")
    still = page.js(f"{hook}.lastFrame.x_m")
    page.js(f"{hook}.hit(18)")
    page.until(f"{hook}.lastFrame.front !== null")
    shapes = [page.until(f"{hook}.lastFrame.front && {hook}.lastFrame.x_m")]
    first = page.js(f"{hook}.frames")
    page.until(f"{hook}.frames > {first + 2}")
    shapes.append(page.js(f"{hook}.lastFrame.x_m"))
    assert not np.any(still) and np.any(shapes[0]) and not np.array_equal(shapes[0], shapes[1])
    half_ms = page.until(f"{hook}.lastHalfDelayMs")
    run = tr.simulate(tyre, tr.Hammer(element=18), duration=0.03)
    assert half_ms == 1e3 * run.half_delay
    assert "16.9 ms" in page.js("document.getElementById('timer').textContent")
    frac, std = _non_blank(page.screenshot(tmp_path / "hit.png"))
    assert frac > 0.02 and std > 20


def test_the_page_shows_the_standing_wave_above_the_critical_speed(page: Chromium, tyre: tr.Tyre) -> None:
    hook = "window.tyreRingLive"
    page.js(f"{hook}.reset(); {hook}.setTimeScale(1); {hook}.setSpeedKmh(230)")
    page.until(f"{hook}.lastFrame.speed_kmh === 230 && {hook}.lastFrame.t_s > 0.6", tries=1000)
    wave = tr.steady_wave(tyre, 230 / 3.6)
    shown = page.js(f"{hook}.lastFrame.wave")
    assert wave.standing_wave and shown["standing"] and shown["dominant_order"] == wave.dominant_order
    assert "a standing wave stands" in page.js("document.getElementById('wave').textContent")
    crit = page.js(f"{hook}.info.critical_speed_kmh")
    assert crit == 3.6 * tr.critical_speed(tyre) and crit < 230
    frames, fps = page.js(f"[{hook}.frames, {hook}.fps]")
    print(f"headless Chromium: {fps:.1f} frames/s ({frames} frames so far)")


def test_the_page_refuses_a_bad_value_with_a_message_and_runs_on(page: Chromium, tyre: tr.Tyre) -> None:
    hook = "window.tyreRingLive"
    page.js(f"{hook}.setParam('s_n_scale', -3)")
    page.until(f"{hook}.messages.some(m => m.text.includes('s_n_scale'))")
    assert "refused" in page.js("document.getElementById('messages').textContent")
    t = page.js(f"{hook}.lastFrame.t_s")
    page.until(f"{hook}.lastFrame.t_s > {t}")
    # a good value updates Table 1 (the pressure's S_n and S_f scale the wave speeds)
    page.js(f"{hook}.setParam('pressure_bar', 1.5)")
    page.until(f"{hook}.info.controls.pressure_bar === 1.5")
    table = page.js(f"{hook}.info.table")
    soft = tr.wave_speed_table(tyre.at_pressure(1.5e5), [4])[0]
    assert table[3]["order"] == 4 and math.isclose(
        table[3]["wave_speed_kmh"], soft.wave_speed_kmh, rel_tol=1e-12
    )


def test_a_cross_origin_post_from_the_browser_is_refused_and_a_closed_tab_closes(
    page: Chromium, capfd: pytest.CaptureFixture[str]
) -> None:
    # last of the page tests: it navigates away. localhost is another origin than 127.0.0.1
    srv = page.server
    assert srv is not None and len(srv.sessions) == 1
    other = f"http://localhost:{srv.server_address[1]}/api/session"
    for mode in ("no-cors", "cors"):  # a simple text/plain POST needs no preflight
        page.js(
            f"fetch({other!r}, {{method: 'POST', mode: {mode!r}, headers: {{'Content-Type': 'text/plain'}},"
            " body: '{}'}).then(() => 'sent', () => 'failed')"
        )
    # with the page's token the request is not simple: the preflight (OPTIONS) is refused first
    page.js(
        f"fetch({other!r}, {{method: 'POST', headers: {{'X-Tyre-Ring-Token': "
        "document.querySelector('meta[name=\"tyre-ring-token\"]').content}, body: '{}'})"
        ".then(() => 'sent', () => 'failed')"
    )
    assert len(srv.sessions) == 1
    refused = capfd.readouterr().err
    assert refused.count("refused POST '/api/session': Origin 'http://127.0.0.1:") == 2, refused
    page.call("Page.navigate", {"url": "about:blank"})
    assert _wait(lambda: len(srv.sessions) == 0, tries=250)  # the page's keep-alive close
