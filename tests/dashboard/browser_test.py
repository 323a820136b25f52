#!/usr/bin/env python3
"""The dashboard in a real browser: Debian's chromium, headless, driven through the DevTools
protocol (python3-websocket). Starts a coordinator (with --http-listen and all three tokens)
and, later, a worker; submits two small campaigns with the CLI; opens every page and waits on
the rendered DOM (never on sleeps) for the live data; asserts on the contents; saves a
screenshot of each page under --out.

Checked: the campaigns list (two rows); an action with the view token is refused (403, state
unchanged) and with the client token pauses then cancels a campaign (state shown live); the
campaign page follows a campaign from 0 to all its trials without reloading (a marker set on
the page survives), shows the API's trial count and best objective, the history points and
best-so-far line, the experiment band and best curve, slices and parallel coordinates;
the parameter importance bars (|Spearman ρ|, recomputed here); sorting and filtering the
trials table; a clicked row's curves; the pool (worker, queue, jobs/s); a job page (curve,
bond states).

Exit 0 pass, 1 fail, 77 skip (no chromium or no python3-websocket: the reason is printed).
"""

import argparse
import base64
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import urllib.request

SKIP = 77
CLIENT, VIEW, WORKER = "client-tok-1", "view-tok-1", "worker-tok-1"


def skip(why):
    print(f"SKIP: {why}")
    sys.exit(SKIP)


try:
    import websocket  # Debian: python3-websocket
except ImportError:
    skip("python3-websocket is not installed (scripts/install-deps.sh installs it)")


class Failure(Exception):
    pass


def wait_for(what, pred, timeout=30.0, every=0.1):
    """Polls pred() (a state, never a fixed sleep) until truthy; raises Failure at the deadline."""
    deadline = time.monotonic() + timeout
    last = None
    while time.monotonic() < deadline:
        try:
            value = pred()
            if value:
                return value
            last = value
        except Failure:
            raise
        except Exception as e:  # a page still loading, a process still starting
            last = e
        time.sleep(every)
    raise Failure(f"timed out waiting for {what} (last: {last!r})")


