"""``wisardq export --brick ev3dev|lejos DIR``: what to copy to an EV3 brick.

Writes the brick controller and a knowledge file into DIR: the knowledge given with
``--knowledge`` (learned in the simulator, ev3 robot), or a fresh one from the ``paper-ev3``
preset and ``--seed``. ev3dev gets ``wisardq_brick.py`` (Python 3.5); leJOS gets the jar built by
Maven from ``brick/lejos``. DIR also gets ``README.txt`` with the commands to copy and run. What the
brick learns comes back as a knowledge file that ``wisardq run --knowledge`` loads.

Knowledge learned on an EV3 robot file of Table 4 (``wisardq run --robot FILE``: the brick's own sensors)
goes with its robot file's name and digest; one on the general sensor model (robot ``file``) is refused.
The bricks run the paper's pairing (AutoWiSARD, Q-learning, the reward table): a knowledge file of
another pairing (``--set state_maker=...``, ``--set learner=...``, ``--reward intrinsic``) or of
ClusWiSARD's relative score is refused, exit 2, with the brick's own message, before anything is written.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
from importlib import resources
from pathlib import Path
from typing import Any

from wisardq import knowledge
from wisardq.agent import SelfLearningAgent
from wisardq.cli import echo
from wisardq.cli.argtypes import seed
from wisardq.config.presets import preset
from wisardq.errors import KnowledgeError, UsageError
from wisardq.files import atomic, manifest, target_lock
from wisardq.files.disk import cannot_write

REPO = Path(__file__).resolve().parents[4]  # the source checkout, for the leJOS Maven project

EV3DEV_README = """wisardq for ev3dev (docs/ev3dev.md)

  scp wisardq_brick.py knowledge.json robot@ev3dev.local:~
  ssh robot@ev3dev.local
  python3 wisardq_brick.py --knowledge-in knowledge.json --cycles 250 --knowledge-out learned.json

then bring learned.json back and continue in the simulator:

  scp robot@ev3dev.local:~/learned.json .
  wisardq run --robot ev3 --world ev3-arena --knowledge learned.json
"""

LEJOS_README = """wisardq for leJOS EV3 (docs/lejos.md)

  scp wisardq-brick.jar knowledge.json root@10.0.1.1:/home/lejos/programs/
  ssh root@10.0.1.1
  cd /home/lejos/programs
  jrun -jar wisardq-brick.jar --knowledge-in knowledge.json --cycles 250 --knowledge-out learned.json

then bring learned.json back: scp root@10.0.1.1:/home/lejos/programs/learned.json .
"""


def add_parser(sub: Any) -> None:
    p = sub.add_parser("export", help="write a brick controller and a knowledge file to copy to an EV3",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    p.add_argument("--brick", choices=("ev3dev", "lejos"), required=True, help="the brick's platform")
    p.add_argument("dir", metavar="DIR", help="folder to write (created; existing files are not replaced)")
    p.add_argument("--knowledge", metavar="FILE", help="knowledge learned before (ev3 robot)")
    p.add_argument("--seed", type=seed, default=0, help="seed of a fresh knowledge file (default 0)")
    p.add_argument("--overwrite", action="store_true", help="replace files already in DIR")
    p.set_defaults(func=run)


def ev3dev_controller() -> bytes:
    return resources.files("wisardq").joinpath("bricks/wisardq_brick.py").read_bytes()


def lejos_jar() -> Path:
    pom = REPO / "brick" / "lejos" / "pom.xml"
    if not pom.exists():
        raise UsageError("--brick lejos needs the wisardq source checkout (brick/lejos/pom.xml) to build the jar")
    mvn = shutil.which("mvn")
    if mvn is None:
        raise UsageError("--brick lejos needs Maven (mvn) on the PATH to build brick/lejos")
    done = subprocess.run([mvn, "-q", "-f", str(pom), "-DskipTests", "package"], capture_output=True, text=True)
    jar = pom.parent / "target" / "wisardq-brick.jar"
    if done.returncode != 0 or not jar.exists():
        raise RuntimeError(f"mvn package failed:\n{done.stdout}\n{done.stderr}")
    return jar


def check_dir(out: Path) -> None:
    """DIR is a folder (or can be made as one), and not a link: wisardq writes through no link."""
    target_lock.refuse_link(out, str(out))
    if out.exists() and not out.is_dir():
        raise UsageError(f"{out}: exists and is not a folder")
    for parent in out.absolute().parents:
        if parent.exists():
            if not parent.is_dir():
                raise UsageError(f"{out}: {parent} is not a folder, so nothing can be written under it")
            break


def run(args: argparse.Namespace) -> int:
    out = Path(args.dir)
    names = ["knowledge.json", "README.txt", "wisardq_brick.py" if args.brick == "ev3dev" else "wisardq-brick.jar"]
    check_dir(out)
    try:
        out.absolute().parent.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise cannot_write(e, str(out)) from None
    with target_lock.exclusive(out):
        return export(args, out, names)


def export(args: argparse.Namespace, out: Path, names: list[str]) -> int:
    """Write the files ``names`` into ``out`` (its lock held); only files export wrote before are replaced."""
    check_dir(out)
    # DIR may hold the user's own files: --overwrite replaces only those its manifest lists
    manifest.check_claim(out, names, overwrite=args.overwrite, what=str(out))
    robot_file: knowledge.RobotIdentity = None
    if args.knowledge:  # the file's preset, settings and robot file travel with it to the brick
        # an EV3 robot file of Table 4 (the brick's own sensors) goes; its name and digest are kept
        agent, origin_preset, origin_settings, robot_file = knowledge.load_with_identity(args.knowledge)
        if agent.config.robot != "ev3":
            raise KnowledgeError(f"{args.knowledge}: robot: expected 'ev3' (the brick's robot), got "
                                 f"{agent.config.robot!r}")  # fmt: skip
        refusal = knowledge.brick_refusal(args.knowledge)  # e.g. a pairing beyond the paper's: the brick's words
        if refusal is not None:
            raise KnowledgeError(f"--brick {args.brick}: {refusal}")
    else:
        agent = SelfLearningAgent(preset("paper-ev3").with_seed(args.seed))
        origin_preset, origin_settings = "paper-ev3", {}
    controller = ev3dev_controller() if args.brick == "ev3dev" else lejos_jar().read_bytes()
    out.mkdir(exist_ok=True)
    manifest.record(out, names)  # listed before they are written
    knowledge.save(out / "knowledge.json", agent, preset=origin_preset, settings=origin_settings,
                   robot_file=robot_file)
    atomic.write_text(out / "README.txt", EV3DEV_README if args.brick == "ev3dev" else LEJOS_README)
    with atomic.atomic_output(out / names[2]) as tmp:
        tmp.write_bytes(controller)
        os.chmod(tmp, 0o755)
    echo(f"wrote {', '.join(str(out / n) for n in names)}")
    return 0
