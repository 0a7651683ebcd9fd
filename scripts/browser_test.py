#!/usr/bin/env python3
"""The browser test of `rigidtree animate`, as a person would check a page: a headless browser
(Chromium, and Firefox on one page) opens each page from disk (no network) and

- the page reports no error (uncaught exceptions and console.error are counted by the player in
  the body's data-errors attribute) and the time shown is the time set;
- the canvas is drawn: a good part of it is neither the background colour nor one flat colour;
- the robot moves between two slider positions: the pixels of t = 0 and mid-motion differ, and
  they differ only where the robot (or its overlays) is in one picture or the other — the
  "robot=0" picture (ground and axes only, same view) tells where that is;
- play advances the time (the play button is clicked, the time read back after a while);
- on a page with URDF shapes (--shapes PAGE): the picture with the shapes differs from the
  capsule drawing, and only where the robot is; a synthetic force arrow written into a copy of
  the page is drawn (the picture with it differs from the one without, near its origin).

Chromium is driven through the DevTools protocol over a pipe, Firefox through WebDriver BiDi
over a WebSocket (both with the same checks), so nothing but the standard library is needed
here. The screenshots stay in the output directory as test artefacts.

Usage: browser_test.py [--firefox FIREFOX PAGE.html] [--shapes PAGE.html] CHROMIUM OUTDIR
       PAGE.html [PAGE.html ...]
(Chromium: every PAGE and the --shapes checks; Firefox: check_page on its one PAGE.)
"""
import base64
import json
import os
import re
import select
import shutil
import socket
import struct
import subprocess
import sys
import tempfile
import time
import zlib

WIDTH, HEIGHT = 960, 640
BACKGROUND = (244, 245, 247)


