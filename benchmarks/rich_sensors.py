"""Where AutoWiSARD earns its place (issue 25): five state makers on the 13 sonars thermometer-coded at
several levels and noises, on held-out seeds and worlds, with a greedy evaluation and transfer.

Each robot is sonar13-fine's file (13 sonars, 1.5 m, sonar13's body) with ``levels`` cuts per sonar and
``sigma_rel`` range noise (``--levels 0``: the paper's sonar13 under ``nav``, AutoWiSARD only). Each state
maker runs the ``nav-fine`` preset's agent (its Q-learning, rewards and exploration) with the maker's
settings from :data:`MAKERS`, chosen by ``--calibrate`` on :data:`CALIBRATION_RUNS` only. Per run, in-process:

* learn ``--cycles`` cycles from nothing in the run's world; the first and last ``--window`` cycles'
  hits and forward share, states, model bytes, learning cycles/s;
* greedy evaluation (epsilon 0, ``--starts`` random starts of ``--eval-cycles`` cycles, as ``wisardq eval``)
  of the final knowledge in its world and in an unseen world, learning frozen
  (:func:`wisardq.loop.evaluate.run_frozen`) and learning on (:func:`~wisardq.loop.evaluate.run_learning`);
* transfer: the final knowledge carried into the unseen world, learning on, hits in its first
  ``--transfer-cycles`` cycles (the same seed's carry of every maker, so the differences pair).

Held out: seeds :data:`~wisardq.experiments.seeds.NAV_REPORT_SEEDS` (3000-3019), worlds env1, env2 and
generated worlds :data:`~wisardq.experiments.seeds.NAV_WORLD_SEEDS` 0-9; seed i learns in world i mod W
and is judged unseen in world (i + 1) mod W. Nothing was tuned on them.

    python benchmarks/rich_sensors.py --calibrate --out docs/rich-sensors --into docs/rich-sensors.md --jobs 2
    python benchmarks/rich_sensors.py --levels 0,8 --noise 0.03 --out docs/rich-sensors --into docs/rich-sensors.md
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from raw_json import script_command

from wisardq.config import settings as S
from wisardq.config.presets import for_pattern, preset
from wisardq.experiments.common import mean_ci
from wisardq.experiments.navigation import GENERATED_KINDS
from wisardq.experiments.seeds import NAV_REPORT_SEEDS, NAV_WORLD_SEEDS
from wisardq.loop.evaluate import LEARNING, coverage_cells, run_starts, seed_eval_noise, start_poses
from wisardq.loop.session import RobotRun, Session, Trace, begin_run, make_body, resolve_world
from wisardq.output import docsection
from wisardq.robot import FORWARD
from wisardq.sim.robot_file import RobotDef, robot_from_dict, robot_path
from wisardq.sim.world import World
from wisardq.sim.worldgen import generated_world

PRESET = "nav-fine"
SECTION = "rich-sensors"
# The candidate settings of each maker on top of nav-fine (``--calibrate`` runs them all on CALIBRATION_RUNS;
# the report runs each maker's best, MAKERS). Window edges are fractions of the RAMs, given here as counts.
T8 = ("autowisard.tuple_size=8",)  # 13 RAMs of 104 bits: 0.77 -> 10, 0.85 -> 11, 0.9 -> 12, 1.0 -> 13
CANDIDATES: dict[str, dict[str, tuple[str, ...]]] = {
    "autowisard": {
        "nav-fine: 1-bit tuples, 102/103 of 104": (),
        "2-bit tuples, 50/51 of 52": ("autowisard.tuple_size=2", "autowisard.w_min=0.97", "autowisard.w_max=0.98"),
        "4-bit tuples, 24/25 of 26": ("autowisard.tuple_size=4", "autowisard.w_min=0.93", "autowisard.w_max=0.97"),
        "4-bit tuples, 23/24 of 26": ("autowisard.tuple_size=4", "autowisard.w_min=0.89", "autowisard.w_max=0.93"),
        "8-bit tuples, 11/12 of 13": (*T8, "autowisard.w_min=0.85", "autowisard.w_max=0.9"),
        "8-bit, 11/12, train at the cap": (*T8, "autowisard.w_min=0.85", "autowisard.w_max=0.9",
                                           "autowisard.at_cap=train"),
        "8-bit, 11/12, cap 8,192": (*T8, "autowisard.w_min=0.85", "autowisard.w_max=0.9",
                                    "autowisard.max_classes=8192"),
        "8-bit, 10/12 (trains)": (*T8, "autowisard.w_min=0.77", "autowisard.w_max=0.9"),
        "8-bit, 10/12 (trains), theta 13": (*T8, "autowisard.w_min=0.77", "autowisard.w_max=0.9",
                                            "autowisard.theta=13"),
        "8-bit, 10/11": (*T8, "autowisard.w_min=0.77", "autowisard.w_max=0.85"),
        # bleaching breaks ties between trained classes by their counts (docs/autowisard.md #4): only where
        # full training raises counts, so paired with the two candidates above that train
        "8-bit, 10/12 (trains), bleaching": (*T8, "autowisard.w_min=0.77", "autowisard.w_max=0.9",
                                             "autowisard.bleaching=true"),
        "8-bit, 11/12, train at the cap, bleaching": (*T8, "autowisard.w_min=0.85", "autowisard.w_max=0.9",
                                                      "autowisard.at_cap=train", "autowisard.bleaching=true"),
    },
    "exact": {"cap 16,384": ("state_maker=exact", "autowisard.max_classes=16384"),
              "cap 4,096": ("state_maker=exact",)},
    "leader": {f"radius {r}": ("state_maker=leader", f"state_options.radius={r}") for r in (1, 2, 3, 4)},
    "kmeans": {"k = 4,096": ("state_maker=kmeans",),
               "k = 1,024": ("state_maker=kmeans", "autowisard.max_classes=1024")},
    "cluswisard": {
        "nav-fine's AutoWiSARD": ("state_maker=cluswisard",),
        "8-bit, 10/12 (trains), theta 20": ("state_maker=cluswisard", *T8, "autowisard.w_min=0.77",
                                            "autowisard.w_max=0.9"),
    },
}
# Calibration: (world, seed) pairs from NAV_CALIBRATION_SEEDS and NAV_CALIBRATION_WORLD_SEEDS, none reported.
CALIBRATION_RUNS = [("env1", 100), ("env2", 100), ("env1", 101), ("env2", 101),
                    ("gen:900", 102), ("gen:901", 102), ("gen:900", 103), ("gen:901", 103)]  # fmt: skip
# Each maker's setting in the report: the candidate with the fewest last-window hits over CALIBRATION_RUNS
# among those with no run below 50 % forward (docs/rich-sensors/calibration.json has every candidate).
MAKERS: dict[str, tuple[str, ...]] = {
    "autowisard": CANDIDATES["autowisard"]["nav-fine: 1-bit tuples, 102/103 of 104"],
    "exact": CANDIDATES["exact"]["cap 4,096"],
    "leader": CANDIDATES["leader"]["radius 1"],
    "kmeans": CANDIDATES["kmeans"]["k = 4,096"],
    "cluswisard": CANDIDATES["cluswisard"]["nav-fine's AutoWiSARD"],
}


def robot_variant(levels: int, sigma_rel: float) -> RobotDef:
    """sonar13-fine's file with ``levels`` thermometer cuts per sonar and ``sigma_rel`` range noise."""
    d = yaml.safe_load(robot_path("sonar13-fine").read_text())
    d["robot"] = f"sonar13-l{levels}-n{round(sigma_rel * 100)}"
    d["encoding"] = {"kind": "thermometer", "levels": levels}
    d["noise"] = {"sigma_rel": sigma_rel} if sigma_rel > 0 else {}
    return robot_from_dict(d, source=f"<{d['robot']}>")


