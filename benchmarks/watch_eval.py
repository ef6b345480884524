#!/usr/bin/env python3
"""`oad2d watch` on the clips of a labelled manifest (docs/watch.md, "Alerts on real footage").

    benchmarks/watch_eval.py MANIFEST CLIPS OUT [--split test] [--realtime] [--oad2d PATH] [-- WATCH OPTIONS]

Each clip is played through `oad2d watch CLIP --out OUT/<id>` (with --realtime at its own rate,
as a camera delivers it: then the latencies are real-time ones), skipped when OUT/<id> already
holds a finished run. Then, per split:
  falls alerted     an alert whose span overlaps the annotated event (±1.5 s), and how many of
                    those say falling_down
  latency           from the annotated end of the fall to the alert, wall seconds: the alert's
                    latency_s (arrival of the frame at the alert's end_s → alert) plus the
                    alert's end_s − the annotated end. Real time only (--realtime).
  motion needed     decided_at_s − annotated end: the seconds of video after the fall the
                    deciding verdict read (the same with or without --realtime)
  false alerts      alerts on the ordinary clips, per hour of ordinary video
The manifest is eval-videos' TSV (src/eval/video_manifest.hpp): id, path, label, event_start_s,
event_end_s, split, ... ; '#' lines are comments. Python 3 standard library only.
"""
import argparse
import csv
import json
import os
import statistics
import subprocess
import sys

TOLERANCE_S = 1.5  # as eval-videos' span tolerance (docs/benchmark.md)


def read_manifest(path):
    with open(path, newline="", encoding="utf-8-sig") as f:
        rows = [line for line in f if line.strip() and not line.startswith("#")]
    return list(csv.DictReader(rows, delimiter="\t"))


def run_clip(oad2d, clip, out, realtime, extra):
    log = os.path.join(out, "events.jsonl")
    if os.path.exists(log) and any('"type":"stopped"' in l for l in open(log)):
        return
    cmd = [oad2d, "watch", clip, "--out", out, "--no-http", "--quiet-events", "--quiet", "--log-verdicts"] + extra
    if realtime:
        cmd += ["--realtime", "--max-queue", "5"]
    subprocess.run(cmd, check=True)


def score(row, out):
    lines = [json.loads(l) for l in open(os.path.join(out, "events.jsonl")) if l.strip()]
    alerts = [l for l in lines if l["type"] == "alert"]
    stopped = [l for l in lines if l["type"] == "stopped"][-1]
    cam = next(iter(stopped["cameras"].values()))
    s = {"id": row["id"], "label": row["label"], "split": row.get("split", ""), "alerts": len(alerts),
         "duration_s": float(row.get("duration_s") or 0), "skipped": cam["dropped"], "frames": cam["frames"]}
    if row["label"] == "fall":
        a, b = float(row["event_start_s"]), float(row["event_end_s"])
        hits = [x for x in alerts if x["start_s"] <= b + TOLERANCE_S and x["end_s"] >= a - TOLERANCE_S]
        s["alerted"] = bool(hits)
        if hits:
            first = hits[0]
            s["as_fall"] = first["condition"] == "falling_down"
            s["motion_needed_s"] = first["decided_at_s"] - b
            if first.get("latency_s") is not None:
                s["latency_s"] = first["latency_s"] + first["end_s"] - b
    return s


def median_max(values):
    return f"{statistics.median(values):.2f} / {max(values):.2f}" if values else "—"


def table(scores, realtime):
    groups = {}
    for s in scores:
        groups.setdefault(s["split"] or "all", []).append(s)
    out = ["| split | falls alerted | as falling_down | latency median / max (s) | motion after the fall "
           "median / max (s) | ordinary clips with an alert | false alerts / h (ordinary h) | frames skipped |",
           "|---|---|---|---|---|---|---|---|"]
    for name, g in sorted(groups.items()):
        falls = [s for s in g if s["label"] == "fall"]
        ordinary = [s for s in g if s["label"] != "fall"]
        hit = [s for s in falls if s.get("alerted")]
        hours = sum(s["duration_s"] for s in ordinary) / 3600
        fa = sum(s["alerts"] for s in ordinary)
        lat = [s["latency_s"] for s in hit if "latency_s" in s] if realtime else []
        out.append(f"| {name} | {len(hit)}/{len(falls)} | {sum(1 for s in hit if s.get('as_fall'))} | "
                   f"{median_max(lat)} | {median_max([s['motion_needed_s'] for s in hit])} | "
                   f"{sum(1 for s in ordinary if s['alerts'])}/{len(ordinary)} | "
                   f"{(fa / hours if hours else 0):.1f} ({hours:.3f}) | "
                   f"{sum(s['skipped'] for s in g)}/{sum(s['skipped'] + s['frames'] for s in g)} |")
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("manifest")
    ap.add_argument("clips")
    ap.add_argument("out")
    ap.add_argument("--split", default="")
    ap.add_argument("--realtime", action="store_true")
    ap.add_argument("--oad2d", default=os.path.join(os.path.dirname(__file__), "..", "build", "apps", "oad2d", "oad2d"))
    a, extra = ap.parse_known_args()  # what is left (after --) goes to watch, e.g. --max-side 640
    a.extra = [x for x in extra if x != "--"]
    rows = [r for r in read_manifest(a.manifest) if not a.split or r.get("split") in a.split.split(",")]
    scores = []
    for i, r in enumerate(rows):
        out = os.path.join(a.out, r["id"])
        print(f"[{i + 1}/{len(rows)}] {r['id']}", file=sys.stderr, flush=True)
        run_clip(a.oad2d, os.path.join(a.clips, r["path"]), out, a.realtime, a.extra)
        scores.append(score(r, out))
    with open(os.path.join(a.out, "scores.json"), "w") as f:
        json.dump(scores, f, indent=1)
    md = table(scores, a.realtime)
    with open(os.path.join(a.out, "scores.md"), "w") as f:
        f.write(md + "\n")
    print(md)


if __name__ == "__main__":
    main()
