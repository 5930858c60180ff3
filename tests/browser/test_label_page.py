#!/usr/bin/env python3
"""The labelling page (`hybridloc-map label`, docs/labelling.md) in a real browser: headless Chromium
driven by Selenium (Debian's chromium, chromium-driver, python3-selenium: scripts/deps.sh browser).

A walk of the built-in home recorded by the firmware (hybridloc-sim walk -> hybridloc-fw --board sim
--record-dir), the page opened on it; a polygon drawn with mouse clicks around an object's features on
one view, labelled and saved; labels.json checked; the map built from it holds the object and the
firmware recognizes it at that node. Then: the twin and too-few-features warnings, the map tab, a wrong
token, a foreign Host, paths outside the served set and an oversized body refused, a stale save refused
with nothing lost, a malformed labels file shown by name.

Usage: test_label_page.py --map BIN --sim BIN --fw BIN [--screenshot PNG] [--keep DIR]
Prints CppUTest-style totals (the lines .ci/run counts). Exit 0 passed, 1 failed. Without chromium,
chromedriver or selenium the browser tests are reported skipped (SKIPPED: lines) and the server's are run
without a browser: the same polygon saved through the API, the map and the localize, the refusals.
"""
import argparse
import http.client
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import traceback
import urllib.parse

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
DRIVER = shutil.which("chromedriver") or ("/usr/bin/chromedriver" if os.path.exists("/usr/bin/chromedriver") else None)

CHECKS = 0


def check(cond, what):
    global CHECKS
    CHECKS += 1
    if not cond:
        raise AssertionError(what)


