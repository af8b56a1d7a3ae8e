"""Headless rendering: frame shape, colours where things are drawn, and the live Viewer's keys."""

from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")  # no window system in tests

import numpy as np
import pygame
import pytest

from wisardq.sim import render
from wisardq.sim.render import Frame, Viewer, render_rgb, world_to_pixel
from wisardq.sim.robot import SimRobot
from wisardq.sim.world import load_world, world_from_dict


def test_frame_shape_keeps_the_aspect_ratio() -> None:
    world = load_world("env1")  # 6 x 4 m
    img = render_rgb(world, (1.0, 1.0, 0.0), size_px=600)
    assert img.dtype == np.uint8
    assert img.shape == (407, 600, 3)  # 580 px for 6 m, 387 px for 4 m, plus 10 px borders
    assert render_rgb(world, (1.0, 1.0, 0.0), size_px=(320, 240)).shape == (240, 320, 3)


def test_robot_pixels_have_the_robot_colour() -> None:
    world = load_world("env1")
    x, y = 1.0, 1.2
    img = render_rgb(world, (x, y, 30.0), radius=0.15, size_px=600)
    for px, py in [(x, y), (x + 0.1 * np.cos(2.1), y + 0.1 * np.sin(2.1)), (x - 0.1, y)]:
        col, row = world_to_pixel(world, 600, px, py)
        assert tuple(img[row, col]) == render.ROBOT
    col, row = world_to_pixel(world, 600, 1.0, 2.0)  # open floor
    assert tuple(img[row, col]) == render.FLOOR
    moved = render_rgb(world, (1.0, 2.0, 30.0), radius=0.15, size_px=600)
    assert tuple(moved[row, col]) == render.ROBOT


def test_walls_obstacles_rays_trail_and_hits_are_drawn() -> None:
    world = world_from_dict({"size": [4.0, 4.0], "circles": [{"center": [3.0, 3.0], "radius": 0.4}]})
    robot = SimRobot(world, pose=(1.0, 1.0, 0.0))
    img = render_rgb(
        world,
        robot.pose,
        rays=robot.ray_segments(),
        trail=np.array([[0.5, 3.0], [1.5, 3.0]]),
        hits=np.array([[3.0, 1.0]]),
        size_px=420,
    )
    at = lambda px, py: tuple(img[world_to_pixel(world, 420, px, py)[::-1]])  # noqa: E731
    assert at(3.0, 3.0) == render.SOLID
    assert at(2.0, 1.0) == render.RAY  # S6 runs ahead along y = 1
    assert at(1.0, 3.0) == render.TRAIL
    assert at(3.0, 1.0) == render.HIT
    assert at(3.5, 0.0) == render.WALL  # the boundary, where no ray ends


def test_pattern_bits_are_drawn_and_checked() -> None:
    world = load_world("env1")
    blank = render_rgb(world, (1.0, 1.0, 0.0), size_px=600)
    ones = render_rgb(world, (1.0, 1.0, 0.0), pattern_bits=np.ones(30, dtype=np.uint8), size_px=600)
    zeros = render_rgb(world, (1.0, 1.0, 0.0), pattern_bits=np.zeros(30, dtype=np.uint8), size_px=600)
    corner = (slice(14, 62), slice(546, 586))  # the 6 x 5 block of 8 px cells, top right
    assert np.all(ones[corner] == render.BIT_ON)
    assert np.all(zeros[corner] == render.BIT_OFF)
    assert not np.array_equal(blank, ones)
    with pytest.raises(ValueError, match="30 bits"):
        render_rgb(world, (1.0, 1.0, 0.0), pattern_bits=np.ones(13), size_px=600)


def test_overlay_text_changes_the_frame() -> None:
    world = load_world("env1")
    plain = render_rgb(world, (3.0, 2.0, 0.0), size_px=600)
    text = render_rgb(world, (3.0, 2.0, 0.0), overlay={"cycle": 12, "states": 3}, size_px=600)
    assert np.any(text[10:50, 10:120] == 0) and not np.array_equal(plain, text)


def _key(key: int) -> None:
    pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=key, mod=0, unicode="", scancode=0))


def test_viewer_steps_and_quits() -> None:
    world = load_world("env1")
    robot = SimRobot(world)
    calls: list[int] = []

    def step() -> Frame:
        calls.append(1)
        robot.act(0)
        if len(calls) == 5:
            _key(pygame.K_q)
        return Frame(robot.pose, robot.radius_m)

    viewer = Viewer(world, step, size_px=300, fps=1000)
    assert viewer.run(max_frames=100) == 5  # q quits after the fifth cycle
    assert len(calls) == 5


def test_viewer_pause_single_step_and_speed() -> None:
    world = load_world("env1")
    calls: list[int] = []

    def step() -> Frame:
        calls.append(1)
        if len(calls) == 1:
            _key(pygame.K_SPACE)  # pause
            _key(pygame.K_n)  # one cycle
            _key(pygame.K_RIGHT)  # and another
        return Frame((1.0, 1.0, 0.0))

    viewer = Viewer(world, step, size_px=300, fps=1000)
    assert viewer.run(max_frames=10) == 3  # 1 running, then paused: only the 2 single steps
    assert viewer.paused
    viewer.paused = False
    viewer.cycles_per_frame = 1
    calls.clear()

    def faster() -> Frame | None:
        calls.append(1)
        if len(calls) == 1:
            _key(pygame.K_PLUS)
            _key(pygame.K_PLUS)
        return None if len(calls) > 9 else Frame((1.0, 1.0, 0.0))

    viewer.step = faster
    viewer.run(max_frames=100)  # frames of 1, 1 (+ takes effect next frame), 4, 4: the 10th call ends it
    assert viewer.cycles_per_frame == 4
    assert len(calls) == 10
