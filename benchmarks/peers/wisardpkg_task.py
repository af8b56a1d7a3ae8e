"""Peer task for wisardpkg 1.6.3 (run inside benchmarks/.venv-wisardpkg):

    benchmarks/.venv-wisardpkg/bin/python benchmarks/peers/wisardpkg_task.py

Prints one JSON object with:
  * random30: supervised Wisard (tuple size 3) train / classify throughput on
    20,000 random 30-bit patterns in 4 classes;
  * digits: sklearn load_digits binarised (pixel > 7 -> 1, 64 bits), fixed
    70/30 split (numpy seed 0), several tuple sizes: accuracy + throughput;
  * latency: single-pattern Wisard classify (us);
  * cluswisard_online: one online ClusWisard step (train one 30-bit pattern +
    classify it) in us;
  * cluswisard_digits: ClusWisard as an unsupervised clusterer on load_digits
    for a few (addressSize, minScore, threshold, discriminatorsLimit) settings:
    number of clusters and purity.

Seeds. Numpy data are seeded (SEED). wisardpkg has no seed argument: each
model reseeds C rand() from time(NULL) (src/common/utils.cc randint), so its
random mapping changes once per wall-clock second, and two models built in the
same second get the same mapping. Wisard accepts an explicit input permutation
(kwarg ``indexes``), which we draw from numpy with SEED so the Wisard figures
are reproducible; the default time-seeded mapping is also measured over a few
distinct seconds (``digits_default_mapping``). ClusWisard has no ``indexes``
kwarg, so its mappings (and cluster counts / purity) vary run to run.

Throughput figures include pybind11's conversion of Python lists (the API
takes list[list[int]]); data are converted from numpy to lists before timing.
"""

from __future__ import annotations

import argparse
import importlib.metadata as md
import json
import platform
import statistics
import time
from collections import Counter

import numpy as np
import wisardpkg as wp
from sklearn.datasets import load_digits

SEED = 0


def timed(fn, repeats=3):
    ts = []
    out = None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts), out


def seeded_indexes(n_bits: int, seed: int) -> list[int]:
    return np.random.default_rng(seed).permutation(n_bits).tolist()


def random30(n=20000, bits=30, classes=4, tuple_size=3, flip=0.2, repeats=3):
    """4 random 30-bit prototypes; each pattern is one with each bit flipped
    with probability `flip` (so the classes are learnable)."""
    rng = np.random.default_rng(SEED)
    protos = rng.integers(0, 2, size=(classes, bits))
    y_idx = rng.integers(0, classes, size=n)
    noise = rng.random((n, bits)) < flip
    X = (protos[y_idx] ^ noise).astype(int).tolist()
    y = [str(c) for c in y_idx]
    idx = seeded_indexes(bits, SEED)

    def train():
        w = wp.Wisard(tuple_size, indexes=idx)
        w.train(X, y)
        return w

    t_train, w = timed(train, repeats)
    t_cls, pred = timed(lambda: w.classify(X), repeats)
    acc = float(np.mean([p == t for p, t in zip(pred, y, strict=True)]))
    # Bleaching (on by default) raises the vote threshold one step at a time
    # until one class wins; RAM counts grow with the training set, so classify
    # cost grows with it. Same model without bleaching, for reference:
    w_nb = wp.Wisard(tuple_size, indexes=idx, bleachingActivated=False)
    w_nb.train(X, y)
    t_cls_nb, pred_nb = timed(lambda: w_nb.classify(X), repeats)
    acc_nb = float(np.mean([p == t for p, t in zip(pred_nb, y, strict=True)]))

    # single-pattern classify latency
    lat = []
    for i in range(3000):
        x = [X[i % n]]
        t0 = time.perf_counter_ns()
        w.classify(x)
        lat.append(time.perf_counter_ns() - t0)
    lat = np.array(lat[500:]) / 1e3
    return {
        "n": n, "bits": bits, "classes": classes, "tuple_size": tuple_size,
        "bit_flip_p": flip,
        "train_patterns_per_s": round(n / t_train, 1),
        "classify_patterns_per_s": round(n / t_cls, 1),
        "train_set_accuracy": round(acc, 4),
        "classify_patterns_per_s_no_bleaching": round(n / t_cls_nb, 1),
        "train_set_accuracy_no_bleaching": round(acc_nb, 4),
    }, {
        "single_classify_us_median": round(float(np.median(lat)), 2),
        "single_classify_us_p90": round(float(np.percentile(lat, 90)), 2),
        "model": "Wisard(3) trained on random30",
    }