def world_named(spec: str) -> World:
    """A built-in world, or ``gen:S``: generated world S of kind GENERATED_KINDS[S % 4] (as the kinds in turn of
    wisardq.experiments.navigation.generated_worlds over NAV_WORLD_SEEDS and NAV_CALIBRATION_WORLD_SEEDS)."""
    if spec.startswith("gen:"):
        seed = int(spec[4:])
        return generated_world(seed, GENERATED_KINDS[seed % len(GENERATED_KINDS)])
    return resolve_world(spec)


def report_worlds(n_generated: int) -> list[str]:
    return ["env1", "env2", *(f"gen:{s}" for s in list(NAV_WORLD_SEEDS)[:n_generated])]


def windows(trace: Trace, n: int) -> dict[str, float]:
    moved = (trace.actions == FORWARD) & ~trace.hits
    return {"hits_first": int(trace.hits[:n].sum()), "hits_last": int(trace.hits[-n:].sum()),
            "forward_first": float(moved[:n].mean()), "forward_last": float(moved[-n:].mean())}  # fmt: skip


def body_in(world: World, robot: RobotDef | None, seed: int, preset_name: str) -> Any:
    """The run's body: the robot file's, or (``robot`` None) the paper's sonar13 with the preset's body."""
    return make_body(world, "sonar13" if robot is None else "file", seed, None, preset_name, robot)


