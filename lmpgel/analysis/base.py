"""The life cycle every analysis follows (MDAnalysis's habit): prepare, per frame, conclude.

An analysis is built on a run folder, computed by :meth:`Analysis.run`
(which returns the analysis itself, freud's habit) and its numbers live in
:attr:`Analysis.results`, which refuses to be read before a run. Analyses of
the time series have no per-frame step (they conclude over the whole table);
analyses of the particle dumps (:class:`lmpgel.analysis.Damage`) do.
"""

from __future__ import annotations

from pathlib import Path

from ..runfolder import RunFolder


class Results(dict):
    """A dict whose keys are also attributes (``results.peak_force``)."""

    def __getattr__(self, name):
        try:
            return self[name]
        except KeyError:
            raise AttributeError(f"no result {name!r}; available: {', '.join(self)}") from None

    def __setattr__(self, name, value):
        self[name] = value


class NotComputedError(RuntimeError):
    """Results were read before :meth:`Analysis.run`."""


class Analysis:
    """Base class: subclasses implement ``_prepare``, ``_frames``/``_single_frame`` and ``_conclude``."""

    def __init__(self, run: RunFolder | str | Path):
        self.run_folder = run if isinstance(run, RunFolder) else RunFolder(run)
        self._results: Results | None = None

    @property
    def results(self) -> Results:
        if self._results is None:
            raise NotComputedError(f"{type(self).__name__}: call .run() before reading results")
        return self._results

    def _prepare(self) -> None:
        pass

    def _frames(self) -> list:
        return []

    def _single_frame(self, frame) -> None:
        pass

    def _conclude(self) -> None:
        pass

    def run(self, start: int | None = None, stop: int | None = None, step: int | None = None,
            verbose: bool = False) -> "Analysis":
        """Compute; ``start``/``stop``/``step`` select frames of frame-based analyses."""
        self._results = Results()
        self._prepare()
        frames = self._frames()[start:stop:step]
        if verbose and frames:
            from tqdm import tqdm  # noqa: PLC0415
            frames = tqdm(frames, desc=type(self).__name__)
        for frame in frames:
            self._single_frame(frame)
        self._conclude()
        return self

    def plot(self, ax=None):
        raise NotImplementedError

    @staticmethod
    def _axes(ax):
        if ax is None:
            import matplotlib.pyplot as plt  # noqa: PLC0415
            _, ax = plt.subplots()
        return ax
