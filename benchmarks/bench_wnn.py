"""wisardq's weightless networks side by side with wisardpkg 1.6.3 (a benchmark, not a test).

    .venv/bin/python benchmarks/bench_wnn.py            # full run (~1-2 min with the peer)
    .venv/bin/python benchmarks/bench_wnn.py --quick    # smoke sizes
    .venv/bin/python benchmarks/bench_wnn.py --json     # everything as one JSON object

The peer runs in its own venv (``benchmarks/.venv-wisardpkg``, made by ``bash benchmarks/peers.sh``)
as ``benchmarks/peers/wisardpkg_task.py``, on the same data: random30 (20,000 noisy 30-bit
patterns of 4 prototypes, numpy seed 0), load_digits binarised at pixel > 7 with the fixed 70/30
split (numpy seed 0), ClusWisard online steps, ClusWisard as a clusterer on all 1,797 digits.

Figures and how they compare:

* supervised WiSARD train / classify throughput and accuracy (bleaching on, as wisardpkg's
  default). Ours uses its own seeded mapping; the accuracy with the peer's mapping (the same
  ``indexes`` permutation) is also shown. Our classify runs on all numba threads (2 here); the
  single-thread figure is shown too, wisardpkg is single-threaded.
* one online AutoWiSARD learn step on 30-bit patterns in a compiled loop (``learn_many``), and
  the latency of one ``learn(bits)`` call from Python, against wisardpkg's ClusWisard online step
  (``train([x], [y])`` + ``classify([x])`` from Python; wisardpkg has no compiled loop to call).
* AutoWiSARD as a clusterer on load_digits against ClusWisard at matched cluster counts: the peer's
  settings give 10 and 30 clusters; for each count we search grids of AutoWiSARD settings
  (tuple size, w_min, w_max, theta, partial, score) that end with exactly that many classes,
  either through the window alone or through the class cap (as ClusWisard's discriminatorsLimit),
  and report the best purity on seed 0 (selected on purity, i.e. with the labels: as the
  ClusWisard settings were), that setting over seeds 0-4, and one fixed setting over seeds 0-4.
  ClusWisard has no seed, so its purity moves from run to run; ``--clus-runs`` runs it several times.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import shlex
import statistics
import subprocess
import sys
import time
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numba
import numpy as np
from harness.bench import autowisard_step, machine
from sklearn.datasets import load_digits

from wisardq.errors import UsageError
from wisardq.output import docsection
from wisardq.wnn import WiSARD
from wisardq.wnn.autowisard import AutoWiSARD, AutoWiSARDConfig

HERE = Path(__file__).resolve().parent
PEER_PY = HERE / ".venv-wisardpkg" / "bin" / "python"
PEER_TASK = HERE / "peers" / "wisardpkg_task.py"
SEED = 0


def timed(fn: Callable[[], Any], repeats: int) -> tuple[list[float], Any]:
    ts, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t0)
    return ts, out


def rate(n: int, ts: list[float]) -> dict[str, float]:
    r = [n / t for t in ts]
    return {"median": statistics.median(r), "min": min(r), "max": max(r)}


# ------------------------------------------------------------------------------------------ data


def random30(n: int) -> tuple[np.ndarray, np.ndarray]:
    """The peer's random30: 4 random prototypes, each bit flipped with p = 0.2 (numpy seed 0)."""
    rng = np.random.default_rng(SEED)
    protos = rng.integers(0, 2, size=(4, 30))
    y = rng.integers(0, 4, size=n)
    noise = rng.random((n, 30)) < 0.2
    return (protos[y] ^ noise).astype(np.uint8), y


def online30(n: int) -> np.ndarray:
    """The peer's cluswisard_online stream (numpy seed 1): 4 prototypes, p = 0.2 flips."""
    rng = np.random.default_rng(SEED + 1)
    protos = rng.integers(0, 2, size=(4, 30))
    y = rng.integers(0, 4, size=n)
    return (protos[y] ^ (rng.random((n, 30)) < 0.2)).astype(np.uint8)