def greedy(agent: Any, world: World, robot: RobotDef | None, seed: int, preset_name: str, starts: int,
           cycles: int) -> dict[str, float]:  # fmt: skip
    """``wisardq eval``'s measures of the agent in ``world`` from random starts only, learning frozen and learning
    on (``--learning on``: epsilon 0, each start from the final knowledge)."""
    body = body_in(world, robot, seed, preset_name)
    free = coverage_cells(world, radius=body.radius_m)
    poses = start_poses(dataclasses.replace(world, start=None), body.radius_m, starts, seed)
    out: dict[str, float] = {}
    for mode in LEARNING:
        seed_eval_noise(body, seed)
        done = run_starts(agent, body, poses, cycles, free, mode)
        total = starts * cycles
        out[f"hit_rate_{mode}"] = sum(s.hits for s in done) / total
        out[f"forward_share_{mode}"] = sum(s.forward_moves for s in done) / total
    return out


def one(job: dict[str, Any]) -> dict[str, Any]:
    """One run: learn in ``home``; unless it is a calibration run, judge it greedily and carry it to ``away``.
    ``levels`` 0 is the paper's sonar13 (Table 1) under ``nav``, the greedy target's other robot."""
    paper = job["levels"] == 0
    robot = None if paper else robot_variant(job["levels"], job["noise"])
    name = "nav" if paper else PRESET
    base = preset(name) if robot is None else for_pattern(preset(name), robot.pattern_bits)
    cfg = S.agent_config(base, S.parse_assignments(list(job["settings"]), "sonar13" if paper else "file"))
    home, seed = world_named(job["home"]), job["seed"]
    kind = "sonar13" if paper else "file"
    session = Session.start(home, kind, job["cycles"], [seed], preset_name=name, config=cfg, robot_def=robot)
    t = time.perf_counter()
    while not session.finished:
        session.advance(5_000)
    learn_s = time.perf_counter() - t
    (run,) = session.finish()
    agent = run.agent
    row = {k: job[k] for k in ("levels", "noise", "maker", "label", "seed")}
    row.update(world=job["home"], **windows(run.trace, job["window"]), states=agent.n_states,
               cap_events=agent.states.cap_events,
               model_bytes=int(agent.states.memory_bytes() + agent.q.q_values().nbytes),
               cycles_per_s=job["cycles"] / learn_s)  # fmt: skip
    if job["away"] is None:
        return row
    away = world_named(job["away"])
    row["unseen"] = job["away"]
    row["greedy_home"] = greedy(agent, home, robot, seed, name, job["starts"], job["eval_cycles"])
    row["greedy_unseen"] = greedy(agent, away, robot, seed, name, job["starts"], job["eval_cycles"])
    # transfer: the learned agent goes on learning in the unseen world
    begin_run(agent)
    carried = RobotRun(body_in(away, robot, seed, name), agent, name, seed, agent.n_states,
                       Trace.empty(job["transfer_cycles"]))  # fmt: skip
    moved = Session(away, [carried], job["transfer_cycles"], robot_def=robot)
    moved.advance(job["transfer_cycles"])
    (after,) = moved.finish()
    row["transfer_hits"] = int(after.trace.hits.sum())
    return row


def paired_interval(a: list[float], b: list[float]) -> tuple[float, float, float]:
    """Mean of the paired differences a - b and its 95 % bootstrap interval (the reports' mean_ci)."""
    e = mean_ci(np.asarray(a, dtype=float) - np.asarray(b, dtype=float))
    return e.value, e.lo, e.hi


def per_world(cell: list[dict[str, Any]], world: str, key: str) -> float:
    """AutoWiSARD's mean of ``key`` over the seeds that learned in ``world``."""
    return float(np.mean([r[key] for r in cell if r["maker"] == "autowisard" and r["world"] == world]))


