"""Issue 26, item 5: a run you can watch and share. Every file is read back with the real library: Pillow for
GIF frames, imageio for MP4 frames, the mcap reader (with its protobuf decoder) for MCAP messages."""

import gc
import json
import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")  # no window system in tests

import numpy as np
import pytest

from wisardq.cli import main
from wisardq.encoding import encode_ev3, encode_sonar13
from wisardq.loop.live import LiveRun
from wisardq.loop.session import resolve_world
from wisardq.output import trace_stream
from wisardq.output.record import FrameLayout
from wisardq.sim import render
from wisardq.sim.render import world_to_pixel

CYCLES, STRIDE, SIZE = 120, 4, 240
MCAP_TOPICS = {"/wisardq/world": "foxglove.SceneUpdate", "/wisardq/scan": "foxglove.LaserScan",
               "/wisardq/pose": "foxglove.PoseInFrame", "/wisardq/path": "foxglove.PosesInFrame",
               "/wisardq/pattern": "foxglove.RawImage", "/wisardq/cycle": "wisardq.Cycle"}  # fmt: skip


def recorded_run(tmp_path, ext, *extra):
    out, rec = tmp_path / f"run-{ext}", tmp_path / f"run.{ext}"
    argv = ["run", "--cycles", str(CYCLES), "--seed", "5", "--out", str(out), "--trace", "--record", str(rec),
            "--record-stride", str(STRIDE), "--record-size", str(SIZE), "--quiet", *extra]  # fmt: skip
    assert main(argv) == 0
    return out, rec