def digits() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    d = load_digits()
    x = (d.data > 7).astype(np.uint8)
    perm = np.random.default_rng(SEED).permutation(len(d.target))
    n_tr = round(0.7 * len(d.target))
    return x, d.target, perm[:n_tr], perm[n_tr:]


def peer_mapping(bits: int, tuple_size: int) -> np.ndarray:
    """wisardpkg's mapping for ``indexes=default_rng(0).permutation(bits)``: consecutive tuples,
    the last completed as wisardq does (here: the sizes used divide the input length or we skip)."""
    return np.random.default_rng(SEED).permutation(bits).astype(np.int64).reshape(-1, tuple_size)


# -------------------------------------------------------------------------------------- supervised


def supervised(x_tr: np.ndarray, y_tr: np.ndarray, x_te: np.ndarray, y_te: np.ndarray, tuple_size: int,
               repeats: int) -> dict[str, Any]:  # fmt: skip
    def fit() -> WiSARD:
        return WiSARD(x_tr.shape[1], tuple_size, bleaching=True, seed=SEED).fit(x_tr, y_tr)

    fit()  # compile
    t_fit, w = timed(fit, repeats)
    w.predict(x_te[:10])
    t_cls, pred = timed(lambda: w.predict(x_te), repeats)
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    t_cls1, _ = timed(lambda: w.predict(x_te), repeats)
    numba.set_num_threads(threads)
    out = {
        "tuple_size": tuple_size,
        "accuracy": float(np.mean(pred == y_te)),
        "train_patterns_per_s": rate(len(x_tr), t_fit),
        "classify_patterns_per_s": rate(len(x_te), t_cls),
        "classify_patterns_per_s_1_thread": rate(len(x_te), t_cls1),
    }
    if x_tr.shape[1] % tuple_size == 0:
        wp = WiSARD(x_tr.shape[1], tuple_size, bleaching=True, seed=SEED)
        wp.mapping = peer_mapping(x_tr.shape[1], tuple_size)
        out["accuracy_peer_mapping"] = float(np.mean(wp.fit(x_tr, y_tr).predict(x_te) == y_te))
    return out


# ------------------------------------------------------------------------------------------ online


def online_step(patterns: np.ndarray, repeats: int, **cfg: Any) -> dict[str, Any]:
    """harness.bench.autowisard_step for an AutoWiSARD of 30 bits with ``cfg`` over its defaults."""
    r = autowisard_step(patterns, repeats, AutoWiSARDConfig(input_bits=30, **cfg))
    compiled = r.pop("compiled").to_dict()
    return {"config": cfg, "compiled_us": {k: compiled[k] for k in ("median", "min", "max")}, **r}


# -------------------------------------------------------------------------------------- clusterer


def purity(assign: np.ndarray, truth: np.ndarray) -> float:
    by: dict[int, Counter[int]] = {}
    for a, t in zip(assign.tolist(), truth.tolist(), strict=True):
        by.setdefault(a, Counter())[t] += 1
    return sum(c.most_common(1)[0][1] for c in by.values()) / len(truth)


CLUS_GRID = {  # K reached through the window, cap 4K never hit (around a wider search's best)
    "tuple_size": (2, 3, 4, 5),
    "w_min": (0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35),
    "w_max": (0.35, 0.4, 0.45, 0.5, 0.55, 0.6, 0.65),
    "theta": (None, 2.0, 5.0, 10.0, 20.0),
    "partial": (True, False),
    "score": ("fired", "relative"),
}
CAP_GRID = {  # K reached through the class cap, as ClusWisard's discriminatorsLimit does
    "tuple_size": (2, 3, 4),
    "w_min": (0.3, 0.4, 0.5, 0.6, 0.7, 0.75, 0.8, 0.85, 0.9),
    "w_max": (0.9, 1.0),
    "theta": (None, 10.0, 100.0),
    "partial": (False,),
    "score": ("fired", "relative"),
}
# One setting for every K (docs/autowisard.md #7), reported over seeds 0-4 without any search.
CLUSTERER = {"tuple_size": 2, "w_min": 0.8, "w_max": 1.0, "theta": None, "partial": False, "score": "relative"}
ROBUST_SEEDS = range(5)


