#!/usr/bin/python3
"""Per class of a synthetic corpus: how often a describer window only goes down (documentation tool).

    /usr/bin/python3 scripts/descent_windows.py CORPUS [--window 80] [--stride 40] [--drop 0.25] [--rise 0.10]

CORPUS is an `oad2d synth-motion` folder. Over every single-action clip's features
(new_joint_vecs/<id>.npy, 20 rows a second), windows of --window rows every --stride rows (the
describer's 4 s every 2 s) are cut, and for each the pelvis height above the lowest foot joint
is followed (root_y minus the lowest ankle/foot y of ric_data, as motion/vertical_course.cpp
does): its largest drop and largest climb. A window "only goes down" when the drop is at least
--drop and the climb at most --rise metres, the describer's direction guard (language/
describer.hpp). Prints, per class, the windows, the median and 95th percentile drop, the median
and largest climb, and the share of descent-only windows: the figures behind kDescentDropM and
kDescentRiseM in docs/models.md ("Direction"). Needs only numpy.
"""
import argparse
import collections
import json
import os

import numpy as np

FOOT_JOINTS = [7, 8, 10, 11]  # HumanML3D-22 ankles and feet; ric_data holds joints 1..21


def pelvis_above_feet(features):
    ric = features[:, 4:67].reshape(-1, 21, 3)
    return features[:, 3] - ric[:, [j - 1 for j in FOOT_JOINTS], 1].min(axis=1)


def course(h):
    """Largest drop (earlier minus later) and largest climb (later minus earlier)."""
    return float((np.maximum.accumulate(h) - h).max()), float((h - np.minimum.accumulate(h)).max())


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("corpus")
    ap.add_argument("--window", type=int, default=80)
    ap.add_argument("--stride", type=int, default=40)
    ap.add_argument("--drop", type=float, default=0.25)
    ap.add_argument("--rise", type=float, default=0.10)
    a = ap.parse_args()
    stats = collections.defaultdict(list)
    with open(os.path.join(a.corpus, "labels.jsonl")) as f:
        for line in f:
            clip = json.loads(line)
            if len(clip["segments"]) != 1:
                continue
            h = pelvis_above_feet(np.load(os.path.join(a.corpus, "new_joint_vecs", clip["id"] + ".npy")))
            for b in range(0, max(1, len(h) - a.stride) + 1, a.stride):
                stats[clip["class"]].append(course(h[b:b + a.window]))
    print(f"{'class':16s} {'windows':>7s} {'drop p50':>8s} {'drop p95':>8s} {'rise p50':>8s} {'rise max':>8s} {'descent-only':>12s}")
    for c in sorted(stats):
        s = np.array(stats[c])
        only = ((s[:, 0] >= a.drop) & (s[:, 1] <= a.rise)).mean()
        print(f"{c:16s} {len(s):7d} {np.median(s[:, 0]):8.2f} {np.percentile(s[:, 0], 95):8.2f} "
              f"{np.median(s[:, 1]):8.2f} {s[:, 1].max():8.2f} {only:12.2f}")


if __name__ == "__main__":
    main()
