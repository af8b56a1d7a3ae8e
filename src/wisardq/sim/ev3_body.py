"""The EV3 body, written once in conformance/ev3-body.json (conformance/README.md §10).

The simulator's ev3 (:mod:`wisardq.sim.params`) takes its step, spin, size and sensor ranges from
here; the leJOS controller packs the same file into its jar, and the ev3dev controller (one
stand-alone file) carries its numbers, checked against the file by its tests. The package holds
the file as ``wisardq/bodies/ev3-body.json`` (a link to the conformance file in a checkout).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from importlib import resources


@dataclass(frozen=True)
class EV3Body:
    """The numbers of ev3-body.json that the simulator and the controllers share (lengths in m, angles in degrees)."""

    wheel_diameter_mm: float
    axle_track_mm: float
    body_radius_m: float
    step_m: float
    spin_deg: float
    forward_wheel_deg: int
    spin_wheel_deg: int
    speed_deg_per_s: int
    us_max_range_m: float
    touch_reach_m: float


def load() -> EV3Body:
    raw = json.loads(resources.files("wisardq").joinpath("bodies/ev3-body.json").read_text(encoding="utf-8"))
    return EV3Body(
        wheel_diameter_mm=float(raw["wheel_diameter_mm"]),
        axle_track_mm=float(raw["axle_track_mm"]),
        body_radius_m=float(raw["body_radius_m"]),
        step_m=float(raw["step_m"]),
        spin_deg=float(raw["spin_deg"]),
        forward_wheel_deg=int(raw["forward_wheel_deg"]),
        spin_wheel_deg=int(raw["spin_wheel_deg"]),
        speed_deg_per_s=int(raw["speed_deg_per_s"]),
        us_max_range_m=float(raw["ultrasonic"]["max_range_m"]),
        touch_reach_m=float(raw["touch"]["reach_m"]),
    )


EV3 = load()
