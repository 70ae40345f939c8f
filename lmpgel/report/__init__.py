"""Reports: the paper's figures, fracture properties and a self-contained ``report.html`` from run folders.

>>> from lmpgel.report import report
>>> report(["runs/puncture-high-2d-1234abcd", "runs/puncture-low-2d-5678ef01"], out="report")   # doctest: +SKIP
PosixPath('report/report.html')

Command line: ``lmpgel report RUN_DIR [RUN_DIR ...] [--experiment FILE.csv] [--out DIR]``
(also ``python -m lmpgel.report ...``).
"""

from .build import RunReport, analyse, report, write_results
from .experiment import Experiment, ExperimentError, read_experiment

__all__ = ["Experiment", "ExperimentError", "RunReport", "analyse", "read_experiment", "report", "write_results"]
