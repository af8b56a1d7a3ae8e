"""Drawing a world and a robot with pygame: rgb frames (headless) and a live :class:`Viewer`.

Plotting is kept apart from the simulation (DESIGN §10): nothing here changes a world or a robot.
World y points up, screen y down; :func:`render_rgb` keeps the aspect ratio and a small border.
Headless use needs no display: frames are drawn on an off-screen ``pygame.Surface``.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")  # pygame prints a banner on import
import pygame

from wisardq.sim.world import World

BACKGROUND = (40, 40, 40)
FLOOR = (250, 250, 250)
WALL = (20, 20, 20)
SOLID = (120, 120, 120)
ROBOT = (30, 110, 230)
HEADING = (250, 250, 250)
RAY = (255, 170, 0)
TRAIL = (110, 190, 110)
HIT = (220, 30, 30)
TEXT = (0, 0, 0)
BIT_ON = (0, 0, 0)
BIT_OFF = (255, 255, 255)
BORDER_PX = 10


@dataclass(frozen=True)
class Frame:
    """What one drawing shows (see :func:`render_rgb` for the fields)."""

    pose: tuple[float, float, float]
    radius: float = 0.15
    rays: np.ndarray | None = None
    trail: np.ndarray | None = None
    hits: np.ndarray | None = None
    overlay: dict[str, Any] | None = None
    pattern_bits: np.ndarray | None = None


class _Transform:
    def __init__(self, world: World, size_px: int | tuple[int, int]) -> None:
        w, h = world.size
        if isinstance(size_px, int):
            scale = (size_px - 2 * BORDER_PX) / max(w, h)
            self.size = (round(w * scale) + 2 * BORDER_PX, round(h * scale) + 2 * BORDER_PX)
        else:
            self.size = (int(size_px[0]), int(size_px[1]))
            scale = min((self.size[0] - 2 * BORDER_PX) / w, (self.size[1] - 2 * BORDER_PX) / h)
        if scale <= 0:
            raise ValueError(f"size_px {size_px} is too small")
        self.scale = scale
        self.ox = (self.size[0] - w * scale) / 2.0
        self.oy = (self.size[1] - h * scale) / 2.0
        self.h = h

    def __call__(self, x: float, y: float) -> tuple[int, int]:
        """Pixel of world point (x, y): the pixel whose square contains it."""
        return int(np.floor(self.ox + x * self.scale)), int(np.floor(self.oy + (self.h - y) * self.scale))


def _draw(surface: pygame.Surface, world: World, frame: Frame, tf: _Transform) -> None:
    surface.fill(BACKGROUND)
    x0, y0 = tf(0.0, world.size[1])
    x1, y1 = tf(world.size[0], 0.0)
    pygame.draw.rect(surface, FLOOR, pygame.Rect(x0, y0, x1 - x0, y1 - y0))
    for poly in world.solids():
        pygame.draw.polygon(surface, SOLID, [tf(px, py) for px, py in poly])
    for cx, cy, r in world.circles:
        pygame.draw.circle(surface, SOLID, tf(cx, cy), max(1, round(r * tf.scale)))
    for sx0, sy0, sx1, sy1 in world.segments:
        pygame.draw.line(surface, WALL, tf(sx0, sy0), tf(sx1, sy1), 2)
    if frame.trail is not None and len(frame.trail) > 1:
        pygame.draw.lines(surface, TRAIL, False, [tf(px, py) for px, py in np.asarray(frame.trail)[:, :2]], 2)
    if frame.rays is not None:
        for rx0, ry0, rx1, ry1 in np.asarray(frame.rays).reshape(-1, 4):
            pygame.draw.line(surface, RAY, tf(rx0, ry0), tf(rx1, ry1), 1)
    x, y, heading = frame.pose
    r_px = max(2, round(frame.radius * tf.scale))
    pygame.draw.circle(surface, ROBOT, tf(x, y), r_px)
    # Heading tick from half the radius to the rim, so the centre keeps the robot colour.
    a = np.radians(heading)
    c, s = float(np.cos(a)), float(np.sin(a))
    pygame.draw.line(
        surface, HEADING, tf(x + 0.5 * frame.radius * c, y + 0.5 * frame.radius * s),
        tf(x + frame.radius * c, y + frame.radius * s), 2,
    )  # fmt: skip
    if frame.hits is not None:
        for hx, hy in np.asarray(frame.hits).reshape(-1, 2):
            px, py = tf(hx, hy)
            pygame.draw.line(surface, HIT, (px - 4, py - 4), (px + 4, py + 4), 2)
            pygame.draw.line(surface, HIT, (px - 4, py + 4), (px + 4, py - 4), 2)
    if frame.overlay:
        pygame.font.init()
        font = pygame.font.Font(None, 18)
        for k, (key, value) in enumerate(frame.overlay.items()):
            text = font.render(f"{key}: {value}", True, TEXT, FLOOR)
            surface.blit(text, (BORDER_PX + 4, BORDER_PX + 4 + 16 * k))
    if frame.pattern_bits is not None:
        _draw_pattern(surface, np.asarray(frame.pattern_bits))


def _draw_pattern(surface: pygame.Surface, bits: np.ndarray) -> None:
    """The 30 input bits as the paper's 6 x 5 array (Tables 1 and 4), row by row, top right; a 2-D array
    (a robot file's pattern, a row per sensor: RobotDef.pattern_grid) as it is."""
    if bits.ndim != 2 and bits.size != 30:
        raise ValueError(f"pattern_bits must hold 30 bits (6 x 5) or be a 2-D grid, got {bits.size}")
    grid = bits if bits.ndim == 2 else bits.reshape(6, 5)
    rows, cols = grid.shape
    cell = 8 if rows * cols <= 64 else 4
    left = surface.get_width() - BORDER_PX - 4 - cols * cell
    top = BORDER_PX + 4
    pygame.draw.rect(surface, HIT, pygame.Rect(left - 1, top - 1, cols * cell + 2, rows * cell + 2), 1)
    for i in range(rows):
        for j in range(cols):
            colour = BIT_ON if grid[i, j] else BIT_OFF
            pygame.draw.rect(surface, colour, pygame.Rect(left + j * cell, top + i * cell, cell, cell))


def panel_rgb(width: int, lines: list[str], pattern_bits: np.ndarray | None, font_px: int,
              height: int | None = None) -> np.ndarray:  # fmt: skip
    """A strip of text lines with the 6 x 5 pattern at its right, as an (H, width, 3) uint8 array.

    A recording (:mod:`wisardq.output.record`) puts it under the world so that neither hides the robot.
    ``height`` (at least :func:`panel_height` for ``len(lines)`` lines of ``font_px``, the default) pads it.
    """
    pygame.font.init()
    font = pygame.font.Font(None, font_px)
    pad, line = panel_pad(font_px), font.get_linesize()
    least = panel_height(len(lines), font_px)
    if height is not None and height < least:
        raise ValueError(f"height {height} is less than the {least} rows of {len(lines)} lines")
    surface = pygame.Surface((width, least if height is None else height))
    surface.fill(FLOOR)
    cell = max(2, (len(lines) * line) // 6)
    right = width
    if pattern_bits is not None:
        bits = np.asarray(pattern_bits).reshape(6, 5)
        left, top = width - pad - 5 * cell, pad
        pygame.draw.rect(surface, HIT, pygame.Rect(left - 1, top - 1, 5 * cell + 2, 6 * cell + 2), 1)
        for i in range(6):
            for j in range(5):
                colour = BIT_ON if bits[i, j] else BIT_OFF
                pygame.draw.rect(surface, colour, pygame.Rect(left + j * cell, top + i * cell, cell, cell))
        right = left - pad
    for k, text in enumerate(lines):
        image = font.render(text, True, TEXT, FLOOR)
        surface.blit(image, (pad, pad + k * line), pygame.Rect(0, 0, max(0, right - pad), line))
    return np.ascontiguousarray(pygame.surfarray.array3d(surface).transpose(1, 0, 2))


def panel_pad(font_px: int) -> int:
    return max(3, font_px // 4)


def panel_height(n_lines: int, font_px: int) -> int:
    """The height of :func:`panel_rgb`'s strip."""
    pygame.font.init()
    return n_lines * pygame.font.Font(None, font_px).get_linesize() + 2 * panel_pad(font_px)


def frame_px(world: World, size_px: int) -> tuple[int, int]:
    """(width, height) of :func:`render_rgb`'s frame of ``world`` at ``size_px`` (an int)."""
    return _Transform(world, size_px).size


def render_rgb(
    world: World,
    pose: tuple[float, float, float],
    *,
    radius: float = 0.15,
    rays: np.ndarray | None = None,
    trail: np.ndarray | None = None,
    hits: np.ndarray | None = None,
    overlay: dict[str, Any] | None = None,
    pattern_bits: np.ndarray | None = None,
    size_px: int | tuple[int, int] = 600,
) -> np.ndarray:
    """One frame as an (H, W, 3) uint8 array.

    :param pose: robot (x, y, heading_deg), drawn as a disc of ``radius`` metres.
    :param rays: (K, 4) segments x0, y0, x1, y1 in metres (e.g. ``SimRobot.ray_segments()``).
    :param trail: (N, 2+) past positions, drawn as a line.
    :param hits: (K, 2) positions of hits, drawn as crosses.
    :param overlay: text lines ``key: value`` at the top left.
    :param pattern_bits: the 30 input bits, drawn as a 6 x 5 array at the top right (or a 2-D grid as it is).
    :param size_px: the longer side in pixels, or (width, height).
    """
    frame = Frame(pose, radius, rays, trail, hits, overlay, pattern_bits)
    tf = _Transform(world, size_px)
    surface = pygame.Surface(tf.size)
    _draw(surface, world, frame, tf)
    return np.ascontiguousarray(pygame.surfarray.array3d(surface).transpose(1, 0, 2))


HEADLESS_DRIVERS = ("dummy", "offscreen")  # SDL's video drivers that draw nowhere


def display_problem() -> str | None:
    """Why a window could not be seen here (None when one can): what :class:`Viewer` needs.

    SDL falls back to an off-screen driver when there is no display, and a window then runs
    invisibly. So a headless driver in ``SDL_VIDEODRIVER``, or a Linux session with neither
    ``DISPLAY`` nor ``WAYLAND_DISPLAY`` (and no driver named), counts as no display, without asking
    SDL (whose probe prints its own messages); otherwise SDL is asked which driver it would use.
    """
    driver = os.environ.get("SDL_VIDEODRIVER", "").strip().lower()
    if driver in HEADLESS_DRIVERS:
        return f"SDL_VIDEODRIVER={driver} shows no window"
    if not driver and sys.platform.startswith("linux") and not (os.environ.get("DISPLAY")
                                                                or os.environ.get("WAYLAND_DISPLAY")):
        return "no display (DISPLAY and WAYLAND_DISPLAY are unset)"
    try:
        pygame.display.init()
        used = pygame.display.get_driver()
    except pygame.error as e:
        return f"no display ({e})"
    finally:
        pygame.display.quit()
    return f"no display (SDL fell back to its {used} driver)" if used in HEADLESS_DRIVERS else None


def world_to_pixel(world: World, size_px: int | tuple[int, int], x: float, y: float) -> tuple[int, int]:
    """The (column, row) of world point (x, y) in a frame of :func:`render_rgb` with ``size_px``."""
    return _Transform(world, size_px)(x, y)


class Viewer:
    """A live window: calls ``step()`` once per cycle and draws the :class:`Frame` it returns.

    Keys: space pause/resume, n or right arrow one cycle (while paused), + / - double / halve the
    cycles per drawn frame, q or Esc quit. ``step`` returning None ends the run.

    :param step: advances the simulation one cycle and returns what to draw.
    :param fps: drawn frames per second at most.
    """

    def __init__(
        self,
        world: World,
        step: Callable[[], Frame | None],
        *,
        size_px: int | tuple[int, int] = 800,
        fps: int = 30,
        cycles_per_frame: int = 1,
        title: str = "wisardq",
    ) -> None:
        self.world = world
        self.step = step
        self.size_px = size_px
        self.fps = fps
        self.cycles_per_frame = max(1, int(cycles_per_frame))
        self.title = title
        self.paused = False
        self.cycles = 0

    def _advance(self, n: int) -> Frame | None:
        frame = None
        for _ in range(n):
            frame = self.step()
            if frame is None:
                return None
            self.cycles += 1
        return frame

    def run(self, max_frames: int | None = None) -> int:
        """Run until quit, ``step`` returns None, or ``max_frames`` frames; returns cycles run."""
        tf = _Transform(self.world, self.size_px)
        pygame.display.init()
        try:
            screen = pygame.display.set_mode(tf.size)
            pygame.display.set_caption(self.title)
            clock = pygame.time.Clock()
            last: Frame | None = None
            frames = 0
            while max_frames is None or frames < max_frames:
                todo = 0 if self.paused else self.cycles_per_frame
                for event in pygame.event.get():
                    if event.type == pygame.QUIT:
                        return self.cycles
                    if event.type != pygame.KEYDOWN:
                        continue
                    if event.key in (pygame.K_q, pygame.K_ESCAPE):
                        return self.cycles
                    if event.key == pygame.K_SPACE:
                        self.paused = not self.paused
                        todo = 0 if self.paused else self.cycles_per_frame
                    elif event.key in (pygame.K_n, pygame.K_RIGHT) and self.paused:
                        todo += 1
                    elif event.key in (pygame.K_PLUS, pygame.K_EQUALS, pygame.K_KP_PLUS):
                        self.cycles_per_frame = min(self.cycles_per_frame * 2, 1 << 16)
                    elif event.key in (pygame.K_MINUS, pygame.K_KP_MINUS):
                        self.cycles_per_frame = max(self.cycles_per_frame // 2, 1)
                if todo:
                    frame = self._advance(todo)
                    if frame is None:
                        return self.cycles
                    last = frame
                if last is not None:
                    _draw(screen, self.world, last, tf)
                    pygame.display.flip()
                frames += 1
                clock.tick(self.fps)
            return self.cycles
        finally:
            pygame.display.quit()
