"""A `pip install wisardq` user's first run, measured (issue 17, item 2: within the cold goal too).

    .venv/bin/python benchmarks/bench_wheel_start.py                        # docs/bench/wheel_start.json
    .venv/bin/python benchmarks/bench_wheel_start.py --repeats 1 --out /tmp/x
    .venv/bin/wisardq bench --render docs/bench --into docs/benchmarks.md   # its table in the docs

``wisardq bench`` times the README's default run in this checkout's editable install with an empty
``NUMBA_CACHE_DIR``. A user who installs the package has neither: numba caches beside the
installed package, Python has only what pip compiled, and nothing of ours ran before. So this
builds the wheel of the checkout once (``pip wheel --no-deps``) and then, per repeat:

* a fresh venv and ``pip install`` of the wheel (its dependencies from the package index, or pip's
  own cache, as for any user; timed, but not part of the start-up);
* the README's default run (:data:`harness.bench.DEFAULT_RUN`) twice, from an empty folder, with a
  fresh ``HOME`` and an environment of only ``PATH`` and ``HOME``: the first is the cold start,
  the second the warm one;
* side by side, the cold start as ``wisardq bench`` times it (this checkout, an empty
  ``NUMBA_CACHE_DIR``), so that the ratio of the two holds whatever the machine's load does to both.

Each figure is the median and min-max of the repeats, every value kept in the JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

from harness.bench import DEFAULT_RUN, Stat, program
from raw_json import run_script, script_raw, timed, write_script_raw

ROOT = Path(__file__).resolve().parent.parent
OUT_NAME = "wheel_start.json"


def run(cmd: list[str], *, env: dict[str, str] | None = None, cwd: Path | None = None) -> float:
    """Wall seconds of ``cmd`` (:func:`raw_json.timed`)."""
    return timed(cmd, env, cwd)["wall_s"]


def build_wheel(into: Path) -> Path:
    run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--quiet", "-w", str(into), str(ROOT)])
    (wheel,) = into.glob("wisardq-*.whl")
    return wheel


VERSIONS = "import sys, numba, numpy, llvmlite; print(sys.version.split()[0], numba.__version__, numpy.__version__, " \
           "llvmlite.__version__)"  # fmt: skip


def one_user(wheel: Path, tmp: Path, checkout_first: bool) -> dict[str, Any]:
    """Seconds of: a fresh venv with the wheel installed, its default run twice, and the checkout's cold run
    (before the wheel's runs or after them: the repeats alternate, so that neither always runs on a warmer machine)."""
    venv = tmp / "venv"
    run([sys.executable, "-m", "venv", str(venv)])
    install = run([str(venv / "bin" / "python"), "-m", "pip", "install", "--quiet", str(wheel)])
    home, work = tmp / "home", tmp / "work"
    home.mkdir()
    work.mkdir()
    env = {"PATH": f"{venv / 'bin'}:/usr/bin:/bin", "HOME": str(home)}
    wisardq = str(venv / "bin" / "wisardq")
    checkout_env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp / "checkout-cache")}

    def checkout() -> float:
        return run([*program(), *DEFAULT_RUN, "--out", str(work / "checkout"), "--quiet"], env=checkout_env)

    first = checkout() if checkout_first else None
    cold = run([wisardq, *DEFAULT_RUN, "--out", str(work / "cold"), "--quiet"], env=env, cwd=work)
    warm = run([wisardq, *DEFAULT_RUN, "--out", str(work / "warm"), "--quiet"], env=env, cwd=work)
    versions = subprocess.run([str(venv / "bin" / "python"), "-c", VERSIONS], env=env, check=True,
                              capture_output=True, text=True).stdout.split()  # fmt: skip
    return {"install_s": install, "cold_s": cold, "warm_s": warm,
            "checkout_cold_s": first if first is not None else checkout(),
            "venv": dict(zip(("python", "numba", "numpy", "llvmlite"), versions, strict=True))}  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, choices=range(1, 21), default=3, metavar="1..20",
                    help="fresh users (venvs) to time (default 3)")  # fmt: skip
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "bench", help="folder (default docs/bench/)")
    args = ap.parse_args()
    res = script_raw("benchmarks/bench_wheel_start.py", sys.argv[1:])
    res["run"] = shlex.join(["wisardq", *DEFAULT_RUN])
    users = []
    with tempfile.TemporaryDirectory(prefix="wisardq-wheel-") as tmp_s:
        tmp = Path(tmp_s)
        wheel = build_wheel(tmp / "dist")
        res["wheel"] = wheel.name
        for r in range(args.repeats):
            users.append(one_user(wheel, tmp / f"user{r}", checkout_first=r % 2 == 1))
            u = users[-1]
            print(f"user {r}: install {u['install_s']:.1f} s, cold {u['cold_s']:.2f} s, warm {u['warm_s']:.2f} s; "
                  f"the checkout's cold run {u['checkout_cold_s']:.2f} s", flush=True)  # fmt: skip
    for key in ("install_s", "cold_s", "warm_s", "checkout_cold_s"):
        res[key] = Stat([u[key] for u in users], "s").to_dict()
    res["cold_vs_checkout_cold"] = res["cold_s"]["median"] / res["checkout_cold_s"]["median"]
    res["venvs"] = [json.loads(v) for v in sorted({json.dumps(u["venv"], sort_keys=True) for u in users})]
    write_script_raw(res, args.out, OUT_NAME)


if __name__ == "__main__":
    run_script(main, "bench_wheel_start")
