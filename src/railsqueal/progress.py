"""Progress of the long stages: a tqdm bar on a terminal, a line per chunk otherwise.

Every stage that runs longer than a few seconds reports through :func:`task` (the geometry
sweep, the wheelset orders, the rail wavenumbers, the curving table rows, the curving
continuation, the time loop), so a terminal shows a bar and a log file or SLURM output shows
plain lines::

    railsqueal geometry: contact sweep   120/1203 points ( 10 %)  2.1 s, ETA 19 s

A line is written at the first update, whenever the done fraction passes the next 10 %
(known totals), when ``interval_s`` has passed since the last line, and at the end; a caller
whose updates are already coarse chunks passes ``every_update=True``. :meth:`Progress.note`
records a convergence figure (a line in the log, above the bar on a terminal).

``RAILSQUEAL_PROGRESS`` chooses the form: ``auto`` (default: bar on a terminal, lines
otherwise), ``bar``, ``lines`` or ``off`` (notes are still written). The models call
:func:`task` but know nothing of files: the stream is ``sys.stderr`` at the time of the call.
"""

from __future__ import annotations

import os
import sys
import time

__all__ = ["Progress", "task", "note", "format_seconds"]

#: seconds between two lines of a task when no 10 % mark is passed (line mode)
DEFAULT_INTERVAL_S = 5.0
#: fraction of a known total between two lines (line mode)
DEFAULT_FRACTION_STEP = 0.1


def format_seconds(seconds: float) -> str:
    """``42 s``, ``3.5 min``, ``2.1 h``."""
    if seconds != seconds or seconds == float("inf"):
        return "?"
    if seconds < 100:
        return f"{seconds:.1f} s" if seconds < 10 else f"{seconds:.0f} s"
    if seconds < 6000:
        return f"{seconds / 60:.1f} min"
    return f"{seconds / 3600:.1f} h"


def _mode(stream) -> str:
    mode = os.environ.get("RAILSQUEAL_PROGRESS", "auto").strip().lower() or "auto"
    if mode not in ("auto", "bar", "lines", "off"):
        mode = "auto"
    if mode == "auto":
        try:
            mode = "bar" if stream.isatty() else "lines"
        except (AttributeError, ValueError):
            mode = "lines"
    return mode


def _write(stream, text: str) -> None:
    try:
        stream.write(text + "\n")
        stream.flush()
    except (BrokenPipeError, ValueError):  # closed or broken stream: progress is not worth a crash
        pass


class Progress:
    """One task's progress (use :func:`task`); a context manager that closes itself."""

    def __init__(self, desc: str, total: float | None = None, unit: str = "it", *,
                 stream=None, interval_s: float | None = None, every_update: bool = False,
                 mode: str | None = None, initial: float = 0):
        self.desc = desc
        self.total = total if total is None else float(total)
        self.unit = unit
        self.stream = sys.stderr if stream is None else stream
        self.mode = mode or _mode(self.stream)
        if interval_s is None:
            interval_s = float(os.environ.get("RAILSQUEAL_PROGRESS_INTERVAL", DEFAULT_INTERVAL_S))
        self.interval_s = interval_s
        self.every_update = every_update
        self.n = float(initial)
        self.initial = float(initial)  #: done before this process (a resumed run)
        self.info = ""
        self.lines = 0  #: lines written in line mode (for tests)
        self.t0 = time.perf_counter()
        self._last_line = None
        self._next_mark = DEFAULT_FRACTION_STEP
        if self.total:
            while self._next_mark <= self.n / self.total + 1e-12:
                self._next_mark += DEFAULT_FRACTION_STEP
        self._closed = False
        self._bar = None
        if self.mode == "bar":
            try:
                from tqdm import tqdm

                self._bar = tqdm(total=self.total, desc=desc, unit=unit, file=self.stream,
                                 dynamic_ncols=True, leave=True, initial=initial)
            except ImportError:  # pragma: no cover - tqdm is a dependency
                self.mode = "lines"

    # ------------------------------------------------------------------ reporting
    def _line(self, final: bool = False) -> str:
        elapsed = time.perf_counter() - self.t0
        unit = f" {self.unit}" if self.unit else ""
        if self.total:
            width = len(f"{self.total:g}")
            text = (f"{self.desc} {self.n:>{width}g}/{self.total:g}{unit} "
                    f"({100.0 * self.n / self.total:3.0f} %)  {format_seconds(elapsed)}")
            if not final and self.initial < self.n < self.total:
                eta = elapsed * (self.total - self.n) / (self.n - self.initial)
                text += f", ETA {format_seconds(eta)}"
        else:
            text = f"{self.desc} {self.n:g}{unit} done  {format_seconds(elapsed)}"
        if final:
            text += ", done"
        if self.info:
            text += f"  {self.info}"
        return text

    def update(self, n: float = 1, info: str | None = None) -> None:
        """Advance by ``n``; ``info`` (for example a residual) is shown beside the count."""
        self.n += n
        if info is not None:
            self.info = info
        if self.mode == "bar":
            if info is not None:
                self._bar.set_postfix_str(info, refresh=False)
            self._bar.update(n)
            return
        if self.mode != "lines":
            return
        now = time.perf_counter()
        due = self.every_update or self._last_line is None
        if self._last_line is not None and now - self._last_line >= self.interval_s:
            due = True
        if self.total and self.n / self.total >= self._next_mark - 1e-12:
            due = True
            while self._next_mark <= self.n / self.total + 1e-12:
                self._next_mark += DEFAULT_FRACTION_STEP
        if due and not (self.total and self.n >= self.total):  # the last one: in close()
            self._emit(self._line())
            self._last_line = now

    def _emit(self, text: str) -> None:
        self.lines += 1
        _write(self.stream, text)

    def note(self, message: str) -> None:
        """A log line (convergence figures): above the bar on a terminal, a line otherwise."""
        if self.mode == "bar":
            self._bar.write(message, file=self.stream)
        else:
            _write(self.stream, message)

    def close(self, info: str | None = None) -> None:
        """End the task; ``info`` is the summary shown on the last line."""
        if self._closed:
            return
        self._closed = True
        if info is not None:
            self.info = info
        if self.mode == "bar":
            if info is not None:
                self._bar.set_postfix_str(info, refresh=False)
            self._bar.close()
        elif self.mode == "lines":
            self._emit(self._line(final=True))

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.close()
        elif self._bar is not None:
            self._bar.close()
            self._closed = True


def task(desc: str, total: float | None = None, unit: str = "it", **kwargs) -> Progress:
    """A :class:`Progress` on ``sys.stderr``: ``with task("geometry: sweep", 1203, "points")
    as p: ... p.update()``."""
    return Progress(desc, total, unit, **kwargs)


def note(message: str, stream=None) -> None:
    """A log line outside any task (a stage's convergence summary)."""
    _write(sys.stderr if stream is None else stream, message)
