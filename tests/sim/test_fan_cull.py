"""cast_fan_brute skips the items wholly behind a sonar-like fan or beyond its range (issue 17) and still
gives, to the bit, what one ray at a time gives: fans within a half-plane, items behind, beside and on the
robot's lines, and on the edge of the range."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wisardq.sim.geometry import FAN_CULL_M, cast_fan_brute, cast_ray_brute, fan_front

# grid-aligned values too, so items often sit exactly on the lines through the robot
coord = st.one_of(st.floats(-1.0, 11.0, allow_nan=False), st.integers(-2, 22).map(lambda k: k * 0.5))
segment = st.tuples(coord, coord, coord, coord)
circle = st.tuples(coord, coord, st.floats(0.01, 2.0))


@settings(max_examples=400, deadline=None)
@given(
    segs=st.lists(segment, min_size=0, max_size=40),
    circs=st.lists(circle, min_size=0, max_size=8),
    origin=st.tuples(coord, coord, st.floats(0.0, 20.0)),
    heading=st.one_of(st.floats(-360.0, 360.0), st.integers(-24, 24).map(lambda k: k * 15.0)),
    offsets=st.lists(st.one_of(st.floats(-90.0, 90.0), st.integers(-6, 6).map(lambda k: k * 15.0)), min_size=1,
                     max_size=16),
)
def test_a_culled_fan_equals_one_ray_at_a_time(segs, circs, origin, heading, offsets) -> None:
    s = np.array(segs, dtype=np.float64).reshape(-1, 4)
    c = np.array(circs, dtype=np.float64).reshape(-1, 3)
    x, y, max_range = origin
    angles = [math.radians(heading + o) for o in offsets]
    dxs = np.array([math.cos(v) for v in angles])
    dys = np.array([math.sin(v) for v in angles])
    out = np.empty(len(angles))
    cast_fan_brute(s, c, x, y, dxs, dys, fan_front(dxs, dys), max_range, out)
    assert out.tolist() == [cast_ray_brute(s, c, x, y, v, max_range) for v in angles]


def test_items_behind_are_skipped_but_those_beside_are_not() -> None:
    # fan facing +x from (5, 5); a wall behind (x = 2) and one exactly beside (y = 5 line through the robot)
    s = np.array([[2.0, 0.0, 2.0, 10.0], [0.0, 7.0, 10.0, 7.0]])
    c = np.zeros((0, 3))
    angles = [math.radians(a) for a in (90.0, 0.0, -90.0)]
    out = np.empty(3)
    dxs, dys = np.cos(angles), np.sin(angles)
    cast_fan_brute(s, c, 5.0, 5.0, dxs, dys, fan_front(dxs, dys), 9.0, out)
    assert out.tolist() == [2.0, 9.0, 9.0]  # the wall at y = 7 is seen at 90°; the one behind never


@pytest.mark.parametrize("one_division", [False, True])
def test_items_on_the_edge_of_the_range_give_what_one_ray_at_a_time_gives(one_division: bool) -> None:
    # Items whose nearest point lies a hair inside, on, or a hair past the range (+ the cull's margin)
    # on x or on y, and one straddling the robot: skipped or not, the ranges are the per-ray ones.
    x, y, max_range = 5.0, 5.0, 1.65
    edge = max_range + FAN_CULL_M
    segs, circs = [], []
    for d in (max_range - 1e-9, max_range, edge - 1e-12, edge, edge + 1e-12, edge + 1e-6):
        segs += [[x + d, 3.0, x + d, 7.0], [x - d, 3.0, x - d, 7.0], [3.0, y + d, 7.0, y + d], [3.0, y - d, 7.0, y - d]]
        circs += [[x + d + 0.2, y, 0.2], [x, y - d - 0.3, 0.3]]
    segs.append([0.0, 5.0, 10.0, 5.0 + 1e-9])  # spans both sides of the robot on x: never skipped
    s, c = np.array(segs), np.array(circs)
    angles = [math.radians(a) for a in np.arange(0.0, 360.0, 7.5)]
    for fan in (angles[:25], [*angles[24:], angles[0]]):  # two half-plane fans, facing +y and -y
        dxs, dys = np.cos(fan), np.sin(fan)
        out = np.empty(len(fan))
        cast_fan_brute(s, c, x, y, dxs, dys, fan_front(dxs, dys), max_range, out, one_division)
        assert out.tolist() == [cast_ray_brute(s, c, x, y, v, max_range) for v in fan]
        assert min(out) < max_range  # the items inside the range were seen