def cluster_once(
    x: np.ndarray, y: np.ndarray, max_classes: int, seed: int, cfg: dict[str, Any]
) -> dict[str, Any] | None:
    """Learn the digits online in dataset order, then classify them (read only); None if the config is invalid."""
    try:
        aw = AutoWiSARD(x.shape[1], max_classes=max_classes, seed=seed, **cfg)
    except ValueError:
        return None
    aw.learn_many(x)
    a = aw.classify_many(x)
    return {"classes": aw.n_classes, "cap_events": aw.cap_events, "purity": purity(a, y),
            "clusters_used": len(set(a.tolist()))}  # fmt: skip


def over_seeds(x: np.ndarray, y: np.ndarray, max_classes: int, cfg: dict[str, Any]) -> dict[str, Any]:
    runs = [cluster_once(x, y, max_classes, s, cfg) for s in ROBUST_SEEDS]
    ps = [r["purity"] for r in runs if r]
    return {"seeds": list(ROBUST_SEEDS), "purity": ps, "mean": statistics.mean(ps), "min": min(ps),
            "classes": [r["classes"] for r in runs if r]}  # fmt: skip


def clusterer(
    x: np.ndarray, y: np.ndarray, counts: list[int], grids: dict[str, dict[str, tuple[Any, ...]]]
) -> dict[str, Any]:
    """For each target count K, AutoWiSARD settings that end with exactly K classes, in two ways:

    * ``window``: class cap 4K never reached (no cap events): the window alone made K classes;
    * ``cap``: class cap K (ClusWisard's ``discriminatorsLimit``), reached.

    Seed 0 selects the best setting (on purity, with the labels, as the ClusWisard settings were);
    that setting is then rerun on seeds 0-4, and so is the one fixed CLUSTERER setting."""
    found: dict[int, list[dict[str, Any]]] = {k: [] for k in counts}
    tried = 0
    t0 = time.perf_counter()
    for mode, grid in grids.items():
        keys = list(grid)
        for values in itertools.product(*(grid[k] for k in keys)):
            cfg = dict(zip(keys, values, strict=True))
            if cfg["w_max"] <= cfg["w_min"]:
                continue
            for k in counts if mode == "cap" else [None]:
                r = cluster_once(x, y, k if k else 4 * max(counts), SEED, cfg)
                if r is None:
                    continue
                tried += 1
                if r["classes"] in found and (r["cap_events"] == 0) == (mode == "window"):
                    found[r["classes"]].append({**cfg, "mode": mode, **r})
    out: dict[str, Any] = {"grids": {m: {k: list(v) for k, v in g.items()} for m, g in grids.items()},
                           "settings_tried": tried, "search_s": time.perf_counter() - t0, "by_count": {}}  # fmt: skip
    for k, rows in found.items():
        entry: dict[str, Any] = {"candidates": len(rows), "fixed_setting": CLUSTERER,
                                 "fixed_over_seeds": over_seeds(x, y, k, CLUSTERER)}  # fmt: skip
        if rows:
            rows.sort(key=lambda r: -r["purity"])
            best = rows[0]
            cfg = {key: best[key] for key in CLUS_GRID}
            entry.update(
                best=best,
                median_purity=statistics.median(r["purity"] for r in rows),
                best_over_seeds=over_seeds(x, y, k if best["mode"] == "cap" else 4 * max(counts), cfg),
            )
            for score in ("fired", "relative"):
                mine = [r for r in rows if r["score"] == score]
                entry[f"best_{score}"] = mine[0] if mine else None
        out["by_count"][str(k)] = entry
    return out


