"""``python -m lmpgel.report RUN_DIR ... [--experiment FILE.csv] [--out DIR]``."""

import sys

from .cli import standalone

sys.exit(standalone())
