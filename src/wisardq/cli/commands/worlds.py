"""``wisardq worlds``: the built-in worlds, the summary of world files, or a generated world.

  wisardq worlds [NAME_OR_PATH ...] [--json]
  wisardq worlds generate --seed S [--kind rooms|clutter|corridors|mixed] [--out W.yaml [--overwrite]] [--json]

``generate`` writes a seeded random world (docs/worlds.md): the same seed and kind give the same
file, byte for byte. Without --out the YAML goes to stdout. To describe a world file that is
itself named ``generate``, write ``./generate``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from wisardq.cli import echo
from wisardq.cli.argtypes import seed as seed_arg
from wisardq.errors import UsageError
from wisardq.files import manifest, target_lock
from wisardq.files.disk import cannot_write
from wisardq.loop.session import resolve_world
from wisardq.sim.world import World, builtin_worlds, load_world

GENERATE = "generate"
GENERATE_ONLY = ("seed", "kind", "out", "overwrite")
KIND_CHOICES = "rooms|clutter|corridors|mixed"  # wisardq.sim.worldgen.KINDS (imported only to generate)


def add_parser(sub: Any) -> None:
    p = sub.add_parser(
        "worlds",
        help="list the built-in worlds (or describe world files)",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
        usage="wisardq worlds [NAME_OR_PATH ...] [--json]\n"
        "       wisardq worlds generate --seed S [--kind K] [--out W.yaml [--overwrite]] [--json]",
    )
    p.add_argument("paths", nargs="*", help="world names or YAML paths to describe (default: all built-in)")
    p.add_argument("--json", action="store_true", help="print JSON")
    g = p.add_argument_group("generate")
    g.add_argument("--seed", type=seed_arg, help="the world's seed, an integer in [0, 2**64)")
    g.add_argument("--kind", metavar=KIND_CHOICES, help="the kind of world (default mixed)")
    g.add_argument("--out", metavar="W.yaml", help="file to write (default: the YAML to stdout)")
    g.add_argument("--overwrite", action="store_true", help="replace an existing --out file")
    p.set_defaults(func=run)


def _row(w: World) -> dict[str, Any]:
    return {
        "name": w.name,
        "size_m": list(w.size),
        "segments": int(w.segments.shape[0]),
        "circles": int(w.circles.shape[0]),
        "start": list(w.start) if w.start is not None else None,
        "source": str(w.source) if w.source else None,
    }


def _line(r: dict[str, Any]) -> str:
    start = "random free pose" if r["start"] is None else "start ({:.2f}, {:.2f}, {:.0f} deg)".format(*r["start"])
    size = "{:g} x {:g} m".format(*r["size_m"])
    return f"{r['name']:<12} {size:<12} {r['segments']:>4} segments {r['circles']:>3} circles  {start}"


def run(args: argparse.Namespace) -> int:
    if args.paths[:1] == [GENERATE]:
        return _generate(args)
    for name in GENERATE_ONLY:
        if getattr(args, name) not in (None, False):
            raise UsageError(f"--{name} is for 'wisardq worlds generate --seed S ...'")
    rows = [_row(resolve_world(name)) for name in args.paths or builtin_worlds()]
    if args.json:
        echo(json.dumps(rows, indent=1))
        return 0
    for r in rows:
        echo(_line(r))
    return 0


def _check_out(out: Path, overwrite: bool) -> None:
    """Fail before writing anything: --out must be a file path whose folders are folders."""
    target_lock.refuse_link(out, f"--out {out}")
    if out.is_dir():
        raise UsageError(f"--out {out}: is a folder; expected the path of a world file to write, e.g. {out / 'w.yaml'}")
    for parent in out.parents:
        if parent.exists():
            if not parent.is_dir():
                raise UsageError(f"--out {out}: {parent} is a file, not a folder; expected a path inside a folder")
            break
    if out.exists() and not overwrite:
        raise UsageError(f"--out {out}: file exists; choose another --out or pass --overwrite to replace it")
    if out.parent.is_dir():  # --overwrite replaces only a world file wisardq wrote there
        manifest.check_claim(out.parent, [out.name], overwrite=overwrite, what=f"--out {out}")


def _generate(args: argparse.Namespace) -> int:
    from wisardq.files.atomic import write_text
    from wisardq.sim.worldgen import KINDS, generated_world, world_yaml

    if len(args.paths) > 1:
        raise UsageError(f"unexpected argument {args.paths[1]!r}: generate writes one world (did you mean --out?)")
    if args.seed is None:
        raise UsageError("generate needs --seed S, an integer in [0, 2**64)")
    kind = "mixed" if args.kind is None else args.kind
    if kind not in KINDS:
        raise UsageError(f"--kind {kind!r}: unknown kind; expected one of: {', '.join(KINDS)}")
    if args.out is None:
        if args.overwrite:
            raise UsageError("--overwrite needs --out (without --out the world goes to stdout)")
        if args.json:
            echo(json.dumps({**_row(generated_world(args.seed, kind)), "kind": kind, "seed": args.seed}, indent=1))
        else:
            echo(world_yaml(args.seed, kind).removesuffix("\n"))  # echo ends the line
        return 0
    out = Path(args.out)
    _check_out(out, args.overwrite)
    text = world_yaml(args.seed, kind)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        with target_lock.exclusive(out):
            _check_out(out, args.overwrite)  # what another process wrote meanwhile
            manifest.record(out.parent, [out.name])
            write_text(out, text)
    except OSError as e:
        raise cannot_write(e, f"--out {out}: the world file") from None
    row = {**_row(load_world(out)), "kind": kind, "seed": args.seed}  # read back: the file is a valid world
    echo(json.dumps(row, indent=1) if args.json else f"wrote {out}: {_line(row)}")
    return 0
