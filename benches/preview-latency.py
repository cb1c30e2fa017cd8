#!/usr/bin/env python3
"""Latency of `nlcsg serve`'s page, measured in headless Chromium: from a slider's change to
the first (small) picture, to the full size at one sample and to the full picture, as the page
itself times them (`window.latency`), with the first picture's size. Needs a release build and Debian's chromium and chromium-driver.

    cargo build --release
    python3 benches/preview-latency.py sierpinski depth
    python3 benches/preview-latency.py sierpinski taper_all -- -D taper_all=0.5
    python3 benches/preview-latency.py palm fronds

`--screenshot FILE` saves the page as it is at the end (the README's picture of it).

Each run moves the slider one step up and back down, ten times, and prints the medians.
"""
import json, os, socket, statistics, subprocess, sys, tempfile, time, urllib.request

def free_port():
    s = socket.socket(); s.bind(("127.0.0.1", 0)); p = s.getsockname()[1]; s.close(); return p

def call(base, method, path, body=None):
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(base + path, data=data, method=method,
                                 headers={"Content-Type": "application/json"})
    with urllib.request.urlopen(req, timeout=300) as r:
        v = json.load(r)["value"]
    if isinstance(v, dict) and "error" in v:
        raise RuntimeError(f"{path}: {v}")
    return v

def wait(check, what, limit=300):
    start = time.time()
    while True:
        v = check()
        if v:
            return v
        if time.time() - start > limit:
            raise RuntimeError(f"waited {limit} s for {what}")
        time.sleep(0.02)

def main():
    args = sys.argv[1:]
    shot = None
    if "--screenshot" in args:
        i = args.index("--screenshot")
        shot = args[i + 1]
        del args[i:i + 2]
    extra = args[args.index("--") + 1:] if "--" in args else []
    model, param = (args[:args.index("--")] if "--" in args else args)[:2]
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    port, dport = free_port(), free_port()
    server = subprocess.Popen([os.path.join(root, "target/release/nlcsg"), "serve", model,
                               "--port", str(port)] + extra, stdout=subprocess.DEVNULL)
    driver = subprocess.Popen(["chromedriver", f"--port={dport}"], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    base = f"http://127.0.0.1:{dport}"
    try:
        wait(lambda: socket.socket().connect_ex(("127.0.0.1", dport)) == 0, "chromedriver", 30)
        wait(lambda: socket.socket().connect_ex(("127.0.0.1", port)) == 0, "the server", 30)
        session = call(base, "POST", "/session", {"capabilities": {"alwaysMatch": {
            "browserName": "chrome", "goog:chromeOptions": {"binary": "/usr/bin/chromium", "args": [
                "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                "--disable-component-update", "--disable-sync", "--no-first-run",
                "--window-size=1500,860", f"--user-data-dir={tempfile.mkdtemp()}"]}}}})["sessionId"]
        s = f"/session/{session}"
        run = lambda js: call(base, "POST", s + "/execute/sync", {"script": js, "args": []})
        call(base, "POST", s + "/url", {"url": f"http://127.0.0.1:{port}/"})
        final = "const i = document.getElementById('picture'); return i.dataset.final === '1' && +i.dataset.ticket > %d && window.latency.full !== null ? [+i.dataset.ticket, window.latency.coarse, window.latency.full, window.latency.sampled, window.latency.coarseSize] : null"
        ticket = wait(lambda: run(final % 0), "the first picture")[0]
        el = call(base, "POST", s + "/element", {"using": "css selector",
                                                  "value": f"#params input[name={param}][type=range]"})
        el = list(el.values())[0]
        coarse, full, sampled, sizes = [], [], [], []
        for i in range(20):
            run("window.latency = { coarse: null, sampled: null, full: null }")
            key = "\ue014" if i % 2 == 0 else "\ue012"
            call(base, "POST", f"{s}/element/{el}/value", {"text": key})
            ticket, c, f, m, size = wait(lambda: run(final % ticket), "the picture")
            coarse.append(c); full.append(f)
            if size:
                sizes.append(size)
            if m is not None:
                sampled.append(m)
        status = run("return document.getElementById('status').textContent")
        middle = f"full size at 1 spp {statistics.median(sampled):.0f} ms, " if sampled else ""
        first = ""
        if sizes:
            w = statistics.median(s[0] for s in sizes); h = statistics.median(s[1] for s in sizes)
            first = f" ({w:.0f} × {h:.0f})"
        print(f"{model} {param} {' '.join(extra)}: first picture{first} {statistics.median(coarse):.0f} ms, "
              f"{middle}full picture {statistics.median(full):.0f} ms (medians of {len(full)} changes; "
              f"the last: {status})")
        if shot:
            import base64
            with open(shot, "wb") as f:
                f.write(base64.b64decode(call(base, "GET", s + "/screenshot")))
        call(base, "DELETE", s)
    finally:
        driver.kill(); server.kill()

if __name__ == "__main__":
    main()
