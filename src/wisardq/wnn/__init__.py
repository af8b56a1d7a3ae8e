"""Weightless neural networks: tuple mapping, supervised WiSARD, unsupervised AutoWiSARD."""

from wisardq.wnn.autowisard import AutoWiSARD, AutoWiSARDConfig
from wisardq.wnn.mapping import make_mapping
from wisardq.wnn.wisard import WiSARD

__all__ = ["AutoWiSARD", "AutoWiSARDConfig", "WiSARD", "make_mapping"]
