"""Parameter sweeps: seeds x worlds x settings through the batched kernel, locally or on Ray (docs/sweeps.md)."""

from wisardq.sweep.driver import SweepResult, run_sweep
from wisardq.sweep.spec import PARAMS, Spec, SpecError, load_spec
from wisardq.sweep.table import read_table

__all__ = ["PARAMS", "Spec", "SpecError", "SweepResult", "load_spec", "read_table", "run_sweep"]