def render(raw: dict[str, Any]) -> str:
    rows, n = raw["rows"], raw["window"]
    name = raw.get("name", SECTION)
    lines = [f"Means over {len(raw['seeds'])} held-out seeds ({raw['seeds'][0]}-{raw['seeds'][-1]}), "
             f"{raw['cycles']:,} cycles, worlds {', '.join(raw['worlds'])}; raw: "
             f"[rich-sensors/{name}.json](rich-sensors/{name}.json).", ""]  # fmt: skip
    for levels, noise in sorted({(r["levels"], r["noise"]) for r in rows}):
        cell = [r for r in rows if r["levels"] == levels and r["noise"] == noise]
        title = "sonar13 (Table 1, 30 bits) under `nav`" if levels == 0 else \
            f"{13 * levels} bits ({levels} levels), noise {noise:.0%}, under `{PRESET}`"  # fmt: skip
        lines += [f"**{title}**", "",
                  f"| maker | hits first / last {n:,} | forward first / last | runs < 50 % forward | states | "
                  "model KB | cycles/s | greedy, frozen, home / unseen: hits, fwd | greedy, learning on, home / "
                  "unseen: hits, fwd | transfer hits |",
                  "|---|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
        for maker in raw["makers"]:
            rs = [r for r in cell if r["maker"] == maker]
            if not rs:
                continue

            def m(key: str, rs: list[dict[str, Any]] = rs) -> float:
                return float(np.mean([r[key] for r in rs]))

            def g(side: str, key: str, rs: list[dict[str, Any]] = rs) -> float:
                return float(np.mean([r[side][key] for r in rs]))

            def greedy_cell(mode: str, rs: list[dict[str, Any]] = rs) -> str:
                if "greedy_home" not in rs[0]:
                    return "-"
                return " / ".join(f"{g(side, 'hit_rate_' + mode):.2%}, {g(side, 'forward_share_' + mode):.1%}"
                                  for side in ("greedy_home", "greedy_unseen"))  # fmt: skip

            low = sum(r["forward_last"] < 0.5 for r in rs)
            calibrated = next(k for k, v in CANDIDATES[maker].items() if v == MAKERS[maker])
            shown = maker if rs[0]["label"] == calibrated else f"{maker}, {rs[0]['label']}"  # a --candidate run
            lines.append(
                f"| {shown} | {m('hits_first'):.1f} / {m('hits_last'):.1f} | {m('forward_first'):.3f} / "
                f"{m('forward_last'):.3f} | {low} of {len(rs)} | {m('states'):,.0f} | {m('model_bytes') / 1024:,.0f} | "
                f"{m('cycles_per_s'):,.0f} | {greedy_cell('frozen')} | {greedy_cell('on')} | "
                + (f"{m('transfer_hits'):.1f} |" if "transfer_hits" in rs[0] else "- |")
            )  # fmt: skip
        worlds = list(dict.fromkeys(r["world"] for r in cell))
        if "greedy_home" in cell[0] and len(worlds) > 1:  # the report's per-world check of the targets
            lines += ["", f"AutoWiSARD per world, last {n:,}: " + "; ".join(
                f"{w} {per_world(cell, w, 'hits_last') / n:.2%} hits, {per_world(cell, w, 'forward_last'):.1%} forward"
                for w in worlds) + "."]  # fmt: skip
        aw = sorted((r for r in cell if r["maker"] == "autowisard" and "transfer_hits" in r), key=lambda r: r["seed"])
        for other in ("exact", "leader"):
            ot = sorted((r for r in cell if r["maker"] == other), key=lambda r: r["seed"])
            if aw and len(ot) == len(aw):
                mean, lo, hi = paired_interval([r["transfer_hits"] for r in aw], [r["transfer_hits"] for r in ot])
                lines.append(f"\nTransfer, autowisard − {other}, hits in the first {raw['transfer_cycles']:,} cycles "
                             f"in the unseen world: {mean:+.1f} (95 % paired interval {lo:+.1f} to {hi:+.1f}).")
        lines.append("")
    return "\n".join(lines)


def render_summary(raw: dict[str, Any]) -> str:
    """README's table: sonar13-fine (8 levels, 3 % noise) under nav-fine, per maker, and sonar13 under nav."""
    lines = [f"| robot, state maker | last {raw['window']:,} of {raw['cycles']:,}: hits / forward | "
             "greedy in an unseen world, frozen: hits / forward | the same, learning on |", "|---|---|---|---|"]
    cells = [(8, 0.03, mk) for mk in raw["makers"]] + [(0, 0.0, "autowisard")]
    for levels, noise, maker in cells:
        rs = [r for r in raw["rows"] if (r["levels"], r["noise"], r["maker"]) == (levels, noise, maker)]
        if not rs:
            continue
        n = len(rs) * raw["window"]
        hits, fwd = sum(r["hits_last"] for r in rs) / n, float(np.mean([r["forward_last"] for r in rs]))
        g = {k: float(np.mean([r["greedy_unseen"][k] for r in rs])) for k in rs[0]["greedy_unseen"]}
        who = f"sonar13-fine, {maker}" if levels else "sonar13 (Table 1, `nav`), autowisard"
        lines.append(f"| {who} | {hits:.2%} / {fwd:.1%} | {g['hit_rate_frozen']:.2%} / {g['forward_share_frozen']:.1%} "
                     f"| {g['hit_rate_on']:.2%} / {g['forward_share_on']:.1%} |")  # fmt: skip
    return "\n".join(lines) + "\n"


def summarise(rows: list[dict[str, Any]]) -> dict[str, float]:
    n = len(rows)
    return {"runs": n, "hits_last": sum(r["hits_last"] for r in rows) / n,
            "forward_last": sum(r["forward_last"] for r in rows) / n,
            "min_forward_last": min(r["forward_last"] for r in rows),
            "states": sum(r["states"] for r in rows) / n,
            "cap_events": sum(r["cap_events"] for r in rows) / n}  # fmt: skip


def best_candidate(summaries: dict[str, dict[str, float]]) -> str:
    """The fewest last-window hits among the candidates with no run below 50 % forward (else all of them)."""
    fit = {k: v for k, v in summaries.items() if v["min_forward_last"] >= 0.5} or summaries
    return min(fit, key=lambda k: fit[k]["hits_last"])


def render_calibration(raw: dict[str, Any]) -> str:
    lines = [f"Calibration: {raw['cycles']:,} cycles on {len(raw['runs'])} (world, seed) pairs "
             f"({', '.join(f'{w}/{s}' for w, s in raw['runs'])}); means over them. Raw: "
             "[rich-sensors/calibration.json](rich-sensors/calibration.json).", "",
             f"| maker | setting | hits, last {raw['window']:,} | forward, last | lowest forward | states | "
             "cap events | chosen |", "|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for maker, cands in raw["summaries"].items():
        for label, v in cands.items():
            chosen = "**yes**" if raw["chosen"][maker] == label else ""
            lines.append(f"| {maker} | {label} | {v['hits_last']:.1f} | {v['forward_last']:.3f} | "
                         f"{v['min_forward_last']:.3f} | {v['states']:,.0f} | {v['cap_events']:,.0f} | "
                         f"{chosen} |")  # fmt: skip
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--calibrate", action="store_true", help="run every candidate setting on CALIBRATION_RUNS")
    ap.add_argument("--levels", default="4,8,16", help="thermometer levels per sonar, comma-separated")
    ap.add_argument("--noise", default="0,0.03", help="range noise (sigma_rel), comma-separated")
    ap.add_argument("--makers", default=",".join(MAKERS), help="state makers, comma-separated")
    ap.add_argument("--seeds", type=int, default=20, help="first N held-out seeds (NAV_REPORT_SEEDS)")
    ap.add_argument("--generated", type=int, default=10, help="generated held-out worlds (NAV_WORLD_SEEDS)")
    ap.add_argument("--cycles", type=int, default=20_000)
    ap.add_argument("--window", type=int, default=2_000)
    ap.add_argument("--starts", type=int, default=4)
    ap.add_argument("--eval-cycles", type=int, default=2_000)
    ap.add_argument("--transfer-cycles", type=int, default=1_000)
    ap.add_argument("--no-greedy", action="store_true", help="learning figures only (no greedy evaluation or transfer)")
    ap.add_argument("--summary", action="store_true", help="render README's summary table (with --from-json)")
    ap.add_argument("--name", default=SECTION, help="the raw JSON's file name and the doc section (%(default)s)")
    ap.add_argument("--candidate", action="append", default=[], metavar="MAKER=LABEL",
                    help="run MAKER with this CANDIDATES setting instead of its calibrated one (a side question "
                    "asked of the held-out runs, not a choice made on them), e.g. 'leader=radius 2'")  # fmt: skip
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--out", type=Path, help="write rich-sensors.json (or calibration.json) into this folder")
    ap.add_argument("--from-json", type=Path, metavar="DIR", help="render DIR's JSON instead of running")
    ap.add_argument("--into", type=Path, nargs="*", default=[], help="rewrite the generated section of these files")
    args = ap.parse_args(argv)
    command = script_command("benchmarks/rich_sensors.py", argv)
    name = "calibration.json" if args.calibrate else f"{args.name}.json"
    makers = args.makers.split(",")
    if unknown := sorted(set(makers) - set(MAKERS)):
        ap.error(f"--makers: unknown {', '.join(unknown)}; expected some of {', '.join(MAKERS)}")
    settings = dict(MAKERS)
    for item in args.candidate:
        mk, _, label = item.partition("=")
        if label not in CANDIDATES.get(mk, {}):
            ap.error(f"--candidate {item}: expected MAKER=LABEL with a label of CANDIDATES[MAKER], e.g. "
                     f"'leader=radius 2'")  # fmt: skip
        settings[mk] = CANDIDATES[mk][label]
    common = {"cycles": args.cycles, "window": args.window, "starts": args.starts, "eval_cycles": args.eval_cycles,
              "transfer_cycles": args.transfer_cycles}  # fmt: skip
    if args.from_json:
        raw = json.loads((args.from_json / name).read_text())
    elif args.calibrate:  # sonar13-fine itself: 8 levels, 3 % noise
        jobs = [{**common, "levels": 8, "noise": 0.03, "maker": mk, "label": label, "settings": st, "seed": seed,
                 "home": world, "away": None}
                for mk in makers for label, st in CANDIDATES[mk].items()
                for world, seed in CALIBRATION_RUNS]  # fmt: skip
        rows = run_jobs(jobs, args.jobs)
        summaries = {mk: {label: summarise([r for r in rows if r["maker"] == mk and r["label"] == label])
                          for label in CANDIDATES[mk]} for mk in makers}  # fmt: skip
        raw = {"command": command, "preset": PRESET, "robot": "sonar13-fine", "runs": CALIBRATION_RUNS,
               **common, "summaries": summaries, "chosen": {mk: best_candidate(summaries[mk]) for mk in makers},
               "rows": rows}  # fmt: skip
    else:
        seeds = list(NAV_REPORT_SEEDS)[: args.seeds]
        worlds = report_worlds(args.generated)
        label = {mk: next(k for k, v in CANDIDATES[mk].items() if v == settings[mk]) for mk in makers}
        # levels 0: the paper's sonar13 under nav, AutoWiSARD only (one noise: none)
        cells = sorted({(int(lv), 0.0 if int(lv) == 0 else float(nz))
                        for lv in args.levels.split(",") for nz in args.noise.split(",")})  # fmt: skip
        jobs = [{**common, "levels": lv, "noise": nz, "maker": mk, "label": label[mk], "settings": settings[mk],
                 "seed": s, "home": worlds[i % len(worlds)],
                 "away": None if args.no_greedy else worlds[(i + 1) % len(worlds)]}
                for lv, nz in cells for i, s in enumerate(seeds) for mk in makers
                if lv != 0 or mk == "autowisard"]  # fmt: skip
        raw = {"command": command, "name": args.name, "preset": PRESET, "makers": makers,
               "maker_settings": {mk: list(settings[mk]) for mk in makers}, "seeds": seeds, "worlds": worlds,
               **common, "rows": run_jobs(jobs, args.jobs)}  # fmt: skip
    if args.out and not args.from_json:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / name).write_text(json.dumps(raw, indent=1) + "\n")
    if args.summary:
        table, section = render_summary(raw), "rich-sensors-summary"
    elif args.calibrate:
        table, section = render_calibration(raw), "rich-sensors-calibration"
    else:
        table, section = render(raw), raw.get("name", SECTION)
    print(table)
    docsection.write_into(args.into, section, table, command if args.summary else raw["command"])
    return 0


def run_jobs(jobs: list[dict[str, Any]], n: int) -> list[dict[str, Any]]:
    with ProcessPoolExecutor(n) as pool:
        return list(pool.map(one, jobs))


if __name__ == "__main__":
    sys.exit(main())
