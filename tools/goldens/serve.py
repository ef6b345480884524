#!/usr/bin/env python3
"""Local server for the golden page (index.html): serves tools/goldens/ on 127.0.0.1, hands out
the job list, and writes the outputs that the page POSTs back as <out_dir>/<key>.npz
(one float32 member per output tensor, named by the tensor name) plus <out_dir>/goldens.json
(runtime versions and the job list). Exits 0 when the page reports /finished, 1 on /failed or
timeout. Needs numpy (Debian python3-numpy): run with /usr/bin/python3.

  serve.py --out-dir DIR --port P --jobs JOBS.json [--timeout S]
"""
import argparse
import http.server
import json
import os
import sys
import threading
import urllib.parse

import numpy as np


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out-dir", required=True)
    ap.add_argument("--port", type=int, required=True)
    ap.add_argument("--jobs", required=True)
    ap.add_argument("--timeout", type=float, default=600)
    args = ap.parse_args()
    root = os.path.dirname(os.path.abspath(__file__))
    with open(args.jobs) as f:
        jobs = json.load(f)
    # URL path -> local file for the models (they live outside the served folder).
    models = {j["model"]: j["model_file"] for j in jobs}
    pending = {}
    state = {"rc": None, "agent": ""}
    done = threading.Event()

    class Handler(http.server.SimpleHTTPRequestHandler):
        def __init__(self, *a, **kw):
            super().__init__(*a, directory=root, **kw)

        def log_message(self, fmt, *a):
            pass

        def end_headers(self):
            self.send_header("Cache-Control", "no-store")
            super().end_headers()

        def do_GET(self):
            path = urllib.parse.urlparse(self.path).path
            if path == "/jobs.json":
                body = json.dumps([{k: j[k] for k in ("key", "model", "range", "pattern")} for j in jobs]).encode()
                return self.reply(200, body, "application/json")
            if path in models:
                with open(models[path], "rb") as f:
                    return self.reply(200, f.read(), "application/octet-stream")
            return super().do_GET()

        def do_POST(self):
            url = urllib.parse.urlparse(self.path)
            q = dict(urllib.parse.parse_qsl(url.query))
            body = self.rfile.read(int(self.headers.get("Content-Length", 0)))
            if url.path == "/output":
                shape = [int(s) for s in q["shape"].split(",")] if q["shape"] else []
                arr = np.frombuffer(body, dtype="<f4").reshape(shape)
                pending.setdefault(q["key"], {})[q["name"]] = arr
            elif url.path == "/done":
                os.makedirs(args.out_dir, exist_ok=True)
                keep = next(j.get("outputs") for j in jobs if j["key"] == q["key"])
                arrays = {n: a for n, a in pending[q["key"]].items() if keep is None or n in keep}
                np.savez_compressed(os.path.join(args.out_dir, q["key"] + ".npz"), **arrays)
                print(f"serve.py: wrote {q['key']}.npz ({len(arrays)} outputs)", file=sys.stderr)
            elif url.path == "/finished":
                state["rc"], state["agent"] = 0, body.decode()
                done.set()
            elif url.path == "/failed":
                print("serve.py: page failed:\n" + body.decode(), file=sys.stderr)
                state["rc"] = 1
                done.set()
            self.reply(200, b"ok", "text/plain")

        def reply(self, code, body, ctype):
            self.send_response(code)
            self.send_header("Content-Type", ctype)
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)

    http.server.ThreadingHTTPServer.allow_reuse_address = True
    server = http.server.ThreadingHTTPServer(("127.0.0.1", args.port), Handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    print(f"serve.py: listening on 127.0.0.1:{args.port}", file=sys.stderr)
    if not done.wait(args.timeout):
        print("serve.py: timed out waiting for the page", file=sys.stderr)
        state["rc"] = 1
    server.shutdown()
    if state["rc"] == 0:
        pkg = json.load(open(os.path.join(root, "node_modules/@litertjs/core/package.json")))
        meta = {
            "generator": "tools/goldens/run.sh (LiteRT.js wasm CPU in headless Chromium)",
            "litertjs_core": pkg["version"],
            "user_agent": state["agent"],
            "jobs": [{k: j[k] for k in ("key", "model_name", "pattern", "range", "input", "outputs")} for j in jobs],
        }
        with open(os.path.join(args.out_dir, "goldens.json"), "w") as f:
            json.dump(meta, f, indent=2)
            f.write("\n")
    return state["rc"]


if __name__ == "__main__":
    sys.exit(main())