class Browser:
    """Headless Chromium driven through the DevTools protocol over a pipe
    (--remote-debugging-pipe: NUL-terminated JSON messages on the child's fds 3 and 4), one
    browser for every check, nothing beyond the standard library."""

    def __init__(self, executable):
        self.profile = tempfile.mkdtemp(prefix="rigidtree-chromium-")
        to_child_r, self._to_child = os.pipe()
        self._from_child, from_child_w = os.pipe()

        def fds():
            # In the child: the pipe ends become fds 3 and 4 (through copies, so that an end that
            # already is fd 3 or 4 is not clobbered and both lose close-on-exec).
            r, w = os.dup(to_child_r), os.dup(from_child_w)
            os.dup2(r, 3)
            os.dup2(w, 4)

        env = dict(os.environ, DBUS_SESSION_BUS_ADDRESS="disabled:")
        self.process = subprocess.Popen(
            [
                executable,
                "--headless",
                "--no-sandbox",  # CI runs as root
                "--remote-debugging-pipe",
                "--no-first-run",
                "--no-default-browser-check",
                "--disable-extensions",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-dev-shm-usage",
                # WebGL without a GPU: ANGLE on SwiftShader (software).
                "--use-angle=swiftshader",
                "--enable-unsafe-swiftshader",
                "--hide-scrollbars",
                f"--window-size={WIDTH},{HEIGHT}",
                f"--user-data-dir={self.profile}",
                "about:blank",
            ],
            preexec_fn=fds,
            close_fds=False,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            env=env,
        )
        os.close(to_child_r)
        os.close(from_child_w)
        self._buffer = b""
        self._next = 0
        self.events = []
        self.session = None

    def _read(self, deadline):
        while b"\0" not in self._buffer:
            if time.time() > deadline:
                raise AssertionError("chromium did not answer in time")
            ready, _, _ = select.select([self._from_child], [], [], 1.0)
            if ready:
                chunk = os.read(self._from_child, 1 << 20)
                if not chunk:
                    raise AssertionError("chromium closed the pipe")
                self._buffer += chunk
        message, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(message)

    def call(self, method, timeout=60, **params):
        self._next += 1
        message = {"id": self._next, "method": method, "params": params}
        if self.session and not method.startswith("Target."):
            message["sessionId"] = self.session
        os.write(self._to_child, json.dumps(message).encode() + b"\0")
        deadline = time.time() + timeout
        while True:
            reply = self._read(deadline)
            if reply.get("id") == self._next:
                if "error" in reply:
                    raise AssertionError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self.events.append(reply)

    def wait_event(self, method, timeout=60):
        deadline = time.time() + timeout
        for k, e in enumerate(self.events):
            if e.get("method") == method:
                del self.events[k]
                return e
        while True:
            e = self._read(deadline)
            if e.get("method") == method:
                return e
            self.events.append(e)

    def open(self, url):
        target = self.call("Target.createTarget", url="about:blank")["targetId"]
        self.session = self.call("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]
        for domain in ("Page", "Runtime", "Log"):
            self.call(f"{domain}.enable")
        self.call(
            "Emulation.setDeviceMetricsOverride",
            width=WIDTH, height=HEIGHT, deviceScaleFactor=1, mobile=False,
        )
        self.events.clear()
        self.call("Page.navigate", url=url)
        self.wait_event("Page.loadEventFired")

    def eval(self, expression):
        r = self.call("Runtime.evaluate", expression=expression, returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in r:
            raise AssertionError(f"{expression}: {r['exceptionDetails']}")
        return r["result"].get("value")

    def errors(self):
        """Console errors and uncaught exceptions seen so far."""
        out = []
        for e in self.events:
            m, p = e.get("method"), e.get("params", {})
            if m == "Runtime.exceptionThrown":
                out.append(p["exceptionDetails"].get("exception", {}).get("description", "exception"))
            elif m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                out.append(" ".join(str(a.get("value", a.get("description"))) for a in p["args"]))
            elif m == "Log.entryAdded" and p["entry"].get("level") == "error":
                out.append(p["entry"].get("text", ""))
        return out

    def screenshot(self, path):
        data = self.call("Page.captureScreenshot", format="png")["data"]
        with open(path, "wb") as f:
            f.write(base64.b64decode(data))
        return read_png(path)

    def version(self):
        return self.call("Browser.getVersion").get("product", "?")

    def close(self):
        try:
            self.call("Browser.close", timeout=10)
        except Exception:
            pass
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()


class Firefox:
    """Firefox driven through WebDriver BiDi (its built-in remote protocol) over a WebSocket on
    127.0.0.1 — a minimal client of RFC 6455 here, nothing beyond the standard library. The same
    methods as Browser, so that check_page runs unchanged.

    Firefox's --headless mode has no WebGL (https://bugzil.la/1375585: "Exhausted GL driver
    options"), so Firefox runs as a normal window on a virtual X display (Xvfb, started here
    on a free display number; Mesa's software GL draws)."""

    def __init__(self, executable, xvfb="Xvfb"):
        read_end, write_end = os.pipe()
        self.xvfb = subprocess.Popen(
            [xvfb, "-displayfd", str(write_end), "-screen", "0", f"{WIDTH + 320}x{HEIGHT + 320}x24", "-nolisten", "tcp"],
            pass_fds=(write_end,),
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        os.close(write_end)
        display = b""
        while not display.endswith(b"\n"):
            ready, _, _ = select.select([read_end], [], [], 30)
            chunk = os.read(read_end, 64) if ready else b""
            if not chunk:
                raise AssertionError("Xvfb did not start")
            display += chunk
        os.close(read_end)
        self.profile = tempfile.mkdtemp(prefix="rigidtree-firefox-")
        with open(os.path.join(self.profile, "user.js"), "w") as f:
            # WebGL without a GPU (software rendering), no first-run pages or updates.
            for pref, value in [
                ("webgl.force-enabled", "true"),
                ("browser.shell.checkDefaultBrowser", "false"),
                ("browser.startup.homepage_override.mstone", '"ignore"'),
                ("datareporting.policy.dataSubmissionEnabled", "false"),
                ("app.update.disabledForTesting", "true"),
                ("remote.active-protocols", "2"),  # WebDriver BiDi only
            ]:
                f.write(f"user_pref({json.dumps(pref)}, {value});\n")
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            port = s.getsockname()[1]
        self.process = subprocess.Popen(
            [
                executable,
                "--no-remote",
                "--profile", self.profile,
                f"--remote-debugging-port={port}",
                f"--width={WIDTH}", f"--height={HEIGHT}",
                "about:blank",
            ],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            env=dict(
                os.environ,
                DISPLAY=":" + display.decode().strip(),
                MOZ_CRASHREPORTER_DISABLE="1",
                DBUS_SESSION_BUS_ADDRESS="disabled:",
            ),
        )
        deadline = time.time() + 60
        while True:
            try:
                self.sock = socket.create_connection(("127.0.0.1", port), timeout=5)
                break
            except OSError:
                if time.time() > deadline or self.process.poll() is not None:
                    raise AssertionError("firefox did not open its remote port")
                time.sleep(0.25)
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall(
            (
                f"GET /session HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n"
                f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
                "Sec-WebSocket-Version: 13\r\n\r\n"
            ).encode()
        )
        self.sock.settimeout(120)
        head = b""
        while b"\r\n\r\n" not in head:
            chunk = self.sock.recv(4096)
            if not chunk:
                raise AssertionError("firefox closed the WebSocket handshake")
            head += chunk
        head, self._buffer = head.split(b"\r\n\r\n", 1)
        assert b" 101 " in head.split(b"\r\n")[0], f"firefox refused the WebSocket: {head!r}"
        self._next = 0
        self.events = []
        self.context = None
        self.caps = self.call("session.new", capabilities={})["capabilities"]
        self.call("session.subscribe", events=["log.entryAdded"])
        self.context = self.call("browsingContext.getTree")["contexts"][0]["context"]

    def _recv_exact(self, n):
        while len(self._buffer) < n:
            chunk = self.sock.recv(1 << 20)
            if not chunk:
                raise AssertionError("firefox closed the WebSocket")
            self._buffer += chunk
        out, self._buffer = self._buffer[:n], self._buffer[n:]
        return out

    def _read(self):
        """One text message (frames reassembled; pings answered)."""
        message = b""
        while True:
            b0, b1 = self._recv_exact(2)
            opcode, length = b0 & 15, b1 & 127
            if length == 126:
                length = struct.unpack(">H", self._recv_exact(2))[0]
            elif length == 127:
                length = struct.unpack(">Q", self._recv_exact(8))[0]
            payload = self._recv_exact(length)
            if opcode == 9:  # ping
                self._send(payload, opcode=10)
                continue
            if opcode == 8:
                raise AssertionError("firefox closed the WebSocket")
            message += payload
            if b0 & 128:
                return json.loads(message)

    def _send(self, payload, opcode=1):
        mask = os.urandom(4)
        n = len(payload)
        header = bytes([128 | opcode])
        if n < 126:
            header += bytes([128 | n])
        elif n < 1 << 16:
            header += bytes([128 | 126]) + struct.pack(">H", n)
        else:
            header += bytes([128 | 127]) + struct.pack(">Q", n)
        masked = bytes(b ^ mask[i % 4] for i, b in enumerate(payload))
        self.sock.sendall(header + mask + masked)

    def call(self, method, **params):
        self._next += 1
        self._send(json.dumps({"id": self._next, "method": method, "params": params}).encode())
        while True:
            reply = self._read()
            if reply.get("id") == self._next:
                if reply.get("type") == "error":
                    raise AssertionError(f"{method}: {reply.get('error')}: {reply.get('message')}")
                return reply.get("result", {})
            self.events.append(reply)

    def open(self, url):
        self.call(
            "browsingContext.setViewport",
            context=self.context,
            viewport={"width": WIDTH, "height": HEIGHT},
        )
        self.events.clear()
        self.call("browsingContext.navigate", context=self.context, url=url, wait="complete")

    def eval(self, expression):
        r = self.call(
            "script.evaluate",
            expression=expression,
            target={"context": self.context},
            awaitPromise=True,
        )
        if r.get("type") == "exception":
            raise AssertionError(f"{expression}: {r['exceptionDetails'].get('text')}")
        return _bidi_value(r["result"])

    def errors(self):
        out = []
        for e in self.events:
            if e.get("method") == "log.entryAdded":
                p = e.get("params", {})
                if p.get("level") == "error":
                    out.append(p.get("text", ""))
        return out

    def screenshot(self, path):
        # The picture just drawn reaches the screen at the next refresh: wait for two frames.
        self.eval("new Promise((done) => requestAnimationFrame(() => requestAnimationFrame(done)))")
        data = self.call("browsingContext.captureScreenshot", context=self.context)["data"]
        with open(path, "wb") as f:
            f.write(base64.b64decode(data))
        return read_png(path)

    def version(self):
        return f"{self.caps.get('browserName', 'firefox')} {self.caps.get('browserVersion', '?')}"

    def close(self):
        try:
            self.call("browser.close")
        except Exception:
            pass
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()
        self.xvfb.terminate()
        self.xvfb.wait(timeout=10)
        shutil.rmtree(self.profile, ignore_errors=True)


def _bidi_value(v):
    """A WebDriver BiDi remote value as a Python value (the kinds the checks read)."""
    kind = v.get("type")
    if kind in ("undefined", "null"):
        return None
    if kind == "number":
        x = v["value"]
        return float(x) if isinstance(x, str) else x  # "NaN", "Infinity", "-0"
    if kind == "array":
        return [_bidi_value(x) for x in v.get("value", [])]
    if kind == "object":
        return {k: _bidi_value(x) for k, x in v.get("value", [])}
    return v.get("value")


def read_png(path):
    """(width, height, rows of (r, g, b) tuples) of an 8-bit RGB or RGBA PNG."""
    with open(path, "rb") as f:
        data = f.read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG"
    pos, idat, header = 8, b"", None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos : pos + 8])
        body = data[pos + 8 : pos + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    width, height, depth, color, _, _, interlace = header
    assert depth == 8 and color in (2, 6) and interlace == 0, f"{path}: unsupported PNG {header}"
    channels = 3 if color == 2 else 4
    raw = zlib.decompress(idat)
    stride = width * channels
    rows, previous, pos = [], bytearray(stride), 0
    for _ in range(height):
        kind, line = raw[pos], bytearray(raw[pos + 1 : pos + 1 + stride])
        pos += 1 + stride
        for i in range(stride):
            a = line[i - channels] if i >= channels else 0
            b = previous[i]
            c = previous[i - channels] if i >= channels else 0
            if kind == 1:
                line[i] = (line[i] + a) & 255
            elif kind == 2:
                line[i] = (line[i] + b) & 255
            elif kind == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append([tuple(line[x * channels : x * channels + 3]) for x in range(width)])
        previous = line
    return width, height, rows


def differs(p, q, tolerance=24):
    return max(abs(p[0] - q[0]), abs(p[1] - q[1]), abs(p[2] - q[2])) > tolerance


def dilate(mask, width, height, r):
    """The pixels within r (Chebyshev) of a pixel of the mask."""
    rows = [[False] * width for _ in range(height)]
    for y in range(height):
        row = mask[y]
        for x in range(width):
            if row[x]:
                for yy in range(max(0, y - r), min(height, y + r + 1)):
                    out = rows[yy]
                    for xx in range(max(0, x - r), min(width, x + r + 1)):
                        out[xx] = True
    return rows


def check_page(browser, page, outdir):
    name = os.path.splitext(os.path.basename(page))[0]
    url = "file://" + os.path.abspath(page)
    started = time.time()
    browser.open(url)
    T = "window.rigidtreeTest"

    # 1. The page loaded without errors and shows the time set.
    assert browser.eval(f"typeof {T}") == "object", f"{name}: no test hook: {browser.errors()}"
    start = browser.eval(f"{T}.start")
    end = start + browser.eval(f"{T}.duration")
    assert end > start, f"{name}: the motion lasts {end - start} s"
    mid = round(start + 0.5 * (end - start), 3)
    browser.eval(f"{T}.setTime({mid})")
    shown = browser.eval("document.getElementById('rt-time').textContent")
    assert shown.startswith(f"t = {mid:.3f} s"), f"{name}: set t = {mid}, shown {shown!r}"
    assert browser.eval("document.body.dataset.errors") == "0", f"{name}: {browser.errors()}"

    # 2. The canvas is drawn, and the robot moves between two slider positions (the slider
    #    itself is moved, as a person would, through its input event).
    browser.eval(f"{T}.setView('side'); {T}.configure({{hud: false, follow: false, robot: true}})")
    def slide(t):
        browser.eval(
            "(() => { const s = document.getElementById('rt-slider');"
            f" s.value = String(Math.round(({t} - {start}) / ({end} - {start}) * 1000));"
            " s.dispatchEvent(new Event('input')); })()"
        )
        return browser.eval(f"{T}.getTime()")
    t_a = slide(start)
    w, h, a = browser.screenshot(f"{outdir}/{name}-t0-bare.png")
    t_b = slide(mid)
    assert abs(t_b - mid) < (end - start) / 1000 + 1e-9, f"{name}: slider to {mid} gave {t_b}"
    _, _, b = browser.screenshot(f"{outdir}/{name}-mid-bare.png")
    browser.eval(f"{T}.configure({{robot: false}})")
    _, _, g = browser.screenshot(f"{outdir}/{name}-ground.png")
    browser.eval(f"{T}.configure({{robot: true}})")
    drawn = sum(differs(p, BACKGROUND, 6) for row in a for p in row)
    colors = len({p for row in a for p in row[::4]})
    assert drawn > 0.01 * w * h, f"{name}: only {drawn} of {w * h} pixels drawn"
    assert colors > 20, f"{name}: only {colors} colours: a flat picture"
    robot_a = [[differs(p, q) for p, q in zip(ra, rg)] for ra, rg in zip(a, g)]
    robot_b = [[differs(p, q) for p, q in zip(rb, rg)] for rb, rg in zip(b, g)]
    robot_px = sum(map(sum, robot_a))
    assert robot_px > 500, f"{name}: the robot covers only {robot_px} pixels"
    moved = [[differs(p, q) for p, q in zip(ra, rb)] for ra, rb in zip(a, b)]
    moved_px = sum(map(sum, moved))
    assert moved_px > 200, f"{name}: the robot did not move ({moved_px} pixels differ)"
    near = dilate([[x or y for x, y in zip(ra, rb)] for ra, rb in zip(robot_a, robot_b)], w, h, 2)
    outside = sum(m and not n for mr, nr in zip(moved, near) for m, n in zip(mr, nr))
    assert outside <= 0.002 * moved_px, (
        f"{name}: {outside} of the {moved_px} changed pixels are away from the robot"
    )

    # 3. Play advances the time (the play button, clicked).
    browser.eval(f"{T}.configure({{hud: true}}); {T}.setTime({start})")
    draws = browser.eval(f"{T}.draws()")
    browser.eval("document.getElementById('rt-play').click()")
    clicked = time.time()
    played = pictures = 0
    while time.time() < clicked + 10 and (played <= 0.1 or pictures < 2):
        time.sleep(0.25)
        played = browser.eval(f"{T}.getTime()") - start
        pictures = browser.eval(f"{T}.draws()") - draws
    waited = time.time() - clicked
    assert browser.eval(f"{T}.isPlaying()"), f"{name}: not playing after a click on play"
    browser.eval("document.getElementById('rt-play').click()")
    assert not browser.eval(f"{T}.isPlaying()"), f"{name}: still playing after a second click"
    assert played > 0.1, f"{name}: {waited:.1f} s of play advanced the time by {played} s"
    assert pictures >= 2, f"{name}: {pictures} pictures in {waited:.1f} s of play"

    # 4. The artefacts a person looks at: t = 0 and mid-motion with the controls.
    browser.eval(f"{T}.setView('reset'); {T}.configure({{follow: true}}); {T}.setTime({start})")
    browser.screenshot(f"{outdir}/{name}-t0.png")
    browser.eval(f"{T}.setTime({mid})")
    browser.screenshot(f"{outdir}/{name}-mid.png")
    errors = browser.errors()
    assert not errors and browser.eval("document.body.dataset.errors") == "0", f"{name}: {errors}"
    print(
        f"browser test {name}: ok ({os.path.getsize(page) / 1e3:.0f} kB; {drawn} px drawn, "
        f"robot {robot_px} px, {moved_px} px moved t={t_a}→{t_b} s, {outside} elsewhere; "
        f"play advanced {played:.2f} s in {waited:.2f} s, {pictures} pictures; "
        f"{time.time() - started:.1f} s)"
    )


def with_arrow(page, out):
    """A copy of `page` with one synthetic force arrow per frame: at the first link's origin
    region (0.3, 0, 0.3) m, 1.5 × the robot's weight along +x then up — written into the page's
    arrays as the Rust writer packs them (crates/animate/src/lib.rs)."""
    with open(page, encoding="utf-8") as f:
        html = f.read()
    data = json.loads(re.search(r'<script id="rt-data" type="application/json">(.*?)</script>', html, re.S).group(1))
    frames, max_arrows = data["frames"], data["maxArrows"]
    weight = 0.5 * data["size"] / data["forceScale"]
    values = []
    for _ in range(frames):
        values += [1.0, 0.3, 0.0, 0.3, 1.0 * weight, 0.0, 0.5 * weight] + [0.0] * (6 * (max_arrows - 1))
    packed = base64.b64encode(struct.pack(f"<{len(values)}f", *values)).decode()
    assert '"arrows":""' in html, f"{page}: the page has arrows already"
    with open(out, "w", encoding="utf-8") as f:
        f.write(html.replace('"arrows":""', f'"arrows":"{packed}"', 1))


def check_shapes(browser, page, outdir):
    """The URDF shapes are drawn (they change the picture, only where the robot is), and so is a
    synthetic force arrow."""
    name = os.path.splitext(os.path.basename(page))[0]
    T = "window.rigidtreeTest"
    browser.open("file://" + os.path.abspath(page))
    shapes = browser.eval(f"{T}.shapes")
    assert shapes > 0, f"{name}: the page has no URDF shapes"
    browser.eval(f"{T}.setView('reset'); {T}.configure({{hud: false, follow: false, shapes: true}})")
    w, h, a = browser.screenshot(f"{outdir}/{name}-shapes.png")
    browser.eval(f"{T}.configure({{shapes: false}})")
    _, _, b = browser.screenshot(f"{outdir}/{name}-capsules.png")
    browser.eval(f"{T}.configure({{robot: false}})")
    _, _, g = browser.screenshot(f"{outdir}/{name}-ground.png")
    robot = [[differs(p, r) or differs(q, r) for p, q, r in zip(ra, rb, rg)] for ra, rb, rg in zip(a, b, g)]
    near = dilate(robot, w, h, 2)
    changed = [[differs(p, q) for p, q in zip(ra, rb)] for ra, rb in zip(a, b)]
    changed_px = sum(map(sum, changed))
    outside = sum(c and not n for cr, nr in zip(changed, near) for c, n in zip(cr, nr))
    assert changed_px > 1000, f"{name}: the shapes change only {changed_px} pixels"
    assert outside <= 0.002 * changed_px, f"{name}: {outside} of {changed_px} changed pixels away from the robot"
    errors = browser.errors()
    assert not errors and browser.eval("document.body.dataset.errors") == "0", f"{name}: {errors}"

    arrow = os.path.join(outdir, f"{name}-arrow.html")
    with_arrow(page, arrow)
    browser.open("file://" + os.path.abspath(arrow))
    assert browser.eval(f"{T}.arrows") is True, f"{name}: the arrow was not read"
    browser.eval(f"{T}.setView('reset'); {T}.configure({{hud: false, follow: false, forces: false}})")
    _, _, c = browser.screenshot(f"{outdir}/{name}-no-arrow.png")
    browser.eval(f"{T}.configure({{forces: true}})")
    _, _, d = browser.screenshot(f"{outdir}/{name}-arrow.png")
    arrow_px = sum(differs(p, q) for rc, rd in zip(c, d) for p, q in zip(rc, rd))
    assert arrow_px > 300, f"{name}: the arrow changes only {arrow_px} pixels"
    errors = browser.errors()
    assert not errors and browser.eval("document.body.dataset.errors") == "0", f"{name}: {errors}"
    print(
        f"browser test {name} shapes: ok ({shapes} shapes change {changed_px} px, {outside} "
        f"away from the robot; the synthetic arrow {arrow_px} px)"
    )


def run(browser, pages, shapes, outdir):
    try:
        print(f"browser test with {browser.version()}")
        for page in pages:
            check_page(browser, page, outdir)
        if shapes:
            check_shapes(browser, shapes, outdir)
    finally:
        browser.close()


def main():
    args = sys.argv[1:]
    firefox = shapes = None
    while args and args[0].startswith("--"):
        if args[0] == "--firefox" and len(args) >= 3:
            firefox, args = (args[1], args[2]), args[3:]
        elif args[0] == "--shapes" and len(args) >= 2:
            shapes, args = args[1], args[2:]
        else:
            sys.exit(__doc__)
    if len(args) < 3:
        sys.exit(__doc__)
    executable, outdir, pages = args[0], args[1], args[2:]
    os.makedirs(outdir, exist_ok=True)
    run(Browser(executable), pages, shapes, outdir)
    if firefox:
        # One page in Firefox (check_page: no errors, drawn, moves, plays), to keep the CI time
        # small; the shapes-against-capsules and arrow pictures are the player's logic, checked
        # in Chromium.
        os.makedirs(f"{outdir}/firefox", exist_ok=True)
        run(Firefox(firefox[0]), [firefox[1]], None, f"{outdir}/firefox")


if __name__ == "__main__":
    main()
