"""Opens the live page in headless Chromium and checks what it shows (scripts/live_page.sh).

  python3 scripts/check_page.py URL OUTDIR

Chromium is driven over its DevTools pipe (`--remote-debugging-pipe`): the page is opened at
URL and read every 0.25 s (at most 30 s) until a fleet's status line shows its robots; one
second later, so that a second key's fleet would have stepped onto it too, the screenshot
(OUTDIR/page.png) and the DOM (OUTDIR/page.html) are taken at the same moment. The
screenshot must show the first three robots' colours (the page's palette: #e6194b, #3cb44b,
#4363d8), each on at least 20 pixels; the DOM must hold exactly one fleet (the key's own,
while a second key's fleet runs beside it) with a status line of its 5 robots.
"""
import base64
import json
import os
import re
import select
import struct
import subprocess
import sys
import tempfile
import time
import zlib

COLOURS = {"#e6194b": (0xE6, 0x19, 0x4B), "#3cb44b": (0x3C, 0xB4, 0x4B), "#4363d8": (0x43, 0x63, 0xD8)}
WIDTH, HEIGHT = 1000, 620
POLL_S, WAIT_S, SETTLE_S = 0.25, 30.0, 1.0
# what the page shows: its fleets' count, their status lines and the connection's state
SHOWN = ("JSON.stringify({fleets: document.querySelectorAll('.fleet').length,"
         " status: [...document.querySelectorAll('.fleet .status')].map(e => e.textContent),"
         " state: document.getElementById('state').textContent})")


class Browser:
    """A headless Chromium and one page of it, spoken to over the DevTools pipe."""

    def __init__(self, profile, log):
        to_browser_r, self.to_browser = os.pipe()
        self.from_browser, from_browser_w = os.pipe()

        def fds():
            os.dup2(to_browser_r, 3)
            os.dup2(from_browser_w, 4)

        self.proc = subprocess.Popen(
            ["chromium", "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
             "--no-first-run", "--disable-background-networking", "--disable-component-update",
             "--disable-sync", f"--user-data-dir={profile}", f"--window-size={WIDTH},{HEIGHT}",
             "--remote-debugging-pipe", "about:blank"],
            preexec_fn=fds, pass_fds=(3, 4), stdout=subprocess.DEVNULL,
            stderr=log)
        os.close(to_browser_r)
        os.close(from_browser_w)
        self.next_id, self.buf, self.session = 0, b"", None

    def call(self, method, params=None, session=True, timeout_s=20.0):
        """Sends one command and returns its result; exits on an error or no answer."""
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params or {}}
        if session and self.session:
            msg["sessionId"] = self.session
        os.write(self.to_browser, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout_s
        while True:
            while b"\0" in self.buf:
                raw, self.buf = self.buf.split(b"\0", 1)
                reply = json.loads(raw)
                if reply.get("id") == self.next_id:
                    if "error" in reply:
                        sys.exit(f"live page: Chromium refused {method}: {reply['error']}")
                    return reply.get("result", {})
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([self.from_browser], [], [], left)[0]:
                sys.exit(f"live page: Chromium did not answer {method} within {timeout_s} s")
            chunk = os.read(self.from_browser, 1 << 20)
            if not chunk:
                sys.exit(f"live page: Chromium closed its pipe during {method}")
            self.buf += chunk

    def open(self, url):
        """Attaches to the browser's page and navigates it to `url` at the shot's size."""
        targets = self.call("Target.getTargets", session=False)["targetInfos"]
        page = next(t for t in targets if t["type"] == "page")
        self.session = self.call("Target.attachToTarget",
                                 {"targetId": page["targetId"], "flatten": True},
                                 session=False)["sessionId"]
        self.call("Emulation.setDeviceMetricsOverride",
                  {"width": WIDTH, "height": HEIGHT, "deviceScaleFactor": 1, "mobile": False})
        self.call("Page.navigate", {"url": url})

    def shown(self):
        """What the page shows now (SHOWN), or None before its script has run."""
        value = self.call("Runtime.evaluate", {"expression": SHOWN, "returnByValue": True})
        text = value.get("result", {}).get("value")
        return json.loads(text) if isinstance(text, str) else None

    def close(self):
        try:
            self.call("Browser.close", session=False, timeout_s=5.0)
        except SystemExit:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


def capture(url, out):
    """Opens `url`, waits for a fleet's status line, and writes page.png and page.html."""
    with tempfile.TemporaryDirectory() as profile, open(os.path.join(out, "chromium.log"), "wb") as log:
        browser = Browser(profile, log)
        try:
            browser.open(url)
            deadline, shown = time.monotonic() + WAIT_S, None
            while time.monotonic() < deadline:
                shown = browser.shown()
                if shown and any("robots " in s for s in shown["status"]):
                    break
                time.sleep(POLL_S)
            else:
                sys.exit(f"live page: no fleet's status line within {WAIT_S} s; the page showed {shown}")
            time.sleep(SETTLE_S)
            shot = browser.call("Page.captureScreenshot", {"format": "png"})["data"]
            dom = browser.call("Runtime.evaluate", {"expression": "document.documentElement.outerHTML",
                                                    "returnByValue": True})["result"]["value"]
        finally:
            browser.close()
    with open(os.path.join(out, "page.png"), "wb") as f:
        f.write(base64.b64decode(shot))
    with open(os.path.join(out, "page.html"), "w", encoding="utf-8") as f:
        f.write(dom)


def pixels(path):
    """The RGB pixels of an 8-bit RGB or RGBA, non-interlaced PNG, row by row."""
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        sys.exit(f"{path}: not a PNG")
    pos, idat, head = 8, b"", None
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            head = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    width, height, depth, ctype, _, _, interlace = head
    if depth != 8 or ctype not in (2, 6) or interlace:
        sys.exit(f"{path}: an 8-bit RGB(A) non-interlaced PNG is needed")
    bpp = 3 if ctype == 2 else 4
    raw, stride, prev, out = zlib.decompress(idat), width * bpp, bytearray(width * bpp), []
    for y in range(height):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        out.append(line)
        prev = line
    return width, height, bpp, out


def check(png, html):
    """Exits with the reason when the screenshot or the DOM is not what the page must show."""
    width, height, bpp, rows = pixels(png)
    counts = dict.fromkeys(COLOURS, 0)
    for line in rows:
        for x in range(width):
            r, g, b = line[x * bpp], line[x * bpp + 1], line[x * bpp + 2]
            for name, (cr, cg, cb) in COLOURS.items():
                if abs(r - cr) <= 8 and abs(g - cg) <= 8 and abs(b - cb) <= 8:
                    counts[name] += 1
    dom = open(html, encoding="utf-8", errors="replace").read()
    fleets = len(re.findall(r'class="fleet"', dom))
    robots = re.findall(r"robots (\d+)", dom)
    print(f"live page: {width}x{height} screenshot, robot colour pixels {counts}; "
          f"{fleets} fleet on the page, robots {robots}")
    bad = [name for name, n in counts.items() if n < 20]
    if bad:
        sys.exit(f"live page: the robots' colours {bad} are not in the screenshot")
    if fleets != 1:
        sys.exit(f"live page: {fleets} fleets shown for one key's one fleet")
    if robots != ["5"]:
        sys.exit(f"live page: the status line shows robots {robots}, not 5")


def main():
    url, out = sys.argv[1], sys.argv[2]
    capture(url, out)
    check(os.path.join(out, "page.png"), os.path.join(out, "page.html"))


if __name__ == "__main__":
    main()
