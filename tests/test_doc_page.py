"""Each FMU's documentation/index.html, opened in a real browser: Debian's
chromium, headless and offline, from the unzipped FMU, driven through the
DevTools protocol (websocket-client). Every image loads, every link resolves
inside the FMU, the MathML is there and laid out, nothing is fetched from
outside, no console error. A screenshot of each page at 1280 px width goes to
results/doc-<id>.png (the whole page) and results/doc-<id>-top.png (the first
screen)."""

import base64
import json
import pathlib
import re
import shutil
import subprocess
import time
import urllib.parse
import zipfile

import pytest
import websocket

from conftest import PACKED, ROOT

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
RESULTS = ROOT / "results"
WIDTH = 1280


class Browser:
    """One headless chromium with one page, spoken to over the DevTools protocol."""

    def __init__(self, profile: pathlib.Path):
        self.proc = subprocess.Popen(
            [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
             "--disable-extensions", "--no-first-run", "--disable-sync", "--disable-component-update",
             "--remote-debugging-port=0", f"--user-data-dir={profile}", f"--window-size={WIDTH},900",
             "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        url, deadline = None, time.monotonic() + 30
        while url is None and time.monotonic() < deadline:
            line = self.proc.stderr.readline()
            if not line and self.proc.poll() is not None:
                break
            m = re.search(r"DevTools listening on (ws://\S+)", line)
            url = m and m.group(1)
        if url is None:
            self.proc.kill()
            raise RuntimeError("chromium did not start its DevTools endpoint")
        self.ws = websocket.create_connection(url, timeout=30)
        self.next_id, self.events = 0, []
        target = self.call("Target.createTarget", url="about:blank")["targetId"]
        self.session = self.call("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]
        for domain in ("Page", "Runtime", "Log", "Network"):
            self.call(f"{domain}.enable", session=True)
        # Offline: any request that is not a local file fails, and is recorded.
        self.call("Network.emulateNetworkConditions", session=True, offline=True, latency=0,
                  downloadThroughput=-1, uploadThroughput=-1)
        self.call("Emulation.setDeviceMetricsOverride", session=True, width=WIDTH, height=900,
                  deviceScaleFactor=1, mobile=False)

    def call(self, method, session=False, **params):
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params}
        if session:
            msg["sessionId"] = self.session
        self.ws.send(json.dumps(msg))
        while True:
            reply = json.loads(self.ws.recv())
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self.events.append(reply)

    def wait_for(self, method, timeout=20):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if any(e.get("method") == method for e in self.events):
                return
            self.events.append(json.loads(self.ws.recv()))
        raise TimeoutError(method)

    def evaluate(self, expression):
        res = self.call("Runtime.evaluate", session=True, expression=expression, returnByValue=True)
        if "exceptionDetails" in res:
            raise RuntimeError(res["exceptionDetails"])
        return res["result"]["value"]

    def close(self):
        try:
            self.ws.close()
        finally:
            self.proc.kill()
            self.proc.wait(timeout=10)


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    if CHROMIUM is None:
        pytest.fail("chromium is missing: run scripts/setup.sh as root (apt-get install chromium)")
    b = Browser(tmp_path_factory.mktemp("chromium-profile"))
    yield b
    b.close()


# What the page reports of itself, read once it has loaded.
PROBE = """JSON.stringify({
  images: [...document.images].map(i => ({src: i.src, complete: i.complete, w: i.naturalWidth})),
  links: [...document.querySelectorAll('a[href]')].map(a => a.href),
  ids: [...document.querySelectorAll('[id]')].map(e => e.id),
  math: [...document.querySelectorAll('math')].map(m => m.getBoundingClientRect().width),
  mathml: document.querySelector('math') ? document.querySelector('math').namespaceURI : null,
  scripts: document.scripts.length,
  width: document.documentElement.scrollWidth,
  overflowing: [...document.querySelectorAll('.wide, pre')].filter(e => e.scrollWidth > e.clientWidth + 1)
    .map(e => e.textContent.slice(0, 60)),
  height: document.documentElement.scrollHeight,
})"""


@pytest.mark.parametrize("ident", sorted(PACKED))
def test_page_in_a_browser(browser, ident, tmp_path):
    root = tmp_path / ident
    with zipfile.ZipFile(PACKED[ident][1]) as z:
        z.extractall(root)
    page = root / "documentation" / "index.html"
    browser.events.clear()
    browser.call("Page.navigate", session=True, url=page.as_uri())
    browser.wait_for("Page.loadEventFired")
    info = json.loads(browser.evaluate(PROBE))

    # Nothing but files of the FMU was requested.
    requested = [e["params"]["request"]["url"] for e in browser.events
                 if e.get("method") == "Network.requestWillBeSent"]
    assert requested and all(u.startswith(root.as_uri()) for u in requested), requested
    # No console error, no exception, no failed load.
    errors = [e for e in browser.events
              if (e.get("method") == "Runtime.consoleAPICalled" and e["params"]["type"] == "error")
              or e.get("method") == "Runtime.exceptionThrown"
              or (e.get("method") == "Log.entryAdded" and e["params"]["entry"]["level"] == "error")
              or e.get("method") == "Network.loadingFailed"]
    assert not errors, errors
    assert info["scripts"] == 0, "the page must not carry JavaScript"

    # Every image loads.
    assert info["images"], "the page shows no figure"
    for img in info["images"]:
        assert img["complete"] and img["w"] > 0, img
    # Every link resolves inside the FMU: an anchor of the page, or a file of the FMU.
    for href in info["links"]:
        url = urllib.parse.urlsplit(href)
        assert url.scheme == "file", href
        target = pathlib.Path(urllib.parse.unquote(url.path)).resolve()
        assert target.is_relative_to(root.resolve()) and target.is_file(), href
        if url.fragment:
            assert target == page.resolve() and url.fragment in info["ids"], href
    # The MathML is there, as MathML, and laid out.
    assert len(info["math"]) >= 3 and all(w > 0 for w in info["math"]), info["math"]
    assert info["mathml"] == "http://www.w3.org/1998/Math/MathML"
    # It reads at 1280 px: nothing wider than the window.
    assert info["width"] <= WIDTH, f"the page is {info['width']} px wide"
    assert not info["overflowing"], f"blocks wider than the page: {info['overflowing']}"

    RESULTS.mkdir(exist_ok=True)
    top = browser.call("Page.captureScreenshot", session=True, format="png")
    (RESULTS / f"doc-{ident}-top.png").write_bytes(base64.b64decode(top["data"]))
    full = browser.call("Page.captureScreenshot", session=True, format="png", captureBeyondViewport=True,
                        clip={"x": 0, "y": 0, "width": WIDTH, "height": info["height"], "scale": 1})
    (RESULTS / f"doc-{ident}.png").write_bytes(base64.b64decode(full["data"]))


@pytest.mark.parametrize("ident", sorted(PACKED))
def test_page_content(ident):
    """The page holds what an importer's user needs first: the paper by its
    title (the servo models), the equations, the variables by causality, the
    interfaces and status policy, the figures and the reference result."""
    with zipfile.ZipFile(PACKED[ident][1]) as z:
        html = z.read("documentation/index.html").decode()
        names = set(z.namelist())
    for section in ("model", "equations", "interfaces", "figures", "reference", "variables", "files"):
        assert f'<section id="{section}">' in html, section
    assert "<script" not in html.lower() and "http://" not in html and "https://" not in html
    assert '<math display="block">' in html
    assert "fmi2Error" in html
    if ident != "Dahlquist":
        assert ("<em>Control of a hydraulic servo system using sliding mode with an integral and "
                "realizable reference compensation</em>") in " ".join(html.split())
        assert "fmi2Warning" in html and "Recovering from the Error state" in html
        assert '<section id="notes">' in html
    for src in re.findall(r'<img src="([^"]+)"', html):
        assert f"documentation/{src}" in names, src
    assert f"documentation/reference/{ident}_ref.csv" in names


CRATES = {"HydraulicServo": "fmu-plant", "IntegralSMC": "fmu-controller", "Dahlquist": "fmu-dahlquist"}


@pytest.mark.parametrize("ident", sorted(PACKED))
def test_figures_and_references_are_the_committed_ones(ident):
    """The packer ships <crate>/documentation/{figures,reference}/ as they are
    committed (scripts/doc-figures.py writes them), and each figure stays small."""
    source = ROOT / CRATES[ident] / "documentation"
    committed = sorted(str(p.relative_to(source)) for p in source.rglob("*")
                       if p.is_file() and p.parent != source)
    with zipfile.ZipFile(PACKED[ident][1]) as z:
        shipped = sorted(n.removeprefix("documentation/") for n in z.namelist()
                         if n.startswith(("documentation/figures/", "documentation/reference/")))
        assert shipped == committed
        for name in shipped:
            assert z.read(f"documentation/{name}") == (source / name).read_bytes(), name
            if name.endswith(".png"):
                assert len(z.read(f"documentation/{name}")) < 100_000, name
