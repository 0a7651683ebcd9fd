#!/usr/bin/env python3
"""The browser test of `rigidtree animate`, as a person would check a page: headless Chromium
opens each page from disk (no network) and

- the page reports no error (uncaught exceptions and console.error are counted by the player in
  the body's data-errors attribute) and the time shown is the time set;
- the canvas is drawn: a good part of it is neither the background colour nor one flat colour;
- the robot moves between two slider positions: the pixels of t = 0 and mid-motion differ, and
  they differ only where the robot (or its overlays) is in one picture or the other — the
  "robot=0" picture (ground and axes only, same view) tells where that is;
- play advances the time (the page is opened playing and read back after a virtual delay).

Chromium is driven through its command line (--screenshot, --dump-dom, --virtual-time-budget),
so nothing but the standard library is needed here. The screenshots stay in the output
directory as test artefacts.

Usage: browser_test.py CHROMIUM OUTDIR PAGE.html [PAGE.html ...]
"""
import base64
import json
import os
import select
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


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    executable, outdir, pages = sys.argv[1], sys.argv[2], sys.argv[3:]
    os.makedirs(outdir, exist_ok=True)
    browser = Browser(executable)
    try:
        print(f"browser test with {browser.version()}")
        for page in pages:
            check_page(browser, page, outdir)
    finally:
        browser.close()


if __name__ == "__main__":
    main()
