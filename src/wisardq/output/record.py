"""A run you can watch and share: ``--record FILE`` writes an animation (GIF, MP4) or an MCAP log of it.

A :class:`Recorder` takes a frame every ``stride`` cycles (:class:`Moment`: the pose, the raw sensor
readings, the 6x5 pattern they encode to, the state, the action, the Q-values of the state, the hits)
and the path in between, and streams each frame to its file as it comes, so memory does not grow with
the run: only the drawn trail (:data:`TRAIL` poses) and the last :data:`HIT_MARKS` hit marks are held.

- ``.gif`` - frames drawn off screen: the world by :func:`wisardq.sim.render.render_rgb` (the live view's
  drawing) above a panel of text and the pattern (:func:`~wisardq.sim.render.panel_rgb`), so that
  neither hides the robot; encoded by Pillow's GIF encoder frame by frame on a fixed palette
  (``GifImagePlugin.getheader``/``getdata``: Pillow's own ``save_all`` holds every frame in memory).
- ``.mp4`` - the same frames, H.264 through the ffmpeg that ``imageio-ffmpeg`` ships.
- ``.mcap`` - for Foxglove (not ROS 2 message types: RViz does not read it as is): one message per frame on each of
  :data:`TOPICS`, in Foxglove's protobuf schemas (``foxglove-schemas-protobuf``) where one fits and
  a JSON schema for the learner's side. A frame at cycle c is logged at ``c * CYCLE_NS``.

Frames are at cycles ``stride, 2 * stride, ...``: ``cycles // stride`` of them. The default stride
(:func:`auto_stride`) keeps a recording under :data:`MAX_AUTO_FRAMES` frames. A file appears whole
or not at all (written beside its name, then renamed); a run stopped early keeps the frames so far.
"""

from __future__ import annotations

import json
import math
from collections import deque
from collections.abc import Iterator
from contextlib import ExitStack, suppress
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import IO, TYPE_CHECKING, Any, Protocol

import numpy as np

from wisardq import __version__
from wisardq.encoding import COLS, ROWS, encode_ev3, encode_sonar13
from wisardq.errors import UsageError
from wisardq.files import atomic, manifest, target_lock
from wisardq.robot import ACTIONS
from wisardq.sim.robot import SimRobot
from wisardq.sim.world import World
from wisardq.wnn.autowisard_kernels import EVENT_NAMES

if TYPE_CHECKING:  # the live run imports pygame (its frames): a run without a drawn recording never needs it
    from wisardq.loop.live import LiveRun

EVENT_CODES = {name: i for i, name in enumerate(EVENT_NAMES)}

FORMATS = {
    ".gif": "an animated GIF (Pillow)",
    ".mp4": "an H.264 video (imageio-ffmpeg)",
    ".mcap": "an MCAP log in Foxglove's schemas (for Foxglove)",
}
MAX_AUTO_FRAMES = 1_000  # the default stride keeps a recording at most this long
TRAIL = 2_000  # poses of the drawn trail (as wisardq view)
PATH_POSES = 250  # poses of the path message of an MCAP frame
HIT_MARKS = 2_000  # the last hits drawn
CYCLE_NS = 100_000_000  # an MCAP frame at cycle c is logged at c * 100 ms
SIZE_RANGE = (120, 4096)  # --record-size, pixels
FPS_RANGE = (1, 100)
TOPICS = {
    "/wisardq/scan": "foxglove.LaserScan: the range readings, from the robot's centre (reading + radius)",
    "/wisardq/pose": "foxglove.PoseInFrame: the robot's pose in the world frame (heading as a yaw quaternion)",
    "/wisardq/path": f"foxglove.PosesInFrame: the last {PATH_POSES} poses",
    "/wisardq/pattern": "foxglove.RawImage: the 6x5 pattern the reading encodes to (mono8, 255 = bit set)",
    "/wisardq/cycle": "JSON: cycle, state, states, action, Q-values, reward, hit, hits, event, readings, pattern",
}
WORLD_TOPIC = "/wisardq/world"  # foxglove.SceneUpdate, once at time 0: the walls and obstacles
FRAME_ID = "world"


