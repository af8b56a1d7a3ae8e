"""``python -m wisardq`` is the ``wisardq`` command."""

import sys

from wisardq.cli import entry

sys.exit(entry())