def describe(cfg: dict[str, Any]) -> str:
    mode = f", {cfg['mode']}" if "mode" in cfg else ""
    return (f"t={cfg['tuple_size']} w={cfg['w_min']}/{cfg['w_max']} theta={cfg['theta']} partial={cfg['partial']} "
            f"score={cfg['score']}{mode}")  # fmt: skip


# ------------------------------------------------------------------------------------------- peer


def run_peer(args: list[str]) -> dict[str, Any]:
    if not PEER_PY.exists():
        return {"skipped": f"no {PEER_PY} (bash benchmarks/peers.sh wisardpkg)"}
    cmd = [str(PEER_PY), str(PEER_TASK), *args]
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    p = subprocess.run(cmd, capture_output=True, text=True, env=env, check=False)
    if p.returncode != 0:
        return {"skipped": f"peer failed (exit {p.returncode}): {p.stderr.strip()[-300:]}"}
    out: dict[str, Any] = json.loads(p.stdout.strip().splitlines()[-1])
    out["command"] = shlex.join(cmd)
    return out


# ------------------------------------------------------------------------------------------ table


def fmt(v: float | None) -> str:
    if v is None:
        return "-"
    if v >= 1000:
        return f"{v:,.0f}"
    return f"{v:.3g}" if v < 10 else f"{v:.1f}"


def ratio(ours: float | None, peer: float | None, invert: bool = False) -> str:
    if not ours or not peer:
        return "-"
    return f"{(peer / ours if invert else ours / peer):.2f}x"


