#!/usr/bin/python3
"""Aviary's DBSCAN against scikit-learn's on one frame's pointcloud.

Usage: bench/dbscan_vs_sklearn.py BUILD_DIR CLOUD.ply [EPS MIN_SAMPLES]
CLOUD.ply comes from `aviary reconstruct ... --dump-points FRAME --points-out CLOUD.ply`
(bench/run_all.sh makes one from a small simulated scene). Both run with the same eps and
min_samples on the same float32 coordinates; the labels must be the same partition (up to
renaming the clusters; Aviary numbers them as scikit-learn does, so the labels are also compared
one by one), and the script prints both times and their ratio. Needs Debian's
python3-sklearn (scripts/install-deps.sh), hence /usr/bin/python3.
"""
import subprocess
import sys
import tempfile
import time

import numpy as np
from sklearn.cluster import DBSCAN


def main():
    build, ply = sys.argv[1], sys.argv[2]
    eps = float(sys.argv[3]) if len(sys.argv) > 3 else 0.03
    min_samples = int(sys.argv[4]) if len(sys.argv) > 4 else 6  # aviary reconstruct's defaults
    with open(ply) as f:
        lines = f.read().splitlines()
    body = lines[lines.index("end_header") + 1:]
    points = np.array([[float(v) for v in l.split()[:3]] for l in body], dtype=np.float32)
    with tempfile.NamedTemporaryFile(suffix=".txt") as out:
        ours = subprocess.run([f"{build}/bench/dump_dbscan", ply, str(eps), str(min_samples),
                               out.name, "5"], check=True, capture_output=True, text=True)
        aviary_labels = np.loadtxt(out.name, dtype=int, ndmin=1)
    aviary_ms = float(ours.stdout.split(":")[-1].split()[0])
    best = float("inf")
    for _ in range(5):
        t0 = time.perf_counter()
        sk = DBSCAN(eps=eps, min_samples=min_samples, algorithm="kd_tree", n_jobs=1).fit(
            points.astype(np.float64))
        best = min(best, time.perf_counter() - t0)
    sk_labels = sk.labels_
    # Same partition up to renaming: a one-to-one map between the two labellings.
    pairs = set(zip(aviary_labels.tolist(), sk_labels.tolist()))
    forward, backward, differ = {}, {}, 0
    for a, s in pairs:
        if forward.setdefault(a, s) != s or backward.setdefault(s, a) != a:
            differ += 1
    same = differ == 0 and len(aviary_labels) == len(sk_labels)
    clusters = len(set(sk_labels.tolist()) - {-1})
    print(f"{len(points)} points, eps {eps}, min_samples {min_samples}: {clusters} clusters, "
          f"{int((sk_labels == -1).sum())} noise points")
    same_labels = same and bool((aviary_labels == sk_labels).all())
    print(f"identical clusters: {'yes' if same else 'NO'} "
          f"(the same labels one by one: {'yes' if same_labels else 'no'})")
    print(f"aviary {aviary_ms:.2f} ms, scikit-learn {best * 1e3:.2f} ms (kd_tree, 1 job): "
          f"aviary is {best * 1e3 / aviary_ms:.1f}x faster")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