def digits_data():
    d = load_digits()
    X = (d.data > 7).astype(int)
    y = d.target
    perm = np.random.default_rng(SEED).permutation(len(y))
    n_tr = round(0.7 * len(y))
    tr, te = perm[:n_tr], perm[n_tr:]
    return X, y, tr, te


def digits(tuple_sizes=(2, 4, 8, 16, 32), repeats=3):
    X, y, tr, te = digits_data()
    Xtr, ytr = X[tr].tolist(), [str(v) for v in y[tr]]
    Xte, yte = X[te].tolist(), [str(v) for v in y[te]]
    idx = seeded_indexes(X.shape[1], SEED)
    rows = []
    for ts in tuple_sizes:
        def train(ts=ts):
            w = wp.Wisard(ts, indexes=idx)
            w.train(Xtr, ytr)
            return w
        t_train, w = timed(train, repeats)
        t_cls, pred = timed(lambda w=w: w.classify(Xte), repeats)
        rows.append({
            "tuple_size": ts,
            "test_accuracy": round(float(np.mean([p == t for p, t in zip(pred, yte, strict=True)])), 4),
            "train_patterns_per_s": round(len(Xtr) / t_train, 1),
            "classify_patterns_per_s": round(len(Xte) / t_cls, 1),
        })
    return {"n_train": len(Xtr), "n_test": len(Xte), "bits": int(X.shape[1]),
            "split_seed": SEED, "mapping": "indexes=numpy permutation(seed 0)",
            "by_tuple_size": rows}


def digits_default_mapping(tuple_sizes=(4, 8, 16), rounds=3):
    """Accuracy with wisardpkg's own (time-seeded) mapping, one model per
    tuple size per wall-clock second, over `rounds` distinct seconds."""
    X, y, tr, te = digits_data()
    Xtr, ytr = X[tr].tolist(), [str(v) for v in y[tr]]
    Xte, yte = X[te].tolist(), [str(v) for v in y[te]]
    accs = {ts: [] for ts in tuple_sizes}
    for _ in range(rounds):
        time.sleep(1.0 - (time.time() % 1.0) + 0.01)  # next second boundary
        for ts in tuple_sizes:
            w = wp.Wisard(ts)
            w.train(Xtr, ytr)
            pred = w.classify(Xte)
            accs[ts].append(float(np.mean([p == t for p, t in zip(pred, yte, strict=True)])))
    return [{"tuple_size": ts, "accuracies": [round(a, 4) for a in v],
             "min": round(min(v), 4), "max": round(max(v), 4)}
            for ts, v in accs.items()]


def cluswisard_online(bits=30, warm=1000, steps=3000, params=(3, 0.1, 10, 5)):
    """Supervised online ClusWisard: after `warm` labelled patterns, each step
    is train([x], [label]) then classify([x]). (trainUnsupervised cannot be
    used online: with no supervised clusters it rebuilds its cluster on every
    call, src/models/cluswisard/cluswisard.cc.)"""
    rng = np.random.default_rng(SEED + 1)
    protos = rng.integers(0, 2, size=(4, bits))
    y_idx = rng.integers(0, 4, size=warm + steps)
    X = (protos[y_idx] ^ (rng.random((warm + steps, bits)) < 0.2)).astype(int).tolist()
    y = [str(c) for c in y_idx]
    c = wp.ClusWisard(*params)
    c.train(X[:warm], y[:warm])
    lat, train_lat, cls_lat, hits = [], [], [], 0
    for i in range(warm, warm + steps):
        x, lab = [X[i]], [y[i]]
        t0 = time.perf_counter_ns()
        c.train(x, lab)
        t1 = time.perf_counter_ns()
        p = c.classify(x)
        t2 = time.perf_counter_ns()
        lat.append(t2 - t0)
        train_lat.append(t1 - t0)
        cls_lat.append(t2 - t1)
        hits += p[0] == lab[0]
    us = lambda a: np.array(a[200:]) / 1e3  # noqa: E731
    return {
        "params": dict(zip(("addressSize", "minScore", "threshold", "discriminatorsLimit"), params, strict=True)),
        "bits": bits, "warm_patterns": warm, "steps": steps,
        "step_us_median": round(float(np.median(us(lat))), 2),
        "step_us_p90": round(float(np.percentile(us(lat), 90)), 2),
        "train_one_us_median": round(float(np.median(us(train_lat))), 2),
        "classify_one_us_median": round(float(np.median(us(cls_lat))), 2),
        "online_accuracy": round(hits / steps, 4),
    }