def table(res: dict[str, Any]) -> str:
    peer = res["peer"]
    rows: list[tuple[str, ...]] = [("figure", "wisardq: median (min-max)", "wisardpkg", "ours/peer")]

    def stat(d: dict[str, float]) -> str:
        return f"{fmt(d['median'])} ({fmt(d['min'])}-{fmt(d['max'])})"

    r30, p30 = res["random30"], peer.get("random30", {})
    rows += [
        ("random30 train, patterns/s", stat(r30["train_patterns_per_s"]), fmt(p30.get("train_patterns_per_s")),
         ratio(r30["train_patterns_per_s"]["median"], p30.get("train_patterns_per_s"))),
        ("random30 classify (bleaching), patterns/s", stat(r30["classify_patterns_per_s"]),
         fmt(p30.get("classify_patterns_per_s")),
         ratio(r30["classify_patterns_per_s"]["median"], p30.get("classify_patterns_per_s"))),
        ("  same, 1 thread", stat(r30["classify_patterns_per_s_1_thread"]), fmt(p30.get("classify_patterns_per_s")),
         ratio(r30["classify_patterns_per_s_1_thread"]["median"], p30.get("classify_patterns_per_s"))),
        ("random30 train-set accuracy",
         f"{r30['accuracy']:.4f} (peer mapping {r30.get('accuracy_peer_mapping', 0):.4f})",
         fmt(p30.get("train_set_accuracy")), ""),
    ]  # fmt: skip
    pdig = {r["tuple_size"]: r for r in peer.get("digits", {}).get("by_tuple_size", [])}
    for d in res["digits"]:
        ts = d["tuple_size"]
        p = pdig.get(ts, {})
        rows += [
            (f"digits t={ts} train, patterns/s", stat(d["train_patterns_per_s"]), fmt(p.get("train_patterns_per_s")),
             ratio(d["train_patterns_per_s"]["median"], p.get("train_patterns_per_s"))),
            (f"digits t={ts} classify, patterns/s", stat(d["classify_patterns_per_s"]),
             fmt(p.get("classify_patterns_per_s")),
             ratio(d["classify_patterns_per_s"]["median"], p.get("classify_patterns_per_s"))),
            (f"digits t={ts} test accuracy",
             f"{d['accuracy']:.4f}" + (f" (peer mapping {d['accuracy_peer_mapping']:.4f})"
                                       if "accuracy_peer_mapping" in d else ""),
             fmt(p.get("test_accuracy")), ""),
        ]  # fmt: skip
    co = peer.get("cluswisard_online", {})
    for name, o in res["online"].items():
        rows += [
            (f"AutoWiSARD step, compiled loop, {name}, us", stat(o["compiled_us"]),
             fmt(co.get("train_one_us_median")) + " (train, from Python)",
             ratio(o["compiled_us"]["median"], co.get("train_one_us_median"), invert=True)),
            (f"AutoWiSARD learn() from Python, {name}, us",
             f"{fmt(o['python_call_us_median'])} (p90 {fmt(o['python_call_us_p90'])})",
             fmt(co.get("step_us_median")) + " (train+classify)",
             ratio(o["python_call_us_median"], co.get("step_us_median"), invert=True)),
        ]  # fmt: skip
    notes: list[str] = []
    for k, c in res["clusterer"]["by_count"].items():
        peer_runs = res.get("cluswisard_by_count", {}).get(k, [])
        by_setting: dict[tuple[Any, ...], list[float]] = {}
        for r in peer_runs:
            by_setting.setdefault(tuple(r["setting"]), []).append(r["purity"])
        best_peer = max((r["purity"] for r in peer_runs), default=None)
        peer_mean, peer_setting = max(((statistics.mean(v), k2) for k2, v in by_setting.items()), default=(None, None))
        f = c["fixed_over_seeds"]
        fixed_row = (f"  fixed setting, cap {k}, seeds 0-4: mean (min)", f"{f['mean']:.4f} ({f['min']:.4f})",
                     f"{fmt(peer_mean)} (best setting's mean)", ratio(f["mean"], peer_mean))  # fmt: skip
        if not c.get("best"):
            rows += [(f"digits purity, {k} clusters", "no setting of the grid gave this count", fmt(best_peer), "-"),
                     fixed_row]  # fmt: skip
            continue
        b, rb = c["best"], c["best_over_seeds"]
        rows += [
            (f"digits purity, {k} clusters: best setting, seed 0 / best run",
             f"{b['purity']:.4f} (of {c['candidates']}, median {c['median_purity']:.4f})",
             f"{fmt(best_peer)} (of {len(peer_runs)} runs)", ratio(b["purity"], best_peer)),
            ("  best setting, seeds 0-4 / best setting's runs: mean (min)", f"{rb['mean']:.4f} ({rb['min']:.4f})",
             f"{fmt(peer_mean)} ({fmt(min(by_setting[peer_setting]))})" if peer_setting else "-",
             ratio(rb["mean"], peer_mean)),
            fixed_row,
        ]  # fmt: skip
        notes.append(f"{k} clusters: best {describe(b)}; peer best setting {peer_setting} (addressSize, minScore, "
                     f"threshold, limit) of {sorted(by_setting)}")  # fmt: skip
        for score in ("fired", "relative"):
            bs = c.get(f"best_{score}")
            rows.append((f"  best with score={score}, seed 0", f"{bs['purity']:.4f}" if bs else "none", "",
                         ratio(bs["purity"], best_peer) if bs else "-"))  # fmt: skip
            if bs:
                notes.append(f"{k} clusters, best score={score}: {describe(bs)}")
    notes.append(f"fixed setting: {describe(CLUSTERER)}")
    widths = [max(len(r[i]) for r in rows) for i in range(4)]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    m = res["machine"]
    lines += ["", *notes]
    lines += [
        "",
        f"machine: {m['cpu']}, {m['cores']} cores, Python {m['python']}, numba {m['numba']} "
        f"({m['numba_threads']} threads), load average {m['loadavg_1min']:.2f}",
        f"command: {res['command']}",
        f"peer: {peer.get('command', peer.get('skipped', '-'))}",
    ]
    return "\n".join(lines)