def auto_stride(cycles: int) -> int:
    """The default ``--record-stride``: every cycle, or every k-th so that at most MAX_AUTO_FRAMES are drawn."""
    return max(1, -(-cycles // MAX_AUTO_FRAMES))


@dataclass(frozen=True)
class RecordSpec:
    """What ``--record FILE [--record-stride K] [--record-size PX] [--record-fps F]`` asks for."""

    path: Path
    stride: int | None = None  # None: auto_stride(cycles)
    size: int = 600  # the longer side of the world in a drawn frame, pixels (GIF, MP4); the panel goes under it
    fps: int = 20  # frames per second of an animation

    @property
    def kind(self) -> str:
        return self.path.suffix.lower()

    def check(self, overwrite: bool = False, cycles: int | None = None) -> None:
        """Refuse, before any work, a file this cannot write (UsageError naming it and what was expected);
        with ``cycles``, also a stride that leaves a run of that length with no frame."""
        if self.kind not in FORMATS:
            kinds = ", ".join(f"{k} ({v})" for k, v in FORMATS.items())
            raise UsageError(f"--record {self.path}: expected a file name ending in {kinds}")
        if self.stride is not None and self.stride < 1:
            raise UsageError(f"--record-stride: expected a positive integer, got {self.stride}")
        if not SIZE_RANGE[0] <= self.size <= SIZE_RANGE[1]:
            raise UsageError(f"--record-size: expected pixels in [{SIZE_RANGE[0]}, {SIZE_RANGE[1]}], got {self.size}")
        if not FPS_RANGE[0] <= self.fps <= FPS_RANGE[1]:
            raise UsageError(f"--record-fps: expected frames per second in [{FPS_RANGE[0]}, {FPS_RANGE[1]}], "
                             f"got {self.fps}")  # fmt: skip
        parent = self.path.parent if str(self.path.parent) else Path(".")
        if not parent.is_dir():
            raise UsageError(f"--record {self.path}: no such folder {parent}")
        target_lock.refuse_link(self.path, f"--record {self.path}")  # never write through a link (issue 23)
        if self.path.is_dir():
            raise UsageError(f"--record {self.path}: is a folder, expected a file name")
        if self.path.exists() and not overwrite:
            raise UsageError(f"--record {self.path}: the file exists (remove it, choose another name, or --overwrite)")
        # --overwrite replaces only a recording wisardq wrote there (listed in the folder's manifest)
        manifest.check_claim(parent, [self.path.name], overwrite=overwrite, what=f"--record {self.path}")
        if cycles is not None:
            check_frames(self.stride or auto_stride(cycles), cycles)


def check_frames(stride: int, cycles: int) -> None:
    """Refuse a stride longer than the run: there would be no frame."""
    if cycles // stride == 0:
        raise UsageError(f"--record-stride {stride}: more than the run's {cycles:,} cycles, so there would be no frame")


@dataclass(frozen=True)
class Moment:
    """One recorded frame: the loop after cycle ``cycle``."""

    cycle: int
    pose: np.ndarray  # (3,) x, y, heading_deg
    readings: np.ndarray  # the raw readings at the pose (13 ranges in m, or ev3 [cm, touch_left, touch_right])
    bits: np.ndarray  # (30,) the pattern they encode to
    state: int  # the state the reading was classified into
    states: int  # states invented so far
    action: int  # the action of this cycle
    reward: float
    hit: bool
    hits: int  # hits so far
    event: int  # what the state maker did with the reading (EVENT_NAMES), -1 none
    q: np.ndarray | None  # the Q-values of ``state`` (None where not known: a replayed trace)


def pattern_of(kind: str, threshold: float, readings: np.ndarray) -> np.ndarray:
    """The 30 bits a reading encodes to (Table 1 for sonar13, Table 4 for ev3): what the learner saw."""
    if kind == "sonar13":
        return encode_sonar13(readings, threshold)
    return encode_ev3(float(readings[0]), bool(readings[1] > 0.5), bool(readings[2] > 0.5), threshold)


class Sink(Protocol):
    def add(self, m: Moment, recorder: Recorder) -> None: ...

    def close(self) -> None: ...


class Recorder:
    """Frames of one robot's run into ``spec.path``; a context manager that finishes the file (or, on an
    error, removes it).

    :param robot: the robot's body (its rays and readings are drawn at each frame's pose).
    :param threshold: the encoder's threshold (the pattern of a reading).
    :param title: a line naming the run, drawn and stored in the file.
    """

    def __init__(self, spec: RecordSpec, world: World, robot: SimRobot, threshold: float, cycles: int,
                 title: str) -> None:  # fmt: skip
        self.spec, self.world, self.robot, self.threshold = spec, world, robot, threshold
        self.cycles, self.title = cycles, title
        self.stride = spec.stride or auto_stride(cycles)
        check_frames(self.stride, cycles)
        self._layout: FrameLayout | None = None
        self.trail: deque[np.ndarray] = deque(maxlen=TRAIL)
        self.hit_marks: deque[np.ndarray] = deque(maxlen=HIT_MARKS)
        self.frames = 0
        self.hits = 0  # hits so far (what on_chunk has seen)
        self._stack = ExitStack()
        manifest.record(spec.path.parent, [spec.path.name])  # recorded before it is written, as every output
        self._tmp = self._stack.enter_context(atomic.atomic_output(spec.path))
        self.sink: Sink
        if spec.kind == ".gif":
            self.sink = GifSink(self._tmp, spec.fps)
        elif spec.kind == ".mp4":
            self.sink = Mp4Sink(self._tmp, spec.fps, FrameLayout.of(world, spec.size, 16).size)
        elif spec.kind == ".mcap":
            self.sink = McapSink(self._tmp, self)
        else:
            self._stack.close()
            raise UsageError(f"--record {spec.path}: unknown kind of file")

    # -- what the run feeds ----------------------------------------------------------------------
    def add_path(self, poses: np.ndarray, hit_xy: np.ndarray | None = None) -> None:
        """The poses since the last call (rows x, y, heading) and the positions of the hits among them."""
        for p in np.asarray(poses, dtype=np.float64).reshape(-1, 3)[-TRAIL:]:
            self.trail.append(p.copy())
        if hit_xy is not None:
            for h in np.asarray(hit_xy, dtype=np.float64).reshape(-1, 2)[-HIT_MARKS:]:
                self.hit_marks.append(h.copy())

    def due(self, cycle: int) -> bool:
        """Whether cycle ``cycle`` (1-based) gets a frame."""
        return cycle > 0 and cycle % self.stride == 0

    def until_next(self, done: int) -> int:
        """Cycles from ``done`` to the next frame (a run cuts its chunks there)."""
        return self.stride - done % self.stride

    def moment(self, cycle: int, pose: np.ndarray, *, state: int, states: int, action: int, reward: float,
               hit: bool, hits: int, event: int, q: np.ndarray | None,
               readings: np.ndarray | None = None) -> Moment:  # fmt: skip
        """A :class:`Moment` at ``pose``; the readings (unless given) and the pattern are the robot's there."""
        pose = np.array(pose, dtype=np.float64).reshape(3)
        r = self.robot.sense_at(pose[None, :])[0] if readings is None else np.array(readings, dtype=np.float64)
        bits = pattern_of(self.robot.kind, self.threshold, r)
        return Moment(cycle, pose, r, bits, int(state), int(states), int(action), float(reward), bool(hit), int(hits),
                      int(event), None if q is None else np.array(q, dtype=np.float64))  # fmt: skip

    def frame(self, m: Moment) -> None:
        self.sink.add(m, self)
        self.frames += 1

    def on_chunk(self, out: Any, done: int, n: int, q_table: np.ndarray) -> None:
        """Take robot 0's rows of a chunk of a session (a :class:`~wisardq.loop.rollout.BatchTrace` of ``n``
        cycles after ``done``); a frame when the chunk ends on one (the run cuts chunks there:
        :meth:`until_next`). ``q_table`` is the learner's table after the chunk."""
        start = 0 if done == 0 else 1
        poses = out.poses[0, start : n + 1]
        hits = out.hits[0, :n]
        self.add_path(poses, out.poses[0, 1 : n + 1][hits][:, :2])
        self.hits += int(hits.sum())
        end = done + n
        if n and self.due(end):
            s = int(out.states[0, n])
            self.frame(self.moment(end, out.poses[0, n], state=s, states=int(out.n_classes[0, n]),
                                   action=int(out.actions[0, n - 1]), reward=float(out.rewards[0, n - 1]),
                                   hit=bool(hits[n - 1]), hits=self.hits,
                                   event=int(out.events[0, n]), q=q_table[s]))  # fmt: skip

    # -- drawing ---------------------------------------------------------------------------------
    @property
    def layout(self) -> FrameLayout:
        """Where a drawn frame's parts go (an MP4's sides multiples of 16)."""
        if self._layout is None:
            self._layout = FrameLayout.of(self.world, self.spec.size, 16 if self.spec.kind == ".mp4" else 1)
        return self._layout

    def panel_lines(self, m: Moment) -> list[str]:
        """The text under the world: the run, the cycle, the state, the action, the hits, the Q-values."""
        action = ACTIONS[m.action] if 0 <= m.action < len(ACTIONS) else "-"
        q = "-" if m.q is None else "  ".join(f"{a} {v:+.2f}" for a, v in zip(ACTIONS, m.q, strict=True))
        return [self.title,
                f"cycle {m.cycle:,} / {self.cycles:,}   state {m.state} of {m.states}   {action}   hits {m.hits:,}",
                f"Q: {q}"]  # fmt: skip

    def rgb(self, m: Moment) -> np.ndarray:
        """The frame: the world as the live view draws it (trail, rays, robot, hits) above a panel with the
        text and the pattern, so that neither hides the robot. Its size is :attr:`layout`'s."""
        from wisardq.sim.render import panel_rgb, render_rgb  # pygame: only for a drawn recording

        trail = np.array(self.trail)[:, :2] if self.trail else None
        hits = np.array(self.hit_marks).reshape(-1, 2)
        lay = self.layout
        world = render_rgb(self.world, (float(m.pose[0]), float(m.pose[1]), float(m.pose[2])),
                           radius=self.robot.radius_m, rays=self.robot.ray_segments(m.pose), trail=trail, hits=hits,
                           size_px=lay.world_px)  # fmt: skip
        panel = panel_rgb(lay.size[0], self.panel_lines(m), m.bits, lay.font_px, height=lay.panel_height)
        return np.ascontiguousarray(np.concatenate([world, panel], axis=0))

    # -- the file --------------------------------------------------------------------------------
    def close(self) -> None:
        """Finish the file and put it in place."""
        try:
            self.sink.close()
        except BaseException as e:
            self._drop(e)
            raise
        self._stack.close()

    def abort(self) -> None:
        """Drop the file (an error came): nothing is left at ``spec.path`` or beside it."""
        with suppress(Exception):  # the error that brought us here is the one to report
            self.sink.close()
        self._drop(RuntimeError("recording aborted"))

    def _drop(self, e: BaseException) -> None:
        """Leave the temporary file's context with an error: it is removed, the target untouched."""
        self._stack.__exit__(type(e), e, e.__traceback__)

    def __enter__(self) -> Recorder:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:  # fmt: skip
        if exc_type is None:
            self.close()
        else:
            self.abort()


def record_live(live: LiveRun, spec: RecordSpec, title: str) -> int:
    """Drive a step-by-step run (``wisardq view``) to its end, recording it into ``spec.path``; the frames written."""
    robot = paper_body(live.robot, "--record")
    recorder = Recorder(spec, live.world, robot, live.agent.config.encoder.threshold, live.cycles, title)
    with recorder:
        recorder.add_path(live.robot.pose_array[None, :])
        while live.step() is not None:
            pose = live.robot.pose_array
            recorder.add_path(pose[None, :], pose[None, :2] if live.last_hit else None)
            if recorder.due(live.done):
                s = live.agent.state
                recorder.frame(recorder.moment(live.done, pose, state=s, states=live.agent.n_states,
                                               action=int(live.last_action if live.last_action is not None else -1),
                                               reward=live.last_reward, hit=live.last_hit, hits=live.hits,
                                               event=EVENT_CODES.get(live.last_event, -1), q=live.agent.q.table[s],
                                               readings=live.readings))  # fmt: skip
    return recorder.frames


PANEL_LINES = 3  # the lines of text under the world (Recorder.panel_lines)


@dataclass(frozen=True)
class FrameLayout:
    """Where a drawn frame's parts go: the world (``world_px``, the size given to ``render_rgb``) on top,
    the panel (``panel_height`` rows, text in ``font_px``) under it; ``size`` is the whole frame's (w, h)."""

    world_px: int | tuple[int, int]
    world_size: tuple[int, int]
    panel_height: int
    font_px: int

    @property
    def size(self) -> tuple[int, int]:
        return self.world_size[0], self.world_size[1] + self.panel_height

    @classmethod
    def of(cls, world: World, size: int, multiple: int = 1) -> FrameLayout:
        """The layout of a frame whose world's longer side is ``size`` (about, for ``multiple`` > 1: then both
        sides of the whole frame are multiples of it, as H.264 wants)."""
        from wisardq.sim.render import frame_px, panel_height  # pygame: only for a drawn recording

        font_px = max(12, size // 32)
        world_px: int | tuple[int, int]
        if multiple > 1:
            world_px = frame_size(world, size, multiple)
            world_size = world_px
        else:
            world_px, world_size = size, frame_px(world, size)
        panel = panel_height(PANEL_LINES, font_px)
        panel += -(world_size[1] + panel) % multiple
        return cls(world_px, world_size, panel, font_px)


def frame_size(world: World, size: int, multiple: int) -> tuple[int, int]:
    """(width, height) of a frame whose longer side is about ``size``, each a multiple of ``multiple``
    (H.264 in yuv420p wants even sides, ffmpeg's encoders blocks of 16)."""
    w, h = world.size
    scale = size / max(w, h)
    return tuple(max(multiple, round(v * scale / multiple) * multiple) for v in (w, h))  # type: ignore[return-value]


# -- GIF --------------------------------------------------------------------------------------------
def gif_palette() -> Any:
    """A fixed 256-colour palette: the renderer's colours exactly, a grey ramp, and a 6x6x6 colour cube."""
    from PIL import Image

    from wisardq.sim import render as R

    own = [R.BACKGROUND, R.FLOOR, R.WALL, R.SOLID, R.ROBOT, R.HEADING, R.RAY, R.TRAIL, R.HIT, R.TEXT, R.BIT_ON,
           R.BIT_OFF]
    greys = [(g, g, g) for g in range(0, 256, 9)]
    steps = range(0, 256, 51)
    cube = [(r, g, b) for r in steps for g in steps for b in steps]
    colours: list[tuple[int, int, int]] = []
    for c in own + greys + cube:
        if c not in colours and len(colours) < 256:
            colours.append(c)
    colours += [(0, 0, 0)] * (256 - len(colours))
    palette = Image.new("P", (1, 1))
    palette.putpalette([v for c in colours for v in c])
    return palette


class GifSink:
    """An animated GIF written frame by frame: Pillow encodes each frame, nothing is held."""

    def __init__(self, path: Path, fps: int) -> None:
        self.fh: IO[bytes] = open(path, "wb")  # noqa: SIM115 - closed by close()
        self.duration = max(20, round(1000 / fps / 10) * 10)  # GIF delays are in 1/100 s; 20 ms is the least honoured
        self.palette = gif_palette()
        self.started = False
        self.closed = False

    def add(self, m: Moment, recorder: Recorder) -> None:
        from PIL import GifImagePlugin, Image

        rgb = recorder.rgb(m)
        im = Image.fromarray(rgb, "RGB").quantize(palette=self.palette, dither=Image.Dither.NONE)
        if not self.started:
            header, _ = GifImagePlugin.getheader(im, info={"loop": 0, "duration": self.duration})
            for part in header:
                self.fh.write(part)
            self.started = True
        for part in GifImagePlugin.getdata(im, duration=self.duration):
            self.fh.write(part)

    def close(self) -> None:
        if self.closed:
            return
        self.closed = True
        try:
            if not self.started:
                raise UsageError("--record: no frame was recorded (the run stopped before its first frame)")
            self.fh.write(b";")  # the GIF trailer
        finally:
            self.fh.close()


# -- MP4 --------------------------------------------------------------------------------------------
class Mp4Sink:
    """An H.264 MP4: frames piped to ffmpeg as they come (imageio-ffmpeg's ``write_frames``)."""

    def __init__(self, path: Path, fps: int, size: tuple[int, int]) -> None:
        import imageio_ffmpeg

        self.size = size
        self.writer = imageio_ffmpeg.write_frames(str(path), size, fps=fps, codec="libx264", pix_fmt_out="yuv420p",
                                                  macro_block_size=16, ffmpeg_log_level="error",
                                                  output_params=["-f", "mp4"])  # fmt: skip
        self.writer.send(None)  # starts ffmpeg
        self.frames = 0
        self.closed = False

    def add(self, m: Moment, recorder: Recorder) -> None:
        rgb = recorder.rgb(m)
        self.writer.send(np.ascontiguousarray(rgb))
        self.frames += 1

    def close(self) -> None:
        if self.closed:
            return
        self.closed = True
        self.writer.close()
        if not self.frames:
            raise UsageError("--record: no frame was recorded (the run stopped before its first frame)")


# -- MCAP -------------------------------------------------------------------------------------------
CYCLE_SCHEMA = {
    "title": "wisardq.Cycle",
    "description": "One recorded cycle of wisardq's self-learning loop (AutoWiSARD states, Q-learning actions)",
    "type": "object",
    "properties": {
        "cycle": {"type": "integer", "description": "cycles run (1-based)"},
        "state": {"type": "integer", "description": "the state the reading was classified into"},
        "states": {"type": "integer", "description": "states invented so far"},
        "action": {"type": "integer", "description": "0 forward, 1 spin left, 2 spin right"},
        "action_name": {"type": "string"},
        "q": {"type": ["array", "null"], "items": {"type": "number"}, "description": "Q-values of the state"},
        "reward": {"type": "number"},
        "hit": {"type": "boolean", "description": "the move was blocked"},
        "hits": {"type": "integer", "description": "hits so far"},
        "event": {"type": "string", "description": "created, trained or recognized"},
        "readings": {"type": "array", "items": {"type": "number"},
                     "description": "raw readings: 13 sonar ranges in m from the body, or ev3 [cm, touch L, touch R]"},
        "pattern": {"type": "array", "items": {"type": "integer"}, "description": "the 30 bits, row by row (6x5)"},
    },
}  # fmt: skip


def _timestamp(cycle: int) -> Any:
    from google.protobuf.timestamp_pb2 import Timestamp

    ns = cycle * CYCLE_NS
    return Timestamp(seconds=ns // 1_000_000_000, nanos=ns % 1_000_000_000)


def _pose(x: float, y: float, heading_deg: float) -> Any:
    from foxglove_schemas_protobuf.Pose_pb2 import Pose
    from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
    from foxglove_schemas_protobuf.Vector3_pb2 import Vector3

    yaw = math.radians(heading_deg)
    return Pose(position=Vector3(x=x, y=y, z=0.0), orientation=Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2),
                                                                           w=math.cos(yaw / 2)))  # fmt: skip


def world_outlines(world: World) -> Iterator[list[tuple[float, float]]]:
    """The world as closed or open polylines: each wall segment, each solid's outline, each circle as a 32-gon."""
    for x0, y0, x1, y1 in world.segments:
        yield [(float(x0), float(y0)), (float(x1), float(y1))]
    for poly in world.solids():
        pts = [(float(x), float(y)) for x, y in poly]
        yield [*pts, pts[0]]
    for cx, cy, r in world.circles:
        yield [(float(cx + r * math.cos(a)), float(cy + r * math.sin(a))) for a in np.linspace(0, 2 * math.pi, 33)]


class McapSink:
    """An MCAP file: Foxglove's protobuf schemas for the robot, a JSON schema for the learner."""

    def __init__(self, path: Path, recorder: Recorder) -> None:
        from foxglove_schemas_protobuf.LaserScan_pb2 import LaserScan
        from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame
        from foxglove_schemas_protobuf.PosesInFrame_pb2 import PosesInFrame
        from foxglove_schemas_protobuf.RawImage_pb2 import RawImage
        from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
        from mcap.writer import CompressionType, Writer
        from mcap_protobuf.schema import register_schema

        self.fh: IO[bytes] = open(path, "wb")  # noqa: SIM115 - closed by close()
        self.writer = Writer(self.fh, compression=CompressionType.ZSTD)
        self.writer.start(profile="", library=f"wisardq {__version__}")
        self.channels: dict[str, int] = {}
        for topic, cls in ((WORLD_TOPIC, SceneUpdate), ("/wisardq/scan", LaserScan), ("/wisardq/pose", PoseInFrame),
                           ("/wisardq/path", PosesInFrame), ("/wisardq/pattern", RawImage)):  # fmt: skip
            schema = register_schema(self.writer, cls)
            self.channels[topic] = self.writer.register_channel(topic=topic, message_encoding="protobuf",
                                                                schema_id=schema)  # fmt: skip
        cycle_schema = self.writer.register_schema(name="wisardq.Cycle", encoding="jsonschema",
                                                   data=json.dumps(CYCLE_SCHEMA).encode())  # fmt: skip
        self.channels["/wisardq/cycle"] = self.writer.register_channel(topic="/wisardq/cycle", message_encoding="json",
                                                                       schema_id=cycle_schema)  # fmt: skip
        r = recorder
        self.writer.add_metadata("wisardq", {"title": r.title, "world": r.world.name, "robot": r.robot.kind,
                                             "radius_m": repr(r.robot.radius_m), "stride": str(r.stride),
                                             "cycles": str(r.cycles), "cycle_ns": str(CYCLE_NS),
                                             "version": __version__})  # fmt: skip
        self._write(WORLD_TOPIC, 0, self._scene(r.world).SerializeToString())
        self.closed = False
        self.sequence = 0

    def _scene(self, world: World) -> Any:
        from foxglove_schemas_protobuf.Color_pb2 import Color
        from foxglove_schemas_protobuf.LinePrimitive_pb2 import LinePrimitive
        from foxglove_schemas_protobuf.Point3_pb2 import Point3
        from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
        from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate

        lines = [LinePrimitive(type=LinePrimitive.LINE_STRIP, pose=_pose(0.0, 0.0, 0.0), thickness=0.02,
                               color=Color(r=0.1, g=0.1, b=0.1, a=1.0),
                               points=[Point3(x=x, y=y, z=0.0) for x, y in outline])
                 for outline in world_outlines(world)]  # fmt: skip
        return SceneUpdate(entities=[SceneEntity(timestamp=_timestamp(0), frame_id=FRAME_ID, id=f"world/{world.name}",
                                                 frame_locked=True, lines=lines)])  # fmt: skip

    def _write(self, topic: str, cycle: int, data: bytes) -> None:
        t = cycle * CYCLE_NS
        self.writer.add_message(channel_id=self.channels[topic], log_time=t, publish_time=t, data=data,
                                sequence=cycle)  # fmt: skip

    def add(self, m: Moment, recorder: Recorder) -> None:
        from foxglove_schemas_protobuf.LaserScan_pb2 import LaserScan
        from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame
        from foxglove_schemas_protobuf.PosesInFrame_pb2 import PosesInFrame
        from foxglove_schemas_protobuf.RawImage_pb2 import RawImage

        robot, c = recorder.robot, m.cycle
        x, y, heading = (float(v) for v in m.pose)
        stamp, pose = _timestamp(c), _pose(x, y, heading)
        if robot.kind == "sonar13":
            offsets = robot.ray_offsets_deg()
            ranges = [float(v) + robot.radius_m for v in m.readings]
            first, last = math.radians(float(offsets[0])), math.radians(float(offsets[-1]))
        else:  # the ultrasonic's one distance, straight ahead
            ranges, first, last = [float(m.readings[0]) / 100.0 + robot.radius_m], 0.0, 0.0
        scan = LaserScan(timestamp=stamp, frame_id=FRAME_ID, pose=pose, start_angle=first, end_angle=last,
                         ranges=ranges)  # fmt: skip
        self._write("/wisardq/scan", c, scan.SerializeToString())
        self._write("/wisardq/pose", c, PoseInFrame(timestamp=stamp, frame_id=FRAME_ID, pose=pose).SerializeToString())
        path = [_pose(float(p[0]), float(p[1]), float(p[2])) for p in list(recorder.trail)[-PATH_POSES:]]
        poses = PosesInFrame(timestamp=stamp, frame_id=FRAME_ID, poses=path)
        self._write("/wisardq/path", c, poses.SerializeToString())
        image = RawImage(timestamp=stamp, frame_id=FRAME_ID, width=COLS, height=ROWS, encoding="mono8", step=COLS,
                         data=bytes(255 if b else 0 for b in m.bits.tolist()))  # fmt: skip
        self._write("/wisardq/pattern", c, image.SerializeToString())
        cycle = {
            "cycle": c, "state": m.state, "states": m.states, "action": m.action,
            "action_name": ACTIONS[m.action] if 0 <= m.action < len(ACTIONS) else "-",
            "q": None if m.q is None else [float(v) for v in m.q], "reward": m.reward, "hit": m.hit, "hits": m.hits,
            "event": EVENT_NAMES[m.event] if 0 <= m.event < len(EVENT_NAMES) else "-",
            "readings": [float(v) for v in m.readings], "pattern": [int(b) for b in m.bits.tolist()],
        }  # fmt: skip
        self._write("/wisardq/cycle", c, json.dumps(cycle).encode())

    def close(self) -> None:
        if self.closed:
            return
        self.closed = True
        try:
            self.writer.finish()
        finally:
            self.fh.close()


def paper_body(robot: object, option: str) -> SimRobot:
    """``robot`` as a paper body (sonar13 or ev3): a frame and a trace rebuild its readings from the poses, which a
    noisy robot file on the general sensor model (issue 27) does not allow yet; exit 2 naming ``option``."""
    if not isinstance(robot, SimRobot):
        raise UsageError(f"{option}: a robot file on the general sensor model is not recorded yet; run it without")
    return robot
