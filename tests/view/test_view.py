#!/usr/bin/env python3
"""kanesim view (issue 18 item 4), Python 3 standard library only.

test_view.py browser KANESIM CHROMIUM SCENES TESTS WORK
    runs a planar four-bar (CSV, with and without --poses) and the MJCF four-bar
    (HDF5, 3-D), writes their pages, and loads them in headless Chromium (software
    WebGL, no network): no console message but SwiftShader's deprecation notice,
    two screenshots at different times differ, and the mechanism is drawn where
    the run says (pixel probes at a body's mass centre, 2-D and 3-D).
test_view.py errors KANESIM SCENES TESTS WORK
    the command's refusals: one error line naming the file.
test_view.py models KANESIM SCENES TESTS WORK
    pages of JSON, URDF, MJCF and generated models from CSV and HDF5 runs, 2-D and 3-D.
Exit 77 (ctest: skipped) when CHROMIUM is not an executable.
"""
import base64
import csv
import json
import math
import os
import resource
import select
import signal
import stat
import shutil
import struct
import subprocess
import sys
import time
import zlib

W, H = 800, 600  # the screenshots' window


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def run(cmd, expect=0, **kw):
    """Run cmd; its CompletedProcess, after checking the exit status."""
    p = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if (expect == 0) != (p.returncode == 0):
        fail("%s: exit %d (wanted %s)\nstdout: %s\nstderr: %s" % (" ".join(cmd), p.returncode,
             "0" if expect == 0 else "non-zero", p.stdout[-2000:], p.stderr[-2000:]))
    return p


def read_png(path):
    """(width, height, rows of (r, g, b) tuples) of an 8-bit RGB / RGBA PNG."""
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        fail(path + ": not a PNG")
    pos, idat, w = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        pos += 12 + n
        if kind == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if depth != 8 or ctype not in (2, 6) or interlace:
                fail(path + ": PNG colour type %d depth %d interlace %d not read here" % (ctype, depth, interlace))
            bpp = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat += body
    raw, stride, prev, rows, i = zlib.decompress(idat), w * bpp, bytearray(w * bpp), [], 0
    for _ in range(h):
        f, line = raw[i], bytearray(raw[i + 1:i + 1 + stride])
        i += 1 + stride
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            if f == 1:
                line[x] = (line[x] + a) & 255
            elif f == 2:
                line[x] = (line[x] + b) & 255
            elif f == 3:
                line[x] = (line[x] + ((a + b) >> 1)) & 255
            elif f == 4:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append([tuple(line[x * bpp:x * bpp + 3]) for x in range(w)])
        prev = line
    return w, h, rows