def mcap_messages(path):
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    with open(path, "rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        topics = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
        got: dict[str, list] = {t: [] for t in topics}
        for _, channel, message in reader.iter_messages():
            got[channel.topic].append(message)
        decoded: dict[str, list] = {t: [] for t in topics}
        protobuf = [t for t in topics if t != "/wisardq/cycle"]
        for _, channel, message, proto in reader.iter_decoded_messages(topics=protobuf):
            decoded[channel.topic].append((message.log_time, proto))
    decoded["/wisardq/cycle"] = [(m.log_time, json.loads(m.data)) for m in got["/wisardq/cycle"]]
    return topics, decoded


def test_a_gif_has_a_frame_every_stride_cycles_with_the_robot_where_the_trace_says(tmp_path):
    from PIL import Image

    out, gif = recorded_run(tmp_path, "gif")
    trace = trace_stream.read(out)
    world = resolve_world("env1")
    with Image.open(gif) as im:
        assert im.format == "GIF" and im.n_frames == CYCLES // STRIDE
        layout = FrameLayout.of(world, SIZE)
        assert im.size == layout.size and max(layout.world_size) == SIZE  # the world at SIZE, the panel under it
        assert layout.panel_height > 0
        for k in (0, 7, im.n_frames - 1):
            im.seek(k)
            rgb = np.asarray(im.convert("RGB"))
            x, y, _ = trace.poses[(k + 1) * STRIDE]
            col, row = world_to_pixel(world, SIZE, x, y)
            assert tuple(rgb[row, col]) == render.ROBOT, k  # the robot's disc where the trace has it at that cycle
            panel = rgb[layout.world_size[1]:]
            assert (panel == render.BIT_ON).all(axis=2).any() and (panel == render.FLOOR).all(axis=2).any(), k


def test_an_mp4_has_the_frames_and_the_size(tmp_path):
    import imageio.v3 as iio

    _, mp4 = recorded_run(tmp_path, "mp4")
    with _quiet():
        frames = iio.imread(mp4, index=None, plugin="FFMPEG")
        meta = iio.immeta(mp4, plugin="FFMPEG")
    assert frames.shape[0] == CYCLES // STRIDE
    layout = FrameLayout.of(resolve_world("env1"), SIZE, 16)
    assert frames.shape[1:] == (layout.size[1], layout.size[0], 3)
    assert frames.shape[1] % 16 == 0 and frames.shape[2] % 16 == 0
    assert max(layout.world_size) in (SIZE - 8, SIZE, SIZE + 8) and frames.shape[1] > layout.world_size[1]
    assert tuple(meta["size"]) == layout.size
    assert meta["codec"] == "h264"
    assert frames[:, :, :, 2].mean() > 0  # not black


class _quiet:
    """imageio's ffmpeg reader leaves a pipe to the garbage collector: collect it here, warnings silenced."""

    def __enter__(self):
        import warnings

        self.w = warnings.catch_warnings()
        self.w.__enter__()
        warnings.simplefilter("ignore", ResourceWarning)

    def __exit__(self, *exc):
        gc.collect()
        self.w.__exit__(*exc)


@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
def test_an_mcap_holds_foxglove_messages_equal_to_the_trace(tmp_path):
    out, mcap = recorded_run(tmp_path, "mcap")
    trace = trace_stream.read(out)
    knowledge = json.loads((out / "knowledge.json").read_text())
    radius = json.loads((out / "metrics.json").read_text())["config"]["sim"]["radius_m"]
    topics, msgs = mcap_messages(mcap)
    assert topics == MCAP_TOPICS
    assert len(msgs["/wisardq/world"]) == 1 and msgs["/wisardq/world"][0][1].entities[0].lines
    frames = CYCLES // STRIDE
    for topic in MCAP_TOPICS:
        if topic != "/wisardq/world":
            assert len(msgs[topic]) == frames, topic
    for k, ((t, cyc), (_, scan), (_, pose), (_, image)) in enumerate(zip(
            msgs["/wisardq/cycle"], msgs["/wisardq/scan"], msgs["/wisardq/pose"], msgs["/wisardq/pattern"],
            strict=True)):  # fmt: skip
        c = (k + 1) * STRIDE
        assert cyc["cycle"] == c and t == c * 100_000_000
        assert cyc["readings"] == trace.readings[c].tolist()  # exactly: JSON keeps every bit of a float
        assert cyc["state"] == trace.states[c] and cyc["states"] == trace.n_classes[c]
        assert cyc["action"] == trace.actions[c - 1] and cyc["hit"] == bool(trace.hits[c - 1])
        assert cyc["reward"] == trace.rewards[c - 1] and cyc["hits"] == int(trace.hits[:c].sum())
        pattern = encode_sonar13(trace.readings[c], 0.08)
        assert cyc["pattern"] == pattern.tolist() and list(image.data) == [255 * b for b in pattern.tolist()]
        assert (image.width, image.height, image.encoding) == (5, 6, "mono8")
        assert np.allclose(np.array(scan.ranges) - radius, trace.readings[c], rtol=0, atol=1e-12)
        assert (pose.pose.position.x, pose.pose.position.y) == tuple(trace.poses[c, :2])
        yaw = 2 * np.arctan2(pose.pose.orientation.z, pose.pose.orientation.w)
        assert np.isclose(np.cos(yaw), np.cos(np.radians(trace.poses[c, 2])))
    last = msgs["/wisardq/cycle"][-1][1]
    assert last["cycle"] == CYCLES
    assert last["q"] == knowledge["qlearning"]["table"][last["state"]]  # the Q-values after the last cycle


def test_recording_changes_nothing_the_run_learns(tmp_path):
    assert main(["run", "--cycles", str(CYCLES), "--seed", "5", "--out", str(tmp_path / "plain"), "--quiet"]) == 0
    out, _ = recorded_run(tmp_path, "gif")
    assert (out / "knowledge.json").read_bytes() == (tmp_path / "plain" / "knowledge.json").read_bytes()
    a, b = (json.loads((f / "metrics.json").read_text()) for f in (out, tmp_path / "plain"))
    a.pop("timing"), b.pop("timing")
    assert a == b


@pytest.mark.parametrize("robot", ["sonar13", "ev3"])
def test_the_trace_holds_the_readings_the_robot_took(tmp_path, robot):
    """The step-by-step loop (wisardq view's) senses each cycle; a --trace of the same seed holds those readings."""
    out = tmp_path / "run"
    assert main(["run", "--robot", robot, "--cycles", "150", "--seed", "2", "--out", str(out), "--trace",
                 "--quiet"]) == 0  # fmt: skip
    trace = trace_stream.read(out)
    live = LiveRun(resolve_world("env1" if robot == "sonar13" else "ev3-arena"), robot, 2, cycles=150)
    seen = [live.readings]
    while live.step() is not None:
        seen.append(live.readings)
    assert trace.readings is not None and trace.readings.shape == (151, 13 if robot == "sonar13" else 3)
    assert np.array_equal(trace.readings, np.array(seen))
    bits = [encode_sonar13(r, 0.08) if robot == "sonar13" else encode_ev3(r[0], r[1] > 0.5, r[2] > 0.5)
            for r in trace.readings]  # fmt: skip
    assert len(bits) == 151


@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
def test_replay_plays_the_trace_back_into_the_same_recording(tmp_path, capsys):
    out, mcap = recorded_run(tmp_path, "mcap")
    again = tmp_path / "replay.mcap"
    assert main(["replay", str(out), "--record", str(again), "--record-stride", str(STRIDE)]) == 0
    assert f"recording: {again} ({CYCLES // STRIDE} frames)" in capsys.readouterr().out
    _, run_msgs = mcap_messages(mcap)
    _, replay_msgs = mcap_messages(again)
    # the same cycles, readings, states, actions - and the Q-values, rebuilt from the trace by the run's update
    assert [m for _, m in replay_msgs["/wisardq/cycle"]] == [m for _, m in run_msgs["/wisardq/cycle"]]
    for topic in ("/wisardq/pose", "/wisardq/scan", "/wisardq/path"):  # the poses of the run, and what they saw
        assert [(t, m.SerializeToString()) for t, m in replay_msgs[topic]] == \
               [(t, m.SerializeToString()) for t, m in run_msgs[topic]], topic  # fmt: skip
    trace = trace_stream.read(out)
    replayed = np.array([(p.pose.position.x, p.pose.position.y) for _, p in replay_msgs["/wisardq/pose"]])
    assert np.array_equal(replayed, trace.poses[STRIDE::STRIDE, :2])
    gif = tmp_path / "replay.gif"
    assert main(["replay", str(out / "trace"), "--record", str(gif), "--record-size", "150"]) == 0
    from PIL import Image

    with Image.open(gif) as im:
        assert im.n_frames == CYCLES  # the default stride: every cycle of a short run


@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
@pytest.mark.parametrize(("cycles", "stride", "frames"), [(120, "1", 120), (120, "7", 17), (120, "120", 1),
                                                         (2_500, None, 833)])  # fmt: skip
def test_the_stride_sets_the_frames(tmp_path, cycles, stride, frames):
    """A frame every K cycles (cycles // K of them, at K, 2K, ...); by default at most 1,000 frames."""
    rec = tmp_path / "r.mcap"
    argv = ["run", "--cycles", str(cycles), "--seed", "1", "--out", str(tmp_path / "run"), "--record", str(rec),
            "--quiet", *(["--record-stride", stride] if stride else [])]  # fmt: skip
    assert main(argv) == 0
    _, msgs = mcap_messages(rec)
    k = int(stride) if stride else -(-cycles // 1_000)
    assert [m["cycle"] for _, m in msgs["/wisardq/cycle"]] == list(range(k, cycles + 1, k))
    assert len(msgs["/wisardq/cycle"]) == frames


def test_a_gif_stride_and_size(tmp_path):
    from PIL import Image

    sizes = {}
    for stride, size in (("5", "160"), ("12", "320")):
        gif = tmp_path / f"r{stride}.gif"
        assert main(["run", "--cycles", "60", "--out", str(tmp_path / f"run{stride}"), "--record", str(gif),
                     "--record-stride", stride, "--record-size", size, "--quiet"]) == 0  # fmt: skip
        with Image.open(gif) as im:
            assert im.n_frames == 60 // int(stride)
            assert im.size == FrameLayout.of(resolve_world("env1"), int(size)).size
            sizes[size] = im.size
    assert sizes["320"][0] == 320 and sizes["160"][0] == 160  # env1 is wider than high: its width is the size


def test_view_records_headless(tmp_path, capsys):
    from PIL import Image

    gif = tmp_path / "view.gif"
    assert main(["view", "--cycles", "30", "--record", str(gif), "--record-stride", "3", "--record-size", "200"]) == 0
    assert "recording:" in capsys.readouterr().out
    with Image.open(gif) as im:
        assert im.n_frames == 10


@pytest.mark.parametrize(("argv", "message"), [
    (["view", "--cycles", "5"], "--screenshot FILE for the last frame or --record FILE"),
    (["view", "--screenshot", "x.txt"], ".png, .jpg, .jpeg, .bmp, .tga"),
    (["view", "--record", "x.avi"], "expected a file name ending in .gif"),
    (["run", "--record", "x.txt", "--cycles", "5"], "expected a file name ending in .gif"),
    (["run", "--record-stride", "3", "--cycles", "5"], "--record-stride without --record"),
    (["run", "--record", "r.gif", "--record-stride", "50", "--cycles", "10"], "no frame"),
    (["run", "--record", "r.gif", "--record-size", "5", "--cycles", "10"], "--record-size: expected pixels"),
    (["run", "--record", "r.mp4", "--record-size", "5000", "--cycles", "10"], "--record-size: expected pixels"),
    (["run", "--record", "r.gif", "--record-size", "0", "--cycles", "10"], "--record-size: expected a positive"),
    (["run", "--record", "r.gif", "--record-fps", "500", "--cycles", "10"], "--record-fps: expected frames"),
    (["replay", "nowhere", "--record", "x.webm"], "expected a file name ending in .gif"),
    (["run", "--record", "no/such/dir/r.gif", "--cycles", "10"], "no such folder"),
    (["replay", "nowhere"], "no such run folder"),
])  # fmt: skip
def test_refusals_are_exit_2_with_the_reason(tmp_path, monkeypatch, capsys, argv, message):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    try:
        code = main(argv)
    except SystemExit as e:  # argparse's refusal of a value: its usage, then the reason
        code = e.code
    assert code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert message in lines[-1] and not any(message in line for line in lines[:-1])  # the reason, on one line
    assert all(line.startswith(("usage:", " ")) for line in lines[:-1]), lines
    assert sorted(p.name for p in tmp_path.iterdir()) == []  # nothing written


def test_a_replay_window_without_a_display_is_refused(tmp_path, monkeypatch, capsys):
    out = tmp_path / "run"
    assert main(["run", "--cycles", "20", "--out", str(out), "--trace", "--quiet"]) == 0
    monkeypatch.delenv("SDL_VIDEODRIVER")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr("sys.platform", "linux")
    assert main(["replay", str(out)]) == 2
    assert "no display" in capsys.readouterr().err


def test_an_existing_recording_is_kept_unless_overwrite(tmp_path, capsys):
    gif = tmp_path / "r.gif"
    gif.write_bytes(b"mine")
    argv = ["run", "--cycles", "20", "--out", str(tmp_path / "run"), "--record", str(gif), "--quiet"]
    assert main(argv) == 2 and gif.read_bytes() == b"mine"
    assert "--overwrite" in capsys.readouterr().err
    # a file wisardq did not write is kept even with --overwrite (issue 23); one it wrote is replaced
    assert main([*argv, "--overwrite"]) == 2 and gif.read_bytes() == b"mine"
    assert "not written by wisardq" in capsys.readouterr().err
    gif.unlink()
    assert main(argv) == 0 and gif.read_bytes()[:6] == b"GIF89a"
    assert main(argv) == 2  # kept without --overwrite
    assert main([*argv, "--overwrite"]) == 0 and gif.read_bytes()[:6] == b"GIF89a"  # replaced: wisardq wrote it


def test_the_recording_libraries_are_declared():
    """A fresh ``pip install -e '.[test]'`` brings every library a recording (and this file) uses."""
    import re
    from pathlib import Path

    tomllib = pytest.importorskip("tomllib")  # Python 3.11 on
    project = tomllib.loads((Path(__file__).parents[1] / "pyproject.toml").read_text())["project"]

    def names(reqs):
        return {re.split(r"[<>=!~\[ ;]", r, maxsplit=1)[0].lower() for r in reqs}

    assert {"pillow", "imageio-ffmpeg", "mcap", "mcap-protobuf-support", "foxglove-schemas-protobuf",
            "pygame"} <= names(project["dependencies"])  # fmt: skip
    assert "imageio" in names(project["optional-dependencies"]["test"])


def test_a_run_without_a_drawn_recording_never_imports_pygame(tmp_path):
    """Recording is opt-in: a plain run (or one into an MCAP file) pays nothing for the drawing."""
    import subprocess
    import sys

    code = ("import sys; from wisardq.cli import main\n"
            "for extra in ([], ['--record', sys.argv[2]]):\n"
            "    argv = ['run', '--cycles', '20', '--out', sys.argv[1] + str(len(extra)), '--quiet', *extra]\n"
            "    assert main(argv) == 0\n"
            "print('pygame' in sys.modules, 'wisardq.loop.live' in sys.modules)")  # fmt: skip
    env = {k: v for k, v in os.environ.items() if k != "SDL_VIDEODRIVER"}
    done = subprocess.run([sys.executable, "-c", code, str(tmp_path / "run"), str(tmp_path / "r.mcap")], env=env,
                          capture_output=True, text=True, timeout=300)  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["False", "False"]
    assert (tmp_path / "r.mcap").stat().st_size > 0