class Browser:
    """One headless chromium with one page, spoken to over the DevTools websocket."""

    def __init__(self, exe, out):
        self.profile = tempfile.mkdtemp(prefix="bpmcal-chromium-")
        self.log = open(os.path.join(out, "chromium.log"), "w")
        self.proc = subprocess.Popen(
            [exe, "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run",
             "--disable-extensions", "--disable-background-networking", "--mute-audio",
             "--remote-debugging-port=0", "--remote-allow-origins=*",
             f"--user-data-dir={self.profile}", "--window-size=1300,1000", "about:blank"],
            stdout=self.log, stderr=subprocess.STDOUT)
        port_file = os.path.join(self.profile, "DevToolsActivePort")
        port = wait_for("chromium's DevTools port",
                        lambda: open(port_file).read().split("\n")[0], timeout=30)
        pages = wait_for("a page target", lambda: [t for t in json.load(urllib.request.urlopen(
            f"http://127.0.0.1:{port}/json/list", timeout=5)) if t["type"] == "page"])
        self.ws = websocket.create_connection(pages[0]["webSocketDebuggerUrl"], timeout=30,
                                              suppress_origin=True)
        self.next_id = 0
        self.call("Page.enable")
        self.call("Runtime.enable")
        self.console = []

    def call(self, method, **params):
        self.next_id += 1
        my = self.next_id
        self.ws.send(json.dumps({"id": my, "method": method, "params": params}))
        while True:
            msg = json.loads(self.ws.recv())
            if msg.get("method") == "Runtime.exceptionThrown":
                self.console.append(msg["params"]["exceptionDetails"].get("text", ""))
                d = msg["params"]["exceptionDetails"]
                raise Failure(f"page script error: {json.dumps(d)[:600]}")
            if msg.get("id") == my:
                if "error" in msg:
                    raise Failure(f"{method}: {msg['error']}")
                return msg.get("result", {})

    def js(self, expr):
        r = self.call("Runtime.evaluate", expression=expr, returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in r:
            raise Failure(f"evaluating {expr!r}: {r['exceptionDetails']}")
        return r["result"].get("value")

    def open(self, url, token=None):
        """Loads `url` as a new document (via about:blank, so that a URL differing only in its
        fragment is a real load and no state of the previous page is read by mistake); with
        `token`, the tab's dashboard token is set first."""
        self.call("Page.navigate", url="about:blank")
        wait_for("about:blank", lambda: self.js("location.href") == "about:blank")
        if token is not None:
            # sessionStorage belongs to the origin: set it from a page of that origin.
            origin = re.match(r"https?://[^/]+", url).group(0)
            self.call("Page.navigate", url=origin + "/assets/style.css")
            wait_for("the origin", lambda: self.js("location.origin") == origin)
            self.js(f"sessionStorage.setItem('bpmcal-token', {json.dumps(token)})")
        self.call("Page.navigate", url=url)
        bare = url.split("#")[0]
        wait_for(f"{url} to load", lambda: self.js("location.href").split("#")[0] == bare and
                 self.js("document.readyState") == "complete")

    def count(self, selector):
        return self.js(f"document.querySelectorAll({json.dumps(selector)}).length")

    def text(self, selector):
        return self.js(f"(document.querySelector({json.dumps(selector)}) || {{}}).textContent")

    def shot(self, path):
        data = self.call("Page.captureScreenshot", format="png", captureBeyondViewport=True)
        with open(path, "wb") as f:
            f.write(base64.b64decode(data["data"]))
        if os.path.getsize(path) < 10000:
            raise Failure(f"{path}: screenshot suspiciously small")

    def close(self):
        try:
            self.ws.close()
        except Exception:
            pass
        self.proc.terminate()
        try:
            self.proc.wait(10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
        shutil.rmtree(self.profile, ignore_errors=True)


def spearman(a, b):
    """Spearman's rank correlation (average ranks for ties), written out for the check."""
    def ranks(v):
        order = sorted(range(len(v)), key=lambda i: v[i])
        r = [0.0] * len(v)
        s = 0
        while s < len(order):
            e = s
            while e + 1 < len(order) and v[order[e + 1]] == v[order[s]]:
                e += 1
            for k in range(s, e + 1):
                r[order[k]] = (s + e) / 2
            s = e + 1
        return r
    x, y = ranks(a), ranks(b)
    mx, my = sum(x) / len(x), sum(y) / len(y)
    sxy = sum((p - mx) * (q - my) for p, q in zip(x, y))
    sxx = sum((p - mx) ** 2 for p in x)
    syy = sum((q - my) ** 2 for q in y)
    return sxy / (sxx * syy) ** 0.5


def campaign_spec(name, samples):
    """Two bonded spheres (tests/deploy/tiny_compaction.json) compacted by 20 µm, 4,000 steps:
    an LHS over the bond and particle moduli against a made-up curve (the objective's value is
    whatever it is; the test compares the page with the API, not with physics)."""
    here = os.path.dirname(os.path.abspath(__file__))
    scenario = json.load(open(os.path.join(here, "..", "deploy", "tiny_compaction.json")))
    return {
        "name": name,
        "parameters": [
            {"name": "E_b", "path": "scene.bond_law.youngs_modulus_pa", "lower": 1e6,
             "upper": 1e7, "start": 4e6, "scale": "PARAMETER_SCALE_LOG"},
            {"name": "E_p", "path": "scene.materials[0].youngs_modulus_pa", "lower": 2e6,
             "upper": 1e7, "start": 5e6, "scale": "PARAMETER_SCALE_LOG"},
        ],
        "experiments": [{
            "experiment": {"id": "pair", "kind": "EXPERIMENT_KIND_SINGLE_BEAD",
                           "curve": {"x": [4e-6, 8e-6, 12e-6, 16e-6],
                                     "mean": [0.002, 0.006, 0.011, 0.017],
                                     "std": [0.0005, 0.001, 0.0015, 0.002]}},
            "scenario": scenario}],
        "optimizer": {"algorithm": "ALGORITHM_LHS", "samples": samples, "seed": 7},
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--coordinator", required=True)
    ap.add_argument("--worker", required=True)
    ap.add_argument("--cli", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        skip("Debian's chromium is not installed (scripts/install-deps.sh installs it)")
    shutil.rmtree(a.out, ignore_errors=True)
    os.makedirs(a.out)
    procs, browser = [], None
    env = dict(os.environ, OMP_WAIT_POLICY="passive")
    for k in ("BPMCAL_CLIENT_TOKEN", "BPMCAL_WORKER_TOKEN", "BPMCAL_HTTP_VIEW_TOKEN",
              "BPMCAL_SERVER", "BPMCAL_DB", "BPMCAL_LISTEN"):
        env.pop(k, None)

    def start(name, args):
        log = open(os.path.join(a.out, f"{name}.log"), "w")
        p = subprocess.Popen(args, stdout=log, stderr=subprocess.STDOUT, env=env)
        procs.append(p)
        return p

    try:
        coord_log = os.path.join(a.out, "coordinator.log")
        start("coordinator", [a.coordinator, "--db", os.path.join(a.out, "db.sqlite"),
                              "--listen", "127.0.0.1:0", "--port-file",
                              os.path.join(a.out, "grpc.port"), "--http-listen", "127.0.0.1:0",
                              "--client-token", CLIENT, "--worker-token", WORKER,
                              "--http-view-token", VIEW, "--lease-seconds", "20"])
        grpc_port = wait_for("the coordinator's port file", lambda: open(
            os.path.join(a.out, "grpc.port")).read().strip())
        http_port = wait_for("the dashboard's port", lambda: re.search(
            r"event=dashboard_serving .*port=(\d+)", open(coord_log).read()).group(1))
        server, base = f"127.0.0.1:{grpc_port}", f"http://127.0.0.1:{http_port}"

        def cli(*args):
            r = subprocess.run([a.cli, "--server", server, "--token", CLIENT, *args], env=env,
                               capture_output=True, text=True, timeout=60)
            if r.returncode != 0:
                raise Failure(f"bpmcal {' '.join(args)}: exit {r.returncode}: {r.stderr}")
            return r.stdout

        def api(path, token=VIEW):
            req = urllib.request.Request(base + path, headers={"Authorization": "Bearer " + token})
            return json.load(urllib.request.urlopen(req, timeout=10))

        ids = []
        for name, samples in (("small", 6), ("large", 100)):
            path = os.path.join(a.out, f"{name}.json")
            json.dump(campaign_spec(name, samples), open(path, "w"))
            ids.append(re.search(r"campaign-\d+", cli("campaign", "submit", path)).group(0))
        small, large = ids

        browser = Browser(exe, a.out)
        b = browser

        # Campaigns list (view token passed once in the fragment, kept in sessionStorage).
        b.open(f"{base}/campaigns#token={VIEW}")
        wait_for("two campaign rows", lambda: b.count("#campaigns-table tbody tr[data-id]") == 2)
        if b.js("location.hash") != "":
            raise Failure("the token stayed in the address")
        b.shot(os.path.join(a.out, "campaigns.png"))

        # An action with the view token: refused by the coordinator, nothing changes.
        b.open(f"{base}/campaigns/{large}")
        wait_for("the large campaign's state", lambda: b.text("#campaign-state") == "running")
        b.js("document.querySelector('#btn-pause').click()")
        wait_for("the refusal", lambda: b.js(
            "document.querySelector('#action-result').dataset.status") == "403")
        if api(f"/api/campaigns/{large}")["campaign"]["state"] != "running":
            raise Failure("a refused pause changed the campaign")
        # And with no token at all (sent from the page): 401.
        status = b.js(f"fetch('/api/campaigns/{large}/cancel', {{method: 'POST'}})"
                      ".then(r => r.status)")
        if status != 401:
            raise Failure(f"an action without a token answered {status}, not 401")

        # The client token may act: pause, then cancel; the state follows live.
        b.open(f"{base}/campaigns/{large}", token=CLIENT)
        wait_for("the large campaign's page", lambda: b.text("#campaign-state") == "running")
        b.js("document.querySelector('#btn-pause').click()")
        wait_for("paused shown", lambda: b.text("#campaign-state") == "paused")
        b.shot(os.path.join(a.out, "campaign-paused.png"))
        b.js("document.querySelector('#btn-cancel').click()")
        wait_for("cancelled shown", lambda: b.text("#campaign-state") == "cancelled")
        if api(f"/api/campaigns/{large}")["campaign"]["state"] != "cancelled":
            raise Failure("the page shows cancelled but the coordinator does not say so")

        # The small campaign page, opened before any worker exists: it must fill in live.
        b.open(f"{base}/campaigns/{small}", token=VIEW)
        wait_for("the small campaign's page", lambda: b.text("#campaign-state") == "running")
        b.js("window.__noReload = 42")
        start("worker", [a.worker, "--server", server, "--token", WORKER, "--id", "w1",
                         "--poll-ms", "200", "--threads", "1"])
        wait_for("the campaign to finish on the page",
                 lambda: b.text("#campaign-state") == "succeeded", timeout=90)
        if b.js("window.__noReload") != 42:
            raise Failure("the page was reloaded to update")
        d = api(f"/api/campaigns/{small}")
        n = len(d["trials"])
        if n != 6 or d["campaign"]["trials"] != 6:
            raise Failure(f"the API has {n} trials, expected the 6 samples")
        wait_for("6 trial rows", lambda: b.count("#trials-table tbody tr") == 6)
        shown = float(b.text("#best-objective"))
        want = d["campaign"]["best_objective"]
        if abs(shown - want) > 1e-5 * max(1.0, abs(want)):  # shown to 6 significant digits
            raise Failure(f"best objective shown {shown}, API {want}")
        for sel, want_n in (("#plot-history circle.point", 6),
                            ("#plot-history .best-so-far path", 1),
                            ("#plot-curves-0 polygon.band", 1),
                            ("#plot-curves-0 .best-curve path", 1),
                            ("#plot-trace-E_b circle.point", 6),
                            ("#plot-slice-E_p circle.point", 6),
                            ("#plot-parallel path.pc-line", 6)):
            got = b.count(sel)
            if got != want_n:
                raise Failure(f"{sel}: {got} elements, expected {want_n}")
        # Importance bars: |Spearman ρ| of each parameter with the objective, recomputed here.
        bars = b.js("[...document.querySelectorAll('#plot-importance rect.bar')]"
                    ".map(r => [r.dataset.name, Number(r.dataset.value)])")
        objs = [t["objective"] for t in d["trials"]]
        for name, shown_rho in bars:
            rho = abs(spearman([t["params"][name] for t in d["trials"]], objs))
            if abs(shown_rho - rho) > 1e-12:
                raise Failure(f"importance of {name}: page {shown_rho}, expected {rho}")
        if sorted(n for n, _ in bars) != ["E_b", "E_p"]:
            raise Failure(f"importance bars: {bars}")
        best_row = b.count("#trials-table tbody tr.best")
        if best_row != 1:
            raise Failure(f"{best_row} rows marked best")
        # Sort by objective (click its header): the first row is the best trial.
        b.js("document.querySelector('#trials-table th[data-key=objective]').click()")
        first_seq = b.js("document.querySelector('#trials-table tbody tr').dataset.seq")
        best_seq = min(d["trials"], key=lambda t: (t["objective"], t["seq"]))["seq"]
        if int(first_seq) != best_seq:
            raise Failure(f"sorted by objective, first row is t{first_seq}, best is t{best_seq}")
        # Click a row that is not the best: its curve is drawn beside the best one.
        other = max(d["trials"], key=lambda t: (t["objective"], t["seq"]))["seq"]
        b.js(f"document.querySelector('#trials-table tbody tr[data-seq=\"{other}\"] td').click()")
        wait_for("the selected trial's curve",
                 lambda: b.count("#plot-curves-0 .selected-curve path") == 1)
        if b.count("#trials-table tbody tr.selected") != 1:
            raise Failure("the clicked row is not marked selected")
        b.shot(os.path.join(a.out, "campaign.png"))
        # Filter: a state no trial has leaves no row; clearing it brings all back.
        b.js("{ const s = document.querySelector('#trials-state'); s.value = 'penalised';"
             "s.dispatchEvent(new Event('change')); }")
        penalised = sum(1 for t in d["trials"] if t["state"] == "penalised")
        wait_for("the state filter", lambda: b.count("#trials-table tbody tr") == penalised)
        b.js("{ const s = document.querySelector('#trials-state'); s.value = '';"
             "s.dispatchEvent(new Event('change')); }")
        # Text filter: the best trial's E_b, as JavaScript and Python both print it (shortest
        # round-trip digits), matches that row only.
        key = repr(float([t for t in d["trials"] if t["seq"] == best_seq][0]["params"]["E_b"]))
        b.js("{ const f = document.querySelector('#trials-filter');"
             f"f.value = {json.dumps(key)}; f.dispatchEvent(new Event('input')); }}")
        wait_for("the text filter", lambda: b.count("#trials-table tbody tr") == 1)
        if int(b.js("document.querySelector('#trials-table tbody tr').dataset.seq")) != best_seq:
            raise Failure("the text filter kept the wrong row")

        # Pool.
        b.open(f"{base}/pool")
        wait_for("the worker row", lambda: b.count("#workers-table tbody tr[data-id=w1]") == 1)
        if b.text("#workers-table tbody tr[data-id=w1] td:nth-child(2)") != "alive":
            raise Failure("worker w1 not shown alive")
        if not float(b.text("#jobs-per-s")) > 0:
            raise Failure("jobs/s is not positive after a campaign ran")
        b.shot(os.path.join(a.out, "pool.png"))

        # A job of the best trial.
        job = [t for t in d["trials"] if t["seq"] == best_seq][0]["job_ids"][0]
        b.open(f"{base}/jobs/{job}")
        wait_for("the job's curve", lambda: b.count("#plot-job-curve path.line") == 1)
        if b.text("#job-state") != "succeeded":
            raise Failure(f"job state shown {b.text('#job-state')}")
        # The curve's path has one vertex per point of the API's curve.
        jd = api(f"/api/jobs/{job}")
        vertices = b.js("document.querySelector('#plot-job-curve path.line')"
                        ".getAttribute('d').split(/[ML]/).filter(Boolean).length")
        if vertices != len(jd["result"]["curve"]["displacement_m"]):
            raise Failure(f"job curve: {vertices} vertices drawn, "
                          f"{len(jd['result']['curve']['displacement_m'])} points in the API")
        if b.count("#plot-bonds path.line") != 4:
            raise Failure("bond states: expected 4 lines (intact, 2 quasi-broken, removed)")
        b.shot(os.path.join(a.out, "job.png"))
        print(f"PASS: pages checked; screenshots in {a.out}")
        return 0
    except Failure as e:
        print(f"FAIL: {e}")
        if browser is not None:
            try:
                browser.shot(os.path.join(a.out, "failure.png"))
                print(browser.js("document.querySelector('main').innerText")[:2000])
            except Exception:
                pass
        return 1
    finally:
        if browser is not None:
            browser.close()
        for p in reversed(procs):
            p.send_signal(signal.SIGTERM)
        for p in reversed(procs):
            try:
                p.wait(20)
            except subprocess.TimeoutExpired:
                p.kill()


if __name__ == "__main__":
    sys.exit(main())