class Browser:
    """Headless Chromium driven over --remote-debugging-pipe (the DevTools protocol: JSON messages
    ending in NUL on fds 3 and 4): one browser for every screenshot, its console collected."""

    def __init__(self, chromium, work):
        to_r, self.to_w = os.pipe()
        self.from_r, from_w = os.pipe()
        os.set_inheritable(to_r, True)
        os.set_inheritable(from_w, True)
        cmd = [chromium, "--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
               "--remote-debugging-pipe", "--hide-scrollbars", "--no-first-run", "--mute-audio",
               "--user-data-dir=" + os.path.join(work, "profile"),
               "--proxy-server=127.0.0.1:9", "--host-resolver-rules=MAP * ~NOTFOUND",  # no network
               "about:blank"]

        def fds():  # the pipe ends as the child's fds 3 (commands in) and 4 (answers out)
            os.dup2(to_r, 3)
            os.dup2(from_w, 4)
        self.log = open(os.path.join(work, "chromium.log"), "w")
        self.proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=self.log, stderr=self.log,
                                     preexec_fn=fds, close_fds=False)
        os.close(to_r)
        os.close(from_w)
        self.buf, self.next_id, self.events, self.session, self.allowed = b"", 0, [], None, 0
        try:
            target = self.call("Target.createTarget", url="about:blank")["targetId"]
            self.session = self.call("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]
            for domain in ("Page", "Runtime", "Log"):
                self.call(domain + ".enable")
            self.call("Emulation.setDeviceMetricsOverride", width=W, height=H, deviceScaleFactor=1, mobile=False)
        except SystemExit:
            self.proc.kill()
            self.proc.wait()
            raise

    def read(self, deadline):
        """The next message."""
        while b"\0" not in self.buf:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([self.from_r], [], [], left)[0]:
                fail("chromium did not answer (see %s)" % self.log.name)
            chunk = os.read(self.from_r, 1 << 20)
            if not chunk:
                fail("chromium exited (see %s)" % self.log.name)
            self.buf += chunk
        msg, self.buf = self.buf.split(b"\0", 1)
        return json.loads(msg)

    def call(self, method, timeout=60, **params):
        """Send one command (to the page's session once attached); its result."""
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params}
        if self.session:
            msg["sessionId"] = self.session
        os.write(self.to_w, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            m = self.read(deadline)
            if m.get("id") == self.next_id:
                if "error" in m:
                    fail("chromium: %s: %s" % (method, m["error"]))
                return m.get("result", {})
            self.events.append(m)

    def wait_event(self, method, timeout=60):
        """Wait for an event called method."""
        deadline = time.monotonic() + timeout
        while True:
            for i, e in enumerate(self.events):
                if e.get("method") == method:
                    del self.events[i]
                    return e
            self.events.append(self.read(deadline))

    def console(self):
        """The console messages, exceptions and log entries so far, as lines (and forget them)."""
        out = []
        for e in self.events:
            m, p = e.get("method"), e.get("params", {})
            if m == "Runtime.consoleAPICalled":
                out.append("console.%s: %s" % (p.get("type"), " ".join(str(a.get("value", a.get("description")))
                                                                  for a in p.get("args", []))))
            elif m == "Runtime.exceptionThrown":
                d = p.get("exceptionDetails", {})
                out.append("exception: %s %s" % (d.get("text"), d.get("exception", {}).get("description", "")))
            elif m == "Log.entryAdded":
                en = p.get("entry", {})
                out.append("log.%s (%s): %s %s" % (en.get("level"), en.get("source"), en.get("text"), en.get("url", "")))
        self.events = [e for e in self.events if e.get("method") not in
                       ("Runtime.consoleAPICalled", "Runtime.exceptionThrown", "Log.entryAdded")]
        return out

    def load(self, page, frag):
        """Load page#frag and let it draw."""
        self.call("Page.navigate", url="about:blank")
        self.wait_event("Page.loadEventFired")
        self.call("Page.navigate", url="file://" + os.path.abspath(page) + "#" + frag)
        self.wait_event("Page.loadEventFired")
        self.call("Runtime.evaluate", awaitPromise=True,
                  expression="new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")

    def evaluate(self, expression):
        """The value of a JavaScript expression in the page."""
        r = self.call("Runtime.evaluate", expression=expression, returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in r:
            fail("%s: %s" % (expression, r["exceptionDetails"]))
        return r["result"].get("value")

    def screenshot(self, page, frag, png):
        """Load page#frag, let it draw, save a W x H screenshot to png: the decoded image (fails on any console
        message but SwiftShader's deprecation notice)."""
        self.load(page, frag)
        shot = self.call("Page.captureScreenshot", format="png")
        with open(png, "wb") as f:
            f.write(base64.b64decode(shot["data"]))
        self.check_console(page + "#" + frag)
        return read_png(png)

    def check_console(self, where):
        """Fail on any console message so far but SwiftShader's deprecation notice."""
        lines = self.console()
        bad = [l for l in lines if not ("swiftshader" in l.lower() and "deprecat" in l.lower())]
        self.allowed += len(lines) - len(bad)
        if bad:
            fail("%s: console messages:\n%s" % (where, "\n".join(bad)))

    def close(self):
        try:
            self.call("Browser.close", timeout=10)
        except SystemExit:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()


def columns(path):
    """The CSV as {column: [values]}."""
    with open(path) as f:
        r = csv.reader(f)
        head = next(r)
        cols = {h: [] for h in head}
        for row in r:
            for h, v in zip(head, row):
                cols[h].append(float(v))
    return cols


def at(cols, name, t):
    """Column name at time t (a row's time)."""
    k = min(range(len(cols["t"])), key=lambda i: abs(cols["t"][i] - t))
    if abs(cols["t"][k] - t) > 1e-9:
        fail("no row at t = %g" % t)
    return cols[name][k]


def near(img, x, y, r, pred):
    """Pixels within r of (x, y) of image img for which pred(rgb) holds."""
    w, h, rows = img
    return sum(1 for j in range(int(y) - r, int(y) + r + 1) for i in range(int(x) - r, int(x) + r + 1)
               if 0 <= i < w and 0 <= j < h and (i - x) ** 2 + (j - y) ** 2 <= r * r and pred(rows[j][i]))


def close(rgb, ref, tol):
    return all(abs(a - b) <= tol for a, b in zip(rgb, ref))


def differing(a, b):
    """Pixels that differ between two screenshots above the control bar (the bottom 40 rows)."""
    return sum(1 for j in range(H - 40) for i in range(W) if a[2][j][i] != b[2][j][i])


def two_times(browser, page, frag, ta, tb, stem, label):
    """Screenshots of page at times ta and tb (STEM_a.png, STEM_b.png) and the pixels they differ in (>= 500)."""
    a = browser.screenshot(page, "t=%g&%s" % (ta, frag), stem + "_a.png")
    b = browser.screenshot(page, "t=%g&%s" % (tb, frag), stem + "_b.png")
    nd = differing(a, b)
    if nd < 500:
        fail("%s: the screenshots at t = %g and %g differ in %d pixels only" % (label, ta, tb, nd))
    return a, b, nd


CRANK = (0x4e, 0x79, 0xa7)  # the page's colour of body 0 (PALETTE[0])


def check_2d(kanesim, browser, scenes, work):
    """The planar four-bar: 2-D canvas pages, with poses (rods) and without (dots)."""
    scene = os.path.join(scenes, "four_bar.json")
    csv_poses, csv_plain = os.path.join(work, "fb_poses.csv"), os.path.join(work, "fb.csv")
    run([kanesim, "run", scene, "--t-end", "1", "--reactions", "--poses", "-o", csv_poses])
    run([kanesim, "run", scene, "--t-end", "1", "-o", csv_plain])
    page, page_plain = os.path.join(work, "fb.html"), os.path.join(work, "fb_plain.html")
    run([kanesim, "view", csv_poses, scene, "-o", page])
    p = run([kanesim, "view", csv_plain, scene, "-o", page_plain])
    text = open(page).read()
    if "global.THREE" in text or len(text) > 400000:
        fail("the planar page carries three.js (%d bytes)" % len(text))
    if "\"poses\":1" not in text or "\"loads\":1" not in text or "\"poses\":0" not in open(page_plain).read():
        fail("the pages do not record poses / loads as the runs have them")
    cols = columns(csv_poses)
    # the world box shown (#view=u0,v0,u1,v1; right = x, up = y: the plane xy, gravity -y) and its pixels
    xs = cols["crank.x"] + cols["coupler.x"] + cols["rocker.x"]
    ys = cols["crank.y"] + cols["coupler.y"] + cols["rocker.y"]
    box = (min(xs) - 0.7, min(ys) - 0.7, max(xs) + 0.7, max(ys) + 0.7)
    # the page fits the box into [30, W - 30] x [70, H - 50] px, equal scales, centred
    s = min((W - 60) / (box[2] - box[0]), (H - 120) / (box[3] - box[1]))

    def pixel(x, y):
        return W / 2 + s * (x - (box[0] + box[2]) / 2), 70 + (H - 120) / 2 - s * (y - (box[1] + box[3]) / 2)

    frag = "view=" + ",".join("%.6f" % v for v in box)
    ta, tb = 0.25, 0.75
    a, b, nd = two_times(browser, page, frag, ta, tb, os.path.join(work, "fb"), "2-D")
    xa, ya = pixel(at(cols, "crank.x", ta), at(cols, "crank.y", ta))
    xb, yb = pixel(at(cols, "crank.x", tb), at(cols, "crank.y", tb))
    if math.hypot(xa - xb, ya - yb) < 15:
        fail("2-D: the crank's centre moves %.1f px only: no probe" % math.hypot(xa - xb, ya - yb))
    for img, (x, y), t in ((a, (xa, ya), ta), (b, (xb, yb), tb)):
        dark = near(img, x, y, 2, lambda c: max(c) < 100)  # the mass-centre dot
        rod = near(img, x, y, 9, lambda c: close(c, CRANK, 40))
        if dark < 3 or rod < 10:
            fail("2-D t = %g: the crank's centre at pixel (%.1f, %.1f): %d dark pixels, %d of the crank's colour"
                 " (wanted >= 3, >= 10): %s" % (t, x, y, dark, rod, img[2][int(y)][int(x)]))
    if near(b, xa, ya, 2, lambda c: close(c, CRANK, 40) or max(c) < 100):
        fail("2-D: at t = %g the crank is still drawn where it was at t = %g" % (tb, ta))
    print("2-D: screenshots differ in %d pixels; crank centre at (%.1f, %.1f) and (%.1f, %.1f) px" %
          (nd, xa, ya, xb, yb))
    # without poses: bodies are dots in their colour at the mass centre
    c = browser.screenshot(page_plain, "t=%g&%s" % (ta, frag), os.path.join(work, "fb_plain.png"))
    dots = near(c, xa, ya, 4, lambda px: close(px, CRANK, 30))
    if dots < 20:
        fail("2-D without poses: %d pixels of the crank's colour at its centre (%.1f, %.1f), wanted >= 20"
             % (dots, xa, ya))
    print("2-D without poses: %d pixels of the crank's dot at its centre" % dots)
    check_controls(browser, page)


def check_controls(browser, page):
    """Without #t the page plays (the slider moves), Pause stops it, the slider sets the time."""
    browser.load(page, "")
    js = "document.getElementById('%s').%s"
    # playing moves the slider (and wraps at the end, so any change counts:
    # read every 50 ms for up to 10 s, as a loaded machine may be slow to draw)
    v0 = v1 = int(browser.evaluate(js % ("slider", "value")))
    deadline = time.monotonic() + 10
    while v1 == v0 and time.monotonic() < deadline:
        time.sleep(0.05)
        v1 = int(browser.evaluate(js % ("slider", "value")))
    if v1 == v0:
        fail("controls: the page does not play (slider %d for 10 s)" % v0)
    if browser.evaluate(js % ("play", "textContent")) != "Pause":
        fail("controls: playing, the button does not offer Pause")
    browser.evaluate(js % ("play", "click()"))
    v2 = int(browser.evaluate(js % ("slider", "value")))
    time.sleep(0.3)
    v3 = int(browser.evaluate(js % ("slider", "value")))
    if v3 != v2 or browser.evaluate(js % ("play", "textContent")) != "Play":
        fail("controls: Pause did not stop the page (slider %d, then %d)" % (v2, v3))
    label = browser.evaluate("(() => { const s = document.getElementById('slider'); s.value = '5000';"
                             " s.dispatchEvent(new Event('input')); return document.getElementById('time').textContent; })()")
    if label != "t = 0.500 s":
        fail("controls: the slider at its middle shows '%s', wanted 't = 0.500 s'" % label)
    browser.check_console(page + " (controls)")
    print("controls: playing moved the slider %d -> %d, Pause held it at %d, the slider's middle is %s" %
          (v0, v1, v2, label))


def check_3d(kanesim, browser, tests, work):
    """The MJCF four-bar from an HDF5 run: the three.js page."""
    model = os.path.join(tests, "scenes", "mjcf", "four_bar.xml")
    h5, csvf = os.path.join(work, "fbm.h5"), os.path.join(work, "fbm.csv")
    run([kanesim, "run", model, "--t-end", "1", "--reactions", "--poses", "-o", h5])
    run([kanesim, "run", model, "--t-end", "1", "--reactions", "--poses", "-o", csvf])
    page = os.path.join(work, "fbm.html")
    run([kanesim, "view", h5, model, "-o", page, "--3d"])
    if "global.THREE" not in open(page).read():
        fail("the 3-D page does not carry three.js")
    cols = columns(csvf)
    names = ["crank", "coupler", "rocker"]
    cx = [sum(cols[n + ".x"]) / len(cols["t"]) for n in names]
    cy = [sum(cols[n + ".y"]) / len(cols["t"]) for n in names]
    cz = [sum(cols[n + ".z"]) / len(cols["t"]) for n in names]
    target = (sum(cx) / 3, sum(cy) / 3, sum(cz) / 3)
    size = max(math.dist(target, (cols[n + ".x"][i], cols[n + ".y"][i], cols[n + ".z"][i]))
               for n in names for i in range(len(cols["t"])))
    eye = tuple(target[i] + 3.2 * size * d for i, d in enumerate((0.3, -0.9, 0.3)))
    up = (0.0, 0.0, 1.0)  # against MJCF's gravity (0 0 -9.81)

    def sub(p, q): return [p[i] - q[i] for i in range(3)]

    def dot(p, q): return sum(p[i] * q[i] for i in range(3))

    def cross(p, q): return [p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2], p[0] * q[1] - p[1] * q[0]]

    def unit(p):
        n = math.sqrt(dot(p, p))
        return [v / n for v in p]

    f = unit(sub(target, eye))
    r = unit(cross(f, up))
    u = cross(r, f)
    k = 1 / math.tan(math.radians(20))  # the page's camera: 40 degrees of vertical field of view

    def pixel(p):
        d = sub(p, eye)
        z = dot(d, f)
        return W / 2 * (1 + k * dot(d, r) / z / (W / H)), H / 2 * (1 - k * dot(d, u) / z)

    frag = "cam=%.6f,%.6f,%.6f&at=%.6f,%.6f,%.6f" % (eye + target)
    ta, tb = 0.25, 0.75
    a, b, nd = two_times(browser, page, frag, ta, tb, os.path.join(work, "fbm"), "3-D")

    def ink(c):  # a drawn body, not the background (#f2f2f2) nor the grey grid
        return max(c) < 110 or max(c) - min(c) > 40
    pa = pixel([at(cols, "coupler." + a_, ta) for a_ in "xyz"])
    pb = pixel([at(cols, "coupler." + a_, tb) for a_ in "xyz"])
    if math.hypot(pa[0] - pb[0], pa[1] - pb[1]) < 15:
        fail("3-D: the coupler's centre moves %.1f px only: no probe" % math.hypot(pa[0] - pb[0], pa[1] - pb[1]))
    for img, (x, y), t in ((a, pa, ta), (b, pb, tb)):
        dark = near(img, x, y, 2, lambda c: max(c) < 110)  # the mass-centre box (dark grey)
        if dark < 5:
            fail("3-D t = %g: the coupler's centre at pixel (%.1f, %.1f): %d dark pixels (wanted >= 5): %s"
                 % (t, x, y, dark, img[2][int(y)][int(x)]))
    if near(b, pa[0], pa[1], 2, ink):
        fail("3-D: at t = %g the coupler is still drawn where it was at t = %g" % (tb, ta))
    print("3-D: screenshots differ in %d pixels; coupler centre at (%.1f, %.1f) and (%.1f, %.1f) px" %
          (nd, pa[0], pa[1], pb[0], pb[1]))


def check_errors(kanesim, scenes, tests, work):
    """One error line naming the file for each refusal, and no page left behind."""
    fb = os.path.join(scenes, "four_bar.json")
    dp = os.path.join(scenes, "double_pendulum.json")
    good = os.path.join(work, "fb.csv")
    run([kanesim, "run", fb, "--t-end", "0.1", "--reactions", "-o", good])
    t_only = os.path.join(work, "t_only.csv")
    with open(t_only, "w") as f:
        f.write("t\n0\n0.1\n")
    not_run = os.path.join(work, "notrun.csv")
    with open(not_run, "w") as f:
        f.write("a,b\n1,2\n")
    short = os.path.join(work, "short.csv")
    with open(good) as f:
        lines = f.read().splitlines()
    with open(short, "w") as f:
        f.write(lines[0] + "\n" + lines[1] + "\n" + ",".join(lines[2].split(",")[:5]) + "\n" + lines[3] + "\n")
    partial = os.path.join(work, "partial.csv")  # a body's orientation columns without the others'
    head = lines[0].split(",")
    with open(partial, "w") as f:
        f.write(",".join(head + ["crank.qw", "crank.qx", "crank.qy", "crank.qz"]) + "\n")
        for l in lines[1:]:
            f.write(l + ",1,0,0,0\n")
    out = os.path.join(work, "err.html")
    cases = [
        ([good, dp], good, "has no joint 'crank_pin' (the run is of another model)"),
        ([t_only, fb], t_only, "no column 'crank.x' for body 'crank'"),
        ([not_run, fb], not_run, "not a kanesim run"),
        ([short, fb], short + ":3:", "values, the header has"),
        ([partial, fb], partial, "has orientation columns (--poses), body 'coupler' has none"),
        ([os.path.join(work, "missing.csv"), fb], "missing.csv", "cannot open the run"),
        ([good, os.path.join(work, "missing.json")], "missing.json", ""),
    ]
    for args, where, what in cases:
        p = run([kanesim, "view"] + args + ["-o", out], expect=1)
        lines_err = [l for l in p.stderr.splitlines() if not l.startswith("warning:")]
        if len(lines_err) != 1 or not lines_err[0].startswith("error: ") or where not in lines_err[0] \
                or what not in lines_err[0]:
            fail("view %s: wanted one error line naming %s with '%s', got:\n%s" % (" ".join(args), where, what,
                                                                                   p.stderr))
        if os.path.exists(out):
            fail("view %s left %s behind" % (" ".join(args), out))
        print("ok: " + lines_err[0])
    p = run([kanesim, "view", good, fb], expect=1)
    if "no -o" not in p.stderr:
        fail("view without -o: " + p.stderr)
    p = run([kanesim, "view", good, fb, "-o", good], expect=1)
    if "is the run itself" not in p.stderr:
        fail("view -o RUN: " + p.stderr)
    p = run([kanesim, "view", good, fb, "--max-frame", "3", "-o", out], expect=1)
    if "--max-frames" not in p.stderr:
        fail("view --max-frame: no suggestion: " + p.stderr)
    # a write error is an error: a full disk (the device stays), a file-size limit (the partial page goes)
    if os.path.exists("/dev/full") and stat.S_ISCHR(os.stat("/dev/full").st_mode):
        p = run([kanesim, "view", good, fb, "-o", "/dev/full"], expect=1)
        if "/dev/full: write failed" not in p.stderr:
            fail("view -o /dev/full: " + p.stderr)
        if not stat.S_ISCHR(os.stat("/dev/full").st_mode):
            fail("view -o /dev/full removed the device")
        print("ok: " + p.stderr.strip())

    def small_files():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # write(2) fails with EFBIG instead
        resource.setrlimit(resource.RLIMIT_FSIZE, (20000, 20000))
    p = run([kanesim, "view", good, fb, "-o", out], expect=1, preexec_fn=small_files)
    if out + ": write failed: File too large" not in p.stderr or os.path.exists(out):
        fail("view under a 20 kB file-size limit: %s (the page %s)" % (p.stderr, "is left" if os.path.exists(out)
                                                                         else "is gone"))
    print("ok: " + p.stderr.strip())
    # the HDF5 reader's refusals: not HDF5 data of a run
    h5 = os.path.join(work, "fb.h5")
    run([kanesim, "run", fb, "--t-end", "0.1", "-o", h5])
    p = run([kanesim, "view", h5, dp, "-o", out], expect=1)
    if h5 not in p.stderr or "(the run is of another model)" not in p.stderr:
        fail("view of an HDF5 run of another model: " + p.stderr)
    # --max-frames keeps the first and last rows
    run([kanesim, "view", good, fb, "--max-frames", "3", "-o", out])
    if "\"frames\":3" not in open(out).read():
        fail("--max-frames 3 did not give 3 frames")


def check_models(kanesim, scenes, tests, work):
    """Pages of every kind of model (JSON, URDF, MJCF, gen:) from CSV and HDF5 runs, 2-D and 3-D as asked."""
    cases = [  # model, run file, view options, the page's dims
        (os.path.join(tests, "scenes", "urdf", "double_pendulum.urdf"), "dp.h5", [], 2),
        (os.path.join(tests, "scenes", "urdf", "double_pendulum.urdf"), "dp.csv", ["--3d"], 3),
        (os.path.join(tests, "scenes", "mjcf", "four_bar.xml"), "fbm.csv", [], 3),
        (os.path.join(scenes, "iftomm_bricard.json"), "bricard.h5", [], 3),
        (os.path.join(scenes, "iftomm_bricard.json"), "bricard.csv", ["--2d"], 2),
        ("gen:rope:n=5", "rope.csv", [], 3),
    ]
    for model, runf, opts, dims in cases:
        path, page = os.path.join(work, runf), os.path.join(work, runf + ".html")
        run([kanesim, "run", model, "--t-end", "0.2", "--reactions", "--poses", "-o", path, "--no-progress"])
        run([kanesim, "view", path, model, "-o", page] + opts)
        text = open(page).read()
        if "\"dims\":%d" % dims not in text or ("global.THREE" in text) != (dims == 3):
            fail("view %s %s %s: not a %d-D page" % (runf, model, " ".join(opts), dims))
        print("ok: %s of %s %s: a %d-D page of %d bytes" % (runf, os.path.basename(model), " ".join(opts), dims,
                                                           len(text)))
    # the page on stdout is the same page
    p = run([kanesim, "view", path, model, "-o", "-"])
    if p.stdout != open(page).read():
        fail("view -o - differs from view -o FILE")


def main():
    mode = sys.argv[1]
    if mode == "browser":
        kanesim, chromium, scenes, tests, work = sys.argv[2:7]
        if not (os.path.isfile(chromium) and os.access(chromium, os.X_OK)):
            print("skipped: no chromium at '%s' (Debian chromium)" % chromium)
            sys.exit(77)
        shutil.rmtree(work, ignore_errors=True)
        os.makedirs(work)
        browser = Browser(chromium, work)
        try:
            check_2d(kanesim, browser, scenes, work)
            check_3d(kanesim, browser, tests, work)
            print("console: no messages but %d SwiftShader deprecation notice(s)" % browser.allowed)
        finally:
            browser.close()
    elif mode in ("errors", "models"):
        kanesim, scenes, tests, work = sys.argv[2:6]
        shutil.rmtree(work, ignore_errors=True)
        os.makedirs(work)
        (check_errors if mode == "errors" else check_models)(kanesim, scenes, tests, work)
    else:
        fail("unknown mode " + mode)
    print("PASS")


if __name__ == "__main__":
    main()
