"""The program starts numba without its SciPy BLAS probe, and leaves SciPy importable after it."""

import subprocess
import sys

CHECK = """
import sys
from wisardq.loop.numba_start import skip_blas_probe
skip_blas_probe()
import numba.np.arraymath as am
assert am._HAVE_BLAS is False, "the probe ran with SciPy visible"
assert "scipy.linalg" not in sys.modules, "scipy.linalg was imported"
import numpy as np
from numba import njit
import scipy.linalg.cython_blas  # importable again
assert njit(lambda x: np.dot(x, x))(np.arange(3.0)) == 5.0  # a kernel that wants BLAS still gets it
print("ok")
"""


def test_probe_is_skipped_and_scipy_stays_importable():
    p = subprocess.run([sys.executable, "-c", CHECK], capture_output=True, text=True, check=False)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "ok"
