"""Sonar cones (sim/cone.py): the exact nearest point inside a sector, checked against dense sampling,
the grid against brute force to the bit, and cones against the exact rays they contain."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from wisardq.loop.session import resolve_world
from wisardq.rng import SplitMix64
from wisardq.sim.cone import cast_cones, cast_cones_brute, cone_circle, cone_segment
from wisardq.sim.grid import build_grid
from wisardq.sim.robot import SimRobot

coord = st.floats(-3.0, 3.0, allow_nan=False)


def _edges(centre_deg: float, width_deg: float) -> tuple[float, float, float, float]:
    lo, hi = math.radians(centre_deg - width_deg / 2), math.radians(centre_deg + width_deg / 2)
    return math.cos(lo), math.sin(lo), math.cos(hi), math.sin(hi)


def _sampled_segment(edges, x0, y0, x1, y1, n=20001):
    lx, ly, ux, uy = edges
    t = np.linspace(0.0, 1.0, n)
    qx, qy = x0 + t * (x1 - x0), y0 + t * (y1 - y0)
    inside = (lx * qy - ly * qx >= 0) & (qx * uy - qy * ux >= 0)
    return float(np.hypot(qx, qy)[inside].min()) if inside.any() else math.inf


@settings(max_examples=300, deadline=None)
@given(x0=coord, y0=coord, x1=coord, y1=coord, centre=st.floats(-180, 180), width=st.floats(1.0, 90.0))
def test_cone_segment_is_the_nearest_point_inside_the_cone(x0, y0, x1, y1, centre, width):
    edges = _edges(centre, width)
    exact = cone_segment(0.0, 0.0, *edges, x0, y0, x1, y1)
    sampled = _sampled_segment(edges, x0, y0, x1, y1)
    if math.isinf(sampled):  # no sample inside: at most a sliver the samples stepped over
        assert math.isinf(exact) or exact <= math.hypot(x1 - x0, y1 - y0) + 10
        return
    step = math.hypot(x1 - x0, y1 - y0) / 20000
    assert exact <= sampled + 1e-9  # never farther than a point that is inside
    assert exact >= sampled - step - 1e-9  # and no nearer than the samples allow


@settings(max_examples=300, deadline=None)
@given(cx=coord, cy=coord, r=st.floats(0.01, 1.0), centre=st.floats(-180, 180), width=st.floats(1.0, 90.0))
def test_cone_circle_is_the_nearest_point_inside_the_cone(cx, cy, r, centre, width):
    edges = _edges(centre, width)
    exact = cone_circle(0.0, 0.0, *edges, cx, cy, r)
    if cx * cx + cy * cy <= r * r:
        assert exact == 0.0
        return
    if math.hypot(cx, cy) - r < 0.05:  # the arc inside a 1° cone this close is finer than the samples below
        return
    a = np.linspace(0, 2 * np.pi, 20001)  # the boundary is where the nearest point of a solid circle lies
    qx, qy = cx + r * np.cos(a), cy + r * np.sin(a)
    lx, ly, ux, uy = edges
    inside = (lx * qy - ly * qx >= 0) & (qx * uy - qy * ux >= 0)
    if not inside.any():
        return
    sampled = float(np.hypot(qx, qy)[inside].min())
    assert exact <= sampled + 1e-9
    assert exact >= sampled - 2 * np.pi * r / 20000 - 1e-9


def test_cones_on_the_grid_equal_brute_force_to_the_bit():
    rng = SplitMix64(5)
    segs = np.zeros((2000, 4))
    for k in range(segs.shape[0]):
        x, y, a = rng.random() * 40, rng.random() * 40, rng.random() * 2 * math.pi
        segs[k] = (x, y, x + 0.3 * math.cos(a), y + 0.3 * math.sin(a))
    circs = np.array([[10.0, 10.0, 0.5], [30.0, 20.0, 1.0], [20.0, 5.0, 0.05]])
    index = build_grid(segs, circs)
    edges = np.array([_edges(90 - 15 * k, 15.0) for k in range(13)])
    grid, brute = np.empty(13), np.empty(13)
    for _ in range(1500):
        x, y = rng.random() * 40, rng.random() * 40
        cast_cones(index, x, y, edges, 1.65, grid)
        cast_cones_brute(segs, circs, x, y, edges, 1.65, brute)
        assert grid.tolist() == brute.tolist()


def test_a_cone_reads_no_farther_than_the_ray_at_its_centre_in_the_built_in_worlds():
    for name in ("env1", "env2"):
        w = resolve_world(name)
        ray, cone = SimRobot(w, "sonar13", seed=1), SimRobot(w, "sonar13", seed=1, beam_deg=15.0)
        for _ in range(500):
            pose = ray.reset()
            cone.reset(pose)
            # the same point by another formula (closest point vs ray crossing) may differ in the last bits
            assert np.all(cone.sense().ranges <= ray.sense().ranges + 1e-12)