def purity(assign, truth) -> float:
    by = {}
    for a, t in zip(assign, truth, strict=True):
        by.setdefault(a, Counter())[t] += 1
    return sum(c.most_common(1)[0][1] for c in by.values()) / len(truth)


CLUS_SETTINGS = [
    # (addressSize, minScore, threshold, discriminatorsLimit)
    (8, 0.1, 10, 10),     # low minScore (README-style): everything joins early clusters
    (4, 0.8, 100, 10),
    (4, 0.8, 100, 30),
    (4, 0.9, 1000, 30),
    (8, 0.8, 100, 10),
    (8, 0.8, 100, 30),
    (16, 0.8, 100, 10),
    (16, 0.8, 100, 30),
    (2, 0.8, 100, 10),    # tuple 2, the size AutoWiSARD's best settings use
    (2, 0.8, 100, 30),
    (2, 0.9, 10, 10),
    (2, 0.9, 10, 30),
    (2, 0.8, 100, 20),    # a third matched count
    (2, 0.9, 10, 20),
    (4, 0.8, 100, 20),
]


def cluswisard_digits(settings=CLUS_SETTINGS):
    d = load_digits()
    X = (d.data > 7).astype(int).tolist()
    truth = d.target.tolist()
    rows = []
    for s in settings:
        c = wp.ClusWisard(*s)
        t0 = time.perf_counter()
        c.trainUnsupervised(X)  # one call: a second call would rebuild the cluster
        t1 = time.perf_counter()
        assign = c.classifyUnsupervised(X)
        t2 = time.perf_counter()
        n_disc = len(json.loads(c.json()).get("unsupervisedCluster", {}).get("discriminators", []))
        rows.append({
            "addressSize": s[0], "minScore": s[1], "threshold": s[2],
            "discriminatorsLimit": s[3],
            "clusters": n_disc,
            "clusters_used": len(set(assign)),
            "purity": round(purity(assign, truth), 4),
            "train_patterns_per_s": round(len(X) / (t1 - t0), 1),
            "classify_patterns_per_s": round(len(X) / (t2 - t1), 1),
        })
    return {"n": len(X), "bits": 64, "mapping": "time-seeded (no seed available)",
            "settings": rows}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="smaller sizes, for a smoke test")
    ap.add_argument("--only", default="",
                    help="comma-separated sections to run (random30,digits,digits_default_mapping,"
                         "cluswisard_online,cluswisard_digits); default all")
    ap.add_argument("--clus-settings", default="",
                    help="cluswisard_digits settings as JSON [[addressSize, minScore, threshold, limit], ...]")
    args = ap.parse_args()
    only = {s for s in args.only.split(",") if s}
    want = lambda name: not only or name in only  # noqa: E731
    n = 2000 if args.quick else 20000
    out = {
        "peer": "wisardpkg",
        "version": md.version("wisardpkg"),
        "numpy_seed": SEED,
        "python": platform.python_version(),
    }
    if want("random30") or want("latency"):
        out["random30"], out["latency"] = random30(n=n, repeats=1 if args.quick else 3)
    if want("digits"):
        out["digits"] = digits(repeats=1 if args.quick else 3)
    if want("digits_default_mapping"):
        out["digits_default_mapping"] = digits_default_mapping(rounds=1 if args.quick else 3)
    if want("cluswisard_online"):
        out["cluswisard_online"] = cluswisard_online(steps=500 if args.quick else 3000)
    if want("cluswisard_digits"):
        settings = [tuple(s) for s in json.loads(args.clus_settings)] if args.clus_settings else (
            CLUS_SETTINGS[:2] if args.quick else CLUS_SETTINGS)
        out["cluswisard_digits"] = cluswisard_digits(settings)
    out["note"] = ("wisardpkg has no seed: mappings reseed from time(NULL) each second; "
                   "Wisard figures use an explicit numpy-seeded `indexes` permutation, "
                   "ClusWisard figures cannot be seeded and vary run to run.")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
