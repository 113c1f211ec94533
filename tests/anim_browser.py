#!/usr/bin/python3
"""Drive one of limber animate's pages in headless Chromium as a person would, for
tests/cli_animate.sh: Debian's python3 only, the DevTools protocol over --remote-debugging-pipe
(no network port, no package).

  anim_browser.py PAGE.html OUT_PREFIX

loads the page at 1100 x 900 and fails (exit 1) on any script exception or console message,
then: clicks into the time slider at 40 % of its track (the page must go to about 40 % of its
frames), presses the right arrow key three times on it (exactly three frames on), clicks Play and
waits (the frame must advance), clicks Pause, and takes a screenshot after the click and one after
moving the slider to 80 % (OUT_PREFIX-a.png, OUT_PREFIX-b.png). What it saw is printed.
Chromium's own GPU-emulation notes ("GL Driver Message") are not the page's and are ignored.
"""
import base64
import json
import os
import select
import subprocess
import sys
import tempfile
import time

page, prefix = os.path.abspath(sys.argv[1]), sys.argv[2]
problems = []


class Browser:
    def __init__(self):
        self.profile = tempfile.mkdtemp(prefix="anim_browser_")
        to_child_r, self.to_child = os.pipe()
        self.from_child, from_child_w = os.pipe()

        def fds():
            # the pipe's ends become fds 3 and 4, inheritable (os.dup2's default); copied out of
            # the way first, since os.pipe may have handed out 3 or 4 itself, close-on-exec
            a, b = os.dup(to_child_r), os.dup(from_child_w)
            os.dup2(a, 3)
            os.dup2(b, 4)

        self.proc = subprocess.Popen(
            ["chromium", "--headless", "--no-sandbox", "--disable-gpu", "--use-angle=swiftshader",
             "--enable-unsafe-swiftshader", "--remote-debugging-pipe", "--no-first-run",
             "--user-data-dir=" + self.profile, "--window-size=1100,900", "about:blank"],
            close_fds=False, preexec_fn=fds,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_child_r)
        os.close(from_child_w)
        self.buf, self.next_id, self.events, self.session = b"", 0, [], None

    def send(self, method, params=None, timeout=60):
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params or {}}
        if self.session:
            msg["sessionId"] = self.session
        os.write(self.to_child, json.dumps(msg).encode() + b"\0")
        while True:
            m = self.read(timeout)
            if m.get("id") == self.next_id:
                if "error" in m:
                    raise SystemExit(f"FAIL: {method}: {m['error']}")
                return m.get("result", {})

    def read(self, timeout):
        end = time.time() + timeout
        while b"\0" not in self.buf:
            left = end - time.time()
            if left <= 0 or not select.select([self.from_child], [], [], left)[0]:
                raise SystemExit("FAIL: chromium did not answer in time")
            chunk = os.read(self.from_child, 1 << 20)
            if not chunk:
                raise SystemExit("FAIL: chromium closed its pipe")
            self.buf += chunk
        raw, self.buf = self.buf.split(b"\0", 1)
        m = json.loads(raw)
        if "method" in m:
            self.events.append(m)
            self.note(m)
        return m

    def note(self, m):
        p = m.get("params", {})
        if m["method"] == "Runtime.exceptionThrown":
            d = p["exceptionDetails"]
            problems.append("exception: " + d.get("exception", {}).get("description", d.get("text", "")))
        elif m["method"] == "Runtime.consoleAPICalled":
            text = " ".join(str(a.get("value", a.get("description", ""))) for a in p.get("args", []))
            if "GL Driver Message" not in text:
                problems.append(f"console.{p.get('type')}: {text}")
        elif m["method"] == "Log.entryAdded":
            e = p["entry"]
            if e.get("level") in ("error", "warning") and "GL Driver Message" not in e.get("text", ""):
                problems.append(f"log {e.get('level')}: {e.get('text')} {e.get('url', '')}")

    def wait_event(self, method, timeout=60):
        end = time.time() + timeout
        while True:
            for i, e in enumerate(self.events):
                if e["method"] == method:
                    del self.events[i]
                    return e
            self.read(max(end - time.time(), 0.01))

    def js(self, expr):
        r = self.send("Runtime.evaluate", {"expression": expr, "returnByValue": True})
        if "exceptionDetails" in r:
            raise SystemExit(f"FAIL: {expr}: {r['exceptionDetails']}")
        return r["result"].get("value")

    def click(self, x, y):
        for kind in ("mousePressed", "mouseReleased"):
            self.send("Input.dispatchMouseEvent",
                      {"type": kind, "x": x, "y": y, "button": "left", "clickCount": 1})

    def key(self, name, code):
        for kind in ("keyDown", "keyUp"):
            self.send("Input.dispatchKeyEvent", {"type": kind, "key": name, "code": name,
                                                 "windowsVirtualKeyCode": code})

    def screenshot(self, path):
        data = self.send("Page.captureScreenshot", {"format": "png"})["data"]
        with open(path, "wb") as f:
            f.write(base64.b64decode(data))

    def close(self):
        try:
            self.session = None
            self.send("Browser.close", timeout=10)
        except SystemExit:
            pass
        try:
            self.proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            self.proc.kill()
        subprocess.run(["rm", "-rf", self.profile])


