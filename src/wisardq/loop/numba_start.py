"""Start numba without probing SciPy's BLAS: 0.15-0.25 s of a warm ``wisardq run`` (issue 17, item 2).

The first cached kernel a process loads makes numba import its NumPy implementations, and
``numba.np.arraymath`` probes for a BLAS there by importing ``scipy.linalg`` - whether or not a
kernel uses one. None of ours does (no ``np.dot``, no ``np.linalg``; scipy is not even one of our
dependencies), and the probe's only effect is that ``np.correlate``/``np.convolve`` would use
their plain loop. So the ``wisardq`` program runs the probe once with ``scipy.linalg.cython_blas``
unimportable, then makes it importable again: a later ``np.dot`` in a kernel still finds SciPy.
Only the program does this (:func:`wisardq.cli.entry`); library users and tests keep numba as is.
"""

from __future__ import annotations

import sys

BLAS_MODULE = "scipy.linalg.cython_blas"


def skip_blas_probe() -> None:
    """Import ``numba.np.arraymath`` with SciPy's BLAS hidden from it; no-op once either is imported."""
    if BLAS_MODULE in sys.modules or "numba.np.arraymath" in sys.modules:
        return
    sys.modules[BLAS_MODULE] = None  # type: ignore[assignment]  # "import" of it now raises ImportError
    try:
        import numba.np.arraymath  # noqa: F401  (its _HAVE_BLAS probe runs here and finds none)
    finally:
        if BLAS_MODULE in sys.modules and sys.modules[BLAS_MODULE] is None:
            del sys.modules[BLAS_MODULE]