def run(cmd, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        raise AssertionError("%s failed (%d): %s" % (" ".join(cmd), r.returncode, r.stderr[-2000:]))
    return r.stdout


def record_walk(args, work):
    """The built-in home walked by the firmware: walk.mcap, and the node points (world frame)."""
    walk = os.path.join(work, "walk.jsonl")
    run([args.sim, "walk", "--builtin", "home", "--out", walk, "--path", "walk.mcap"])
    with open(walk) as f:
        requests = [json.loads(line) for line in f if line.strip()]
    points, last = {}, None
    for r in requests:
        if r.get("cmd") == "sim_place":
            last = r
        elif r.get("cmd") == "record_node" and r["name"] not in points:
            points[r["name"]] = last
    # The firmware boots on a map (any: recording needs none of it): the simulator's of the same home.
    rec = os.path.join(work, "record.rec")
    boot = os.path.join(work, "boot.map")
    run([args.sim, "record", "--builtin", "home", "--out", rec])
    run([args.map, "build", "--recording", rec, "--out", boot])
    with open(walk) as f:
        out = subprocess.run([args.fw, "--board", "sim", "--sim-world", "home", "--map", boot, "--record-dir", work,
                              "--stdio"],
                             stdin=f, capture_output=True, text=True, timeout=600)
    check(out.returncode == 0, "the recording walk: " + out.stderr[-2000:])
    check(os.path.exists(os.path.join(work, "walk.mcap")), "the firmware wrote walk.mcap")
    # What a careful person would draw (the object-id image): where to draw in the page.
    truth = os.path.join(work, "truth.json")
    run([args.sim, "label-truth", "--builtin", "home", "--recording", os.path.join(work, "walk.mcap"), "--out", truth])
    with open(truth) as f:
        return points, json.load(f)


class Server:
    def __init__(self, binary, recording, labels):
        self.proc = subprocess.Popen([binary, "label", recording, "--labels", labels], stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, text=True)
        self.url = self.proc.stdout.readline().strip()
        if not self.url.startswith("http://127.0.0.1:"):
            raise AssertionError("the first line is not the URL: %r %s" % (self.url, self.proc.stderr.read()))
        u = urllib.parse.urlsplit(self.url)
        self.host, self.port = u.hostname, u.port
        self.token = urllib.parse.parse_qs(u.query)["token"][0]

    def request(self, method, path, body=None, headers=None, host=None, token=True):
        c = http.client.HTTPConnection(self.host, self.port, timeout=30)
        h = {"Host": host or "127.0.0.1:%d" % self.port}
        if token:
            h["X-Hybridloc-Token"] = self.token
        h.update(headers or {})
        c.putrequest(method, path, skip_host=True, skip_accept_encoding=True)
        for k, v in h.items():
            c.putheader(k, v)
        data = body.encode() if isinstance(body, str) else body
        if data is not None:
            c.putheader("Content-Length", str(len(data)))
        c.endheaders(data)
        r = c.getresponse()
        out = (r.status, r.read())
        c.close()
        return out

    def stop(self):
        self.proc.send_signal(signal.SIGINT)
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            raise AssertionError("the server did not stop on SIGINT")
        return self.proc.returncode


def pick_object(truth, points):
    """The object of the truth labels with the most vertices' box area at a node of its own label."""
    nodes_of = {}
    for n in truth["nodes"]:
        for v in n["views"]:
            for o in v["objects"]:
                nodes_of.setdefault(o["label"], set()).add(n["name"])
    best = None
    for n in truth["nodes"]:
        if n["name"] not in points:
            continue
        for v in n["views"]:
            for o in v["objects"]:
                if len(nodes_of[o["label"]]) != 1:
                    continue
                xs = [p[0] for p in o["polygon_px"]]
                ys = [p[1] for p in o["polygon_px"]]
                area = (max(xs) - min(xs)) * (max(ys) - min(ys))
                if best is None or area > best[0]:
                    best = (area, n["name"], v["view"], o)
    check(best is not None, "the truth labels have an object of a label seen at one node")
    return best[1], best[2], best[3]


def features_inside(rec, node, view, poly):
    def inside(u, v):
        c = False
        j = len(poly) - 1
        for i in range(len(poly)):
            (xi, yi), (xj, yj) = poly[i], poly[j]
            if (yi > v) != (yj > v) and u < (xj - xi) * (v - yi) / (yj - yi) + xi:
                c = not c
            j = i
        return c
    n = next(x for x in rec["nodes"] if x["name"] == node)
    return sum(1 for f in n["views"][view]["features"] if inside(f[0], f[1]))


def make_driver():
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    o = webdriver.ChromeOptions()
    o.binary_location = CHROMIUM
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--window-size=1600,1000"):
        o.add_argument(a)
    return webdriver.Chrome(service=Service(DRIVER), options=o)


def wait_for(fn, what, timeout=20):
    end = time.time() + timeout
    while time.time() < end:
        try:
            v = fn()
            if v:
                return v
        except Exception:  # the page is not there yet
            pass
        time.sleep(0.1)
    raise AssertionError("timed out waiting for " + what)


def open_view(driver, node_index, view):
    driver.find_element("id", "thumb-%d-%d" % (node_index, view)).click()
    wait_for(lambda: driver.execute_script("return app.node === %d && app.view === %d && app.image !== null "
                                           "&& document.getElementById('canvas').width === app.image.naturalWidth"
                                           % (node_index, view)), "the view's image")


def click_at(driver, canvas, points):
    """Mouse clicks at image pixels (zoom 1: canvas pixels); Selenium 4 offsets are from the centre."""
    from selenium.webdriver.common.action_chains import ActionChains
    w, h = canvas.size["width"], canvas.size["height"]
    for x, y in points:
        ActionChains(driver).move_to_element_with_offset(canvas, int(x - w / 2), int(y - h / 2)).click().perform()


def drag_box(driver, canvas, a, b):
    from selenium.webdriver.common.action_chains import ActionChains
    w, h = canvas.size["width"], canvas.size["height"]
    ActionChains(driver).move_to_element_with_offset(canvas, int(a[0] - w / 2), int(a[1] - h / 2)).click_and_hold() \
        .move_to_element_with_offset(canvas, int(b[0] - w / 2), int(b[1] - h / 2)) \
        .release().perform()


def warnings(driver, kind):
    return [e.text for e in driver.find_elements("css selector", "#warnings li[data-kind='%s']" % kind)]


def hexagon(ctx, img_w, img_h):
    """Six points around the object's outline (the truth's box, corners cut a little)."""
    obj = ctx["target"][2]
    xs = [p[0] for p in obj["polygon_px"]]
    ys = [p[1] for p in obj["polygon_px"]]
    x0, x1 = max(1, min(xs) - 4), min(img_w - 2, max(xs) + 4)
    y0, y1 = max(1, min(ys) - 4), min(img_h - 2, max(ys) + 4)
    cy = (y0 + y1) / 2
    return [(x0, cy), (x0 + 2, y0), (x1 - 2, y0), (x1, cy), (x1 - 2, y1), (x0 + 2, y1)]


def check_saved_map_localize(ctx, poly):
    """labels.json holds the one polygon; its map has the object; the firmware recognizes it there."""
    node, view, label = ctx["target"][0], ctx["target"][1], ctx["label"]
    with open(ctx["labels"]) as f:
        saved = json.load(f)
    check(saved["format"] == "hybridloc-labels" and saved["version"] == 1, "format and version")
    check([n["name"] for n in saved["nodes"]] == [node], "the node: %r" % saved["nodes"])
    v = saved["nodes"][0]["views"]
    check(len(v) == 1 and v[0]["view"] == view, "the view %d: %r" % (view, v))
    o = v[0]["objects"]
    check(len(o) == 1 and o[0]["label"] == label and len(o[0]["polygon_px"]) == 6, "the object: %r" % o)
    for (px, py), (ex, ey) in zip(o[0]["polygon_px"], poly):
        check(abs(px - ex) <= 1.5 and abs(py - ey) <= 1.5, "vertex %r near %r" % ((px, py), (ex, ey)))
    m = os.path.join(ctx["work"], "labelled.map")
    run([ctx["args"].map, "build", "--recording", ctx["recording"], "--labels", ctx["labels"], "--out", m])
    info = json.loads(run([ctx["args"].map, "info", m, "--json"]))
    mapped = [x["label"] for n in info["nodes"] if n["name"] == node for x in n["objects"]]
    check(label in mapped, "the map's node %s has %s: %r" % (node, label, mapped))
    p = ctx["points"][node]
    req = json.dumps({"cmd": "sim_place", "x_mm": p["x_mm"], "y_mm": p["y_mm"], "theta_deg": p.get("theta_deg", 0)})
    out = subprocess.run([ctx["args"].fw, "--board", "sim", "--sim-world", "home", "--map", m, "--stdio"],
                         input=req + '\n{"cmd":"localize"}\n{"cmd":"stop"}\n', capture_output=True, text=True,
                         timeout=300)
    answers = [json.loads(line) for line in out.stdout.splitlines() if line.strip().startswith("{")]
    loc = [a for a in answers if "recognized" in a]
    check(loc, "a localize answer: %s %s" % (out.stdout[-1000:], out.stderr[-1000:]))
    check(label in loc[-1]["recognized"], "recognized at %s: %r" % (node, loc[-1]))
    ctx["localize"] = loc[-1]


def test_label_and_localize(ctx):
    """Draw, label, save in the page; the map holds the object; the firmware recognizes it at that node."""
    d, srv, rec = ctx["driver"], ctx["server"], ctx["rec"]
    node, view = ctx["target"][0], ctx["target"][1]
    ni = [n["name"] for n in rec["nodes"]].index(node)
    d.get(srv.url)
    wait_for(lambda: d.execute_script("return document.body.dataset.ready === '1'"), "the page")
    open_view(d, ni, view)
    img_w, img_h = d.execute_script("return [app.image.naturalWidth, app.image.naturalHeight]")
    poly = hexagon(ctx, img_w, img_h)
    label = ctx["label"]
    box = d.find_element("id", "label-input")
    box.clear()
    box.send_keys(label)
    canvas = d.find_element("id", "canvas")
    click_at(d, canvas, poly + [poly[0]])  # the first point again closes it
    objs = d.execute_script("return currentObjects(false)")
    check(len(objs) == 1 and objs[0]["label"] == label, "one polygon labelled %s: %r" % (label, objs))
    expected = features_inside(rec, node, view, objs[0]["polygon_px"])
    check(expected >= rec["min_features"], "the polygon holds %d features (>= %d)" % (expected, rec["min_features"]))
    inside_text = d.find_element("id", "inside").text
    check(inside_text.startswith("%d features inside" % expected), "the page counts %d: %r" % (expected, inside_text))
    check(not warnings(d, "few"), "no too-few warning for a full object")
    d.find_element("id", "save").click()
    wait_for(lambda: "saved (revision 1)" in d.find_element("id", "status").text, "the save")
    if ctx["screenshot"]:
        d.save_screenshot(ctx["screenshot"])
    check_saved_map_localize(ctx, poly)


def test_save_by_http(ctx):
    """Without a browser: the same polygon saved through the API, then the same checks."""
    srv, node, view = ctx["server"], ctx["target"][0], ctx["target"][1]
    s, png = srv.request("GET", "/api/image?node=%s&view=%d" % (urllib.parse.quote(node), view))
    check(s == 200 and png[:8] == b"\x89PNG\r\n\x1a\n", "the view's image is a PNG: %d" % s)
    w, h = int.from_bytes(png[16:20], "big"), int.from_bytes(png[20:24], "big")
    poly = [[x, y] for x, y in hexagon(ctx, w, h)]
    labels = {"format": "hybridloc-labels", "version": 1,
              "nodes": [{"name": node, "views": [{"view": view, "objects": [{"label": ctx["label"], "polygon_px": poly}]}]}]}
    s, body = srv.request("POST", "/api/labels", body=json.dumps({"revision": 0, "labels": labels}))
    check(s == 200 and json.loads(body)["revision"] == 1, "saved: %d %r" % (s, body))
    check_saved_map_localize(ctx, poly)


def test_warnings_and_map_tab(ctx):
    """The same label at a second node: the twin warning names both; a tiny box: too few features."""
    d, rec, label = ctx["driver"], ctx["rec"], ctx["label"]
    node = ctx["target"][0]
    other = next(i for i, n in enumerate(rec["nodes"]) if n["name"] != node and n["views"])
    open_view(d, other, 0)
    d.find_element("css selector", "button[data-tool='box']").click()
    box = d.find_element("id", "label-input")
    box.clear()
    box.send_keys(label)
    canvas = d.find_element("id", "canvas")
    w, h = d.execute_script("return [app.image.naturalWidth, app.image.naturalHeight]")
    drag_box(d, canvas, (10, 10), (w - 10, h - 10))
    twins = warnings(d, "twin")
    check(len(twins) == 1 and node in twins[0] and rec["nodes"][other]["name"] in twins[0],
          "the twin warning names %s and %s: %r" % (node, rec["nodes"][other]["name"], twins))
    box.clear()
    box.send_keys("tiny")
    # A 6-pixel box inside the big one, where no feature is.
    name = rec["nodes"][other]["name"]
    spot = next((x, y) for y in range(20, h - 30, 7) for x in range(20, w - 30, 7)
                if features_inside(rec, name, 0, [(x - 1, y - 1), (x + 7, y - 1), (x + 7, y + 7), (x - 1, y + 7)]) == 0)
    drag_box(d, canvas, spot, (spot[0] + 6, spot[1] + 6))
    few = warnings(d, "few")
    check(any('"tiny"' in x and "needs %d" % rec["min_features"] in x for x in few), "too few: %r" % few)
    overlap = warnings(d, "overlap")
    check(any('"tiny"' in x for x in overlap), "the tiny box overlaps the big one: %r" % overlap)
    # Undo twice: back to the saved labels (no twin).
    d.find_element("id", "undo").click()
    d.find_element("id", "undo").click()
    check(not warnings(d, "twin"), "undone: no twin")
    d.find_element("id", "tab-map").click()
    wait_for(lambda: "nodes" in d.find_element("id", "map-status").text, "the map", timeout=120)
    labels = [e.text for e in d.find_elements("css selector", "#map-svg text")]
    check(label in labels, "the map tab draws %s: %r" % (label, labels))
    check(len(d.find_elements("css selector", "#map-svg circle")) > 100, "the map tab draws scans")
    if ctx["map_screenshot"]:
        d.save_screenshot(ctx["map_screenshot"])


def test_refusals(ctx):
    """No token, a wrong token, a foreign Host, paths outside the set, a large body: refused."""
    srv = ctx["server"]
    ok, _ = srv.request("GET", "/api/recording")
    check(ok == 200, "with the token: %d" % ok)
    s, _ = srv.request("GET", "/api/recording", host="localhost:%d" % srv.port)
    check(s == 200, "Host localhost:PORT: %d" % s)
    s, _ = srv.request("GET", "/api/recording", token=False)
    check(s == 403, "without a token: %d" % s)
    s, _ = srv.request("GET", "/?token=" + "0" * 32, token=False)
    check(s == 403, "a wrong token: %d" % s)
    s, _ = srv.request("GET", "/api/labels", host="evil.example:%d" % srv.port)
    check(s == 403, "a foreign Host: %d" % s)
    s, _ = srv.request("GET", "/api/labels", host="127.0.0.1:1")
    check(s == 403, "another port in Host: %d" % s)
    for path in ("/../../../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd", "/label.js/../../map_tool.cpp",
                 "/label_page/label.js", "/index.html/..%2f..%2flabel_api.cpp", "/CMakeLists.txt"):
        s, body = srv.request("GET", path)
        check(s in (400, 404) and b"hybridloc" not in body and b"root:" not in body, "%s: %d" % (path, s))
    s, _ = srv.request("POST", "/api/labels", body="x" * (5 << 20))
    check(s == 413, "a 5 MB body: %d" % s)


def test_stale_save(ctx):
    """A save from a page that loaded an older revision: 409, and the file keeps the newer labels."""
    srv = ctx["server"]
    with open(ctx["labels"]) as f:
        before = f.read()
    other = {"format": "hybridloc-labels", "version": 1, "nodes": []}
    s, body = srv.request("POST", "/api/labels", body=json.dumps({"revision": 0, "labels": other}))
    check(s == 409, "a stale save: %d %r" % (s, body))
    check(b"stale revision 0" in body, "says why: %r" % body)
    with open(ctx["labels"]) as f:
        check(f.read() == before, "the file is unchanged")
    s, body = srv.request("GET", "/api/labels")
    check(json.loads(body)["revision"] == 1, "still revision 1")
    # The current revision saves; the previous file is kept as .bak.
    s, body = srv.request("POST", "/api/labels", body=json.dumps({"revision": 1, "labels": json.loads(before)}))
    check(s == 200 and json.loads(body)["revision"] == 2, "a current save: %d %r" % (s, body))
    with open(ctx["labels"] + ".bak") as f:
        check(f.read() == before, "the backup holds the previous version")
    d = ctx["driver"]
    if d is not None:  # the page still at revision 1: its save is refused, its edits stay on screen
        with open(ctx["labels"]) as f:
            current = f.read()
        kept = d.execute_script("return JSON.stringify(app.labels.nodes)")
        d.find_element("id", "save").click()
        banner = wait_for(lambda: d.find_element("id", "error").text, "the refusal in the page")
        check("Not saved: stale revision 1" in banner and "still here" in banner, "the banner: %r" % banner)
        check(d.execute_script("return JSON.stringify(app.labels.nodes)") == kept, "the page's edits kept")
        with open(ctx["labels"]) as f:
            check(f.read() == current, "the file is unchanged by the stale page")
    bad = json.loads(before)
    bad["nodes"][0]["name"] = "nowhere"
    s, body = srv.request("POST", "/api/labels", body=json.dumps({"revision": 2, "labels": bad}))
    check(s == 400 and b'node \\"nowhere\\" is not in the recording' in body, "an unknown node: %d %r" % (s, body))


def test_malformed_labels(ctx):
    """A labels file of an unknown version: the page shows the reader's error by name."""
    bad = os.path.join(ctx["work"], "bad.json")
    with open(bad, "w") as f:
        f.write('{"format": "hybridloc-labels", "version": 2, "nodes": []}')
    srv = Server(ctx["args"].map, ctx["recording"], bad)
    try:
        s, body = srv.request("GET", "/api/labels")
        err = json.loads(body).get("error", "")
        check(s == 200 and "unknown version 2" in err and "bad.json" in err, "the API names it: %r" % body)
        d = ctx["driver"]
        if d is None:
            return
        d.get(srv.url)
        text = wait_for(lambda: d.find_element("id", "error").text, "the error banner")
        check("unknown version 2" in text and "bad.json" in text, "the banner: %r" % text)
        check(len(d.find_elements("css selector", ".thumb")) > 0, "the views are still shown")
    finally:
        check(srv.stop() == 0, "the server exits 0 on SIGINT")


def browser_missing():
    if CHROMIUM is None or DRIVER is None:
        return "chromium or chromedriver not found (scripts/deps.sh browser)"
    try:
        import selenium  # noqa: F401
    except ImportError:
        return "python3-selenium not found (scripts/deps.sh browser)"
    return None


def setup(args, work, with_browser):
    points, truth = record_walk(args, work)
    ctx = {"args": args, "work": work, "points": points, "recording": os.path.join(work, "walk.mcap"),
           "labels": os.path.join(work, "labels.json"), "screenshot": args.screenshot,
           "map_screenshot": args.map_screenshot, "driver": None}
    ctx["target"] = pick_object(truth, points)
    ctx["label"] = "thing-" + ctx["target"][2]["label"]  # any name: what a person would type
    ctx["server"] = Server(args.map, ctx["recording"], ctx["labels"])
    s, body = ctx["server"].request("GET", "/api/recording")
    ctx["rec"] = json.loads(body)
    if with_browser:
        ctx["driver"] = make_driver()
    return ctx


def main():
    started = time.time()
    ap = argparse.ArgumentParser()
    ap.add_argument("--map", required=True)
    ap.add_argument("--sim", required=True)
    ap.add_argument("--fw", required=True)
    ap.add_argument("--screenshot")
    ap.add_argument("--map-screenshot")
    ap.add_argument("--keep")
    args = ap.parse_args()
    missing = browser_missing()
    work = args.keep or tempfile.mkdtemp(prefix="hybridloc-label-")
    os.makedirs(work, exist_ok=True)
    for f in ("walk.mcap", "labels.json", "labels.json.bak"):  # record_start never replaces a file
        if os.path.exists(os.path.join(work, f)):
            os.remove(os.path.join(work, f))
    browser = [test_label_and_localize, test_warnings_and_map_tab]
    tests = ([test_save_by_http] if missing else browser) + [test_refusals, test_stale_save, test_malformed_labels]
    skipped = len(browser) if missing else 0
    total = len(tests) + skipped
    for t in browser if missing else []:
        print("SKIPPED: Browser.LabelPage.%s: %s" % (t.__name__, missing))
    failures = 0
    try:
        ctx = setup(args, work, not missing)
    except Exception:
        traceback.print_exc()
        print("Errors (ran nothing, %d tests, 0 ran, %d checks, 0 ignored, 0 filtered out, %d ms)"
              % (total, CHECKS, (time.time() - started) * 1000))
        return 1
    try:
        for t in tests:
            t0 = time.time()
            try:
                t(ctx)
                print("Browser.LabelPage.%s: ok (%d ms)" % (t.__name__, (time.time() - t0) * 1000))
            except Exception as e:
                failures += 1
                traceback.print_exc()
                print("Browser.LabelPage.%s: FAILED: %s" % (t.__name__, e))
    finally:
        if ctx["driver"] is not None:
            ctx["driver"].quit()
        if ctx["server"].stop() != 0:
            failures += 1
            print("the label server did not exit 0 on SIGINT")
    ms = (time.time() - started) * 1000
    if "localize" in ctx:
        a = ctx["localize"]
        print("localize at %s: %s, recognized %r" % (ctx["target"][0], a.get("status"), a.get("recognized")))
    if failures:
        print("Errors (%d failures, %d tests, %d ran, %d checks, 0 ignored, 0 filtered out, %d ms)"
              % (failures, total, total, CHECKS, ms))
        return 1
    # Skipped tests count as ran, as CppUTest's do (tests/support/skip.h; .ci/run subtracts them).
    print("OK (%d tests, %d ran, %d checks, 0 ignored, 0 filtered out, %d ms)" % (total, total, CHECKS, ms))
    print("hybridloc-tests: %d skipped" % skipped)
    if not args.keep:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