def state(b):
    return b.js("[document.body.dataset.status, Number(document.body.dataset.frame), "
                "document.getElementById('time').textContent]")


def settle(b, timeout=60):
    """wait for the page to draw (data-status no longer 'loading')"""
    end = time.time() + timeout
    while time.time() < end:
        s = state(b)
        if s[0] and s[0] != "loading":
            return s
        time.sleep(0.2)
    raise SystemExit("FAIL: the page never drew (data-status stays 'loading')")


def main():
    b = Browser()
    try:
        target = b.send("Target.createTarget", {"url": "about:blank"})["targetId"]
        b.session = b.send("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        for m in ("Page.enable", "Runtime.enable", "Log.enable"):
            b.send(m)
        b.send("Emulation.setDeviceMetricsOverride",
               {"width": 1100, "height": 900, "deviceScaleFactor": 1, "mobile": False})
        b.send("Page.navigate", {"url": "file://" + page})
        b.wait_event("Page.loadEventFired")
        s = settle(b)
        print("loaded:", s)
        if s[0] != "ok":
            problems.append("the page says " + str(s[0]))
        n = b.js("limber.data.t.length")
        # pause, whatever the page does on its own
        if b.js("document.getElementById('play').textContent") == "Pause":
            b.js("document.getElementById('play').click()")
        r = b.js("(function(){var r=document.getElementById('slider').getBoundingClientRect();"
                 "return [r.left, r.top, r.width, r.height];})()")
        x, y = r[0] + 0.4 * r[2], r[1] + r[3] / 2
        b.click(x, y)
        time.sleep(0.3)
        s1 = state(b)
        print(f"click at 40% of the slider: frame {s1[1]} of {n}, {s1[2]}")
        if not abs(s1[1] - 0.4 * (n - 1)) <= 0.04 * n:
            problems.append(f"a click at 40% of the slider went to frame {s1[1]} of {n}")
        b.screenshot(prefix + "-a.png")
        for _ in range(3):
            b.key("ArrowRight", 39)
        time.sleep(0.3)
        s2 = state(b)
        print(f"three steps right: frame {s2[1]}, {s2[2]}")
        if s2[1] != s1[1] + 3:
            problems.append(f"three arrow keys went from frame {s1[1]} to {s2[1]}")
        if s2[2] == s1[2]:
            problems.append("the time shown did not change with the slider")
        play = b.js("(function(){var r=document.getElementById('play').getBoundingClientRect();"
                    "return [r.left + r.width / 2, r.top + r.height / 2];})()")
        b.click(*play)
        time.sleep(2.0)
        s3 = state(b)
        b.click(*play)
        label = b.js("document.getElementById('play').textContent")
        print(f"played 2 s: frame {s3[1]}; the button now says {label}")
        if s3[1] == s2[1]:
            problems.append("Play did not advance the frame")
        if label != "Play":
            problems.append(f"after Pause the button says {label}")
        b.click(r[0] + 0.8 * r[2], y)
        time.sleep(0.3)
        s4 = state(b)
        print(f"click at 80%: frame {s4[1]}, {s4[2]}")
        b.screenshot(prefix + "-b.png")
        if state(b)[0] != "ok":
            problems.append("the page ended in " + str(state(b)[0]))
    finally:
        b.close()
    for p in problems:
        print("FAIL:", p)
    return 1 if problems else 0


sys.exit(main())