def _m(v: float) -> str:
    """Patterns per second as docs/benchmarks.md prints them: 1.23 M from a million on."""
    return f"{v / 1e6:.2f} M" if v >= 1e6 else f"{v:,.0f}"


def markdown(res: dict[str, Any]) -> str:
    """docs/benchmarks.md's table of the supervised and online figures, from a run's raw JSON."""
    peer = res["peer"]
    p30 = peer.get("random30", {})
    r30 = res["random30"]

    def stat(d: dict[str, float]) -> str:
        return f"{_m(d['median'])} ({_m(d['min'])}-{_m(d['max'])})"

    def times(ours: float, theirs: float | None) -> str:
        return f"{ours / theirs:.1f}x" if theirs else "-"

    rows = [
        "| figure | wisardq: median (min-max) | wisardpkg | ours / peer |",
        "|---|---|---|---|",
        f"| random30 ({p30.get('n', '?')} x {p30.get('bits', 30)} bits, t = {r30['tuple_size']}) train, patterns/s | "
        f"{stat(r30['train_patterns_per_s'])} | {_m(p30.get('train_patterns_per_s', 0))} | "
        f"{times(r30['train_patterns_per_s']['median'], p30.get('train_patterns_per_s'))} |",
        f"| random30 classify (bleaching), patterns/s | {stat(r30['classify_patterns_per_s'])} | "
        f"{_m(p30.get('classify_patterns_per_s', 0))} | "
        f"{times(r30['classify_patterns_per_s']['median'], p30.get('classify_patterns_per_s'))} |",
        f"| same, 1 thread | {stat(r30['classify_patterns_per_s_1_thread'])} | "
        f"{_m(p30.get('classify_patterns_per_s', 0))} | "
        f"{times(r30['classify_patterns_per_s_1_thread']['median'], p30.get('classify_patterns_per_s'))} |",
        f"| random30 train-set accuracy | {r30['accuracy']:.4f} (peer mapping {r30['accuracy_peer_mapping']:.4f}) | "
        f"{p30.get('train_set_accuracy', '-')} | |",
    ]  # fmt: skip
    pdig = {r["tuple_size"]: r for r in peer.get("digits", {}).get("by_tuple_size", [])}
    for d in res["digits"]:
        ts, p = d["tuple_size"], pdig.get(d["tuple_size"], {})
        tr, cl = d["train_patterns_per_s"]["median"], d["classify_patterns_per_s"]["median"]
        rows += [
            f"| digits t = {ts} train / classify, patterns/s | {_m(tr)} / {_m(cl)} | "
            f"{_m(p.get('train_patterns_per_s', 0))} / {_m(p.get('classify_patterns_per_s', 0))} | "
            f"{times(tr, p.get('train_patterns_per_s'))} / {times(cl, p.get('classify_patterns_per_s'))} |",
            f"| digits t = {ts} test accuracy | {d['accuracy']:.4f} (peer mapping {d['accuracy_peer_mapping']:.4f}) | "
            f"{p.get('test_accuracy', '-')} | |",
        ]  # fmt: skip
    co = peer.get("cluswisard_online", {})
    for name, o in res["online"].items():
        c = o["compiled_us"]
        rows.append(f"| AutoWiSARD step, compiled, {name} ({o['classes']} classes), µs | {c['median']:.2f} "
                    f"({c['min']:.2f}-{c['max']:.2f}) | ClusWisard train {co.get('train_one_us_median', '-')} "
                    f"(from Python) | {times(co.get('train_one_us_median', 0), c['median'])} |")  # fmt: skip
    for name, o in res["online"].items():
        step = co.get("step_us_median", "-")
        rows.append(f"| AutoWiSARD `learn()` from Python, {name}, µs | {o['python_call_us_median']:.2f} "
                    f"(p90 {o['python_call_us_p90']:.2f}) | ClusWisard train + classify {step} "
                    f"| {times(co.get('step_us_median', 0), o['python_call_us_median'])} |")  # fmt: skip
    m = res["machine"]
    rows += ["", f"`{res['command']}`; {m['cores']} cores, numba {m['numba']} ({m['numba_threads']} threads), "
             f"load average {m['loadavg_1min']:.2f}; peer: wisardpkg {peer.get('version', '-')}."]  # fmt: skip
    return "\n".join(rows) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="small sizes (smoke test)")
    ap.add_argument("--json", action="store_true", help="print JSON instead of the table")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--clus-runs", type=int, default=3, help="ClusWisard clustering runs (time-seeded)")
    ap.add_argument("--no-peer", action="store_true")
    ap.add_argument("--from-json", type=Path, help="do not run: redraw from an earlier run's raw JSON")
    ap.add_argument("--into", type=Path, nargs="+", default=[],
                    help="rewrite the generated section 'wnn' of these Markdown files with the table")  # fmt: skip
    args = ap.parse_args()
    if args.from_json is not None:
        raw = json.loads(args.from_json.read_text())
        command = shlex.join(["python", "benchmarks/bench_wnn.py", *sys.argv[1:]])
        try:
            docsection.write_into(args.into, "wnn", markdown(raw), command)
        except (OSError, UsageError) as e:
            print(f"--into: {e}", file=sys.stderr)
            raise SystemExit(2) from None
        print(markdown(raw))
        return
    reps = 1 if args.quick else args.repeats
    n = 2000 if args.quick else 20000
    res: dict[str, Any] = {"command": shlex.join(["python", "benchmarks/bench_wnn.py", *sys.argv[1:]])}
    x30, y30 = random30(n)
    res["random30"] = supervised(x30, y30, x30, y30, 3, reps)
    x, y, tr, te = digits()
    res["digits"] = [supervised(x[tr], y[tr], x[te], y[te], ts, reps) for ts in (2, 4, 8, 16, 32)]
    stream = online30(1000 + (500 if args.quick else 100_000))
    from harness.bench import peer_world, robot_patterns

    robot = robot_patterns(peer_world(), 1_000 if args.quick else 100_000)
    res["online"] = {
        "robot stream, paper-sim": online_step(robot, reps),
        "peer stream, paper-sim": online_step(stream, reps),
        "peer stream, t=3 cap 20": online_step(stream, reps, tuple_size=3, max_classes=20),
    }
    grids = {"window": CLUS_GRID, "cap": CAP_GRID}
    if args.quick:
        grids = {m: {k: v[::2] if len(v) > 2 else v for k, v in g.items()} for m, g in grids.items()}
    res["clusterer"] = clusterer(x, y, [10, 20, 30], grids)
    res["peer"] = {"skipped": "--no-peer"} if args.no_peer else run_peer(["--quick"] if args.quick else [])
    by_count: dict[str, list[dict[str, Any]]] = {}
    runs = [res["peer"]] if "cluswisard_digits" in res["peer"] else []
    for _ in range(max(0, args.clus_runs - 1) if runs else 0):
        time.sleep(1.0)  # wisardpkg reseeds from time(NULL): a new second, a new mapping
        runs.append(run_peer(["--only", "cluswisard_digits"] + (["--quick"] if args.quick else [])))
    for run in runs:
        for s in run.get("cluswisard_digits", {}).get("settings", []):
            key = (s["addressSize"], s["minScore"], s["threshold"], s["discriminatorsLimit"])
            by_count.setdefault(str(s["clusters"]), []).append({"setting": key, "purity": s["purity"]})
    res["cluswisard_by_count"] = by_count
    res["machine"] = machine()
    print(json.dumps(res, indent=1, default=str) if args.json else table(res))


if __name__ == "__main__":
    main()
