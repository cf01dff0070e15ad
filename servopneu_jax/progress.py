"""A progress line for long runs (sweeps, tuning, identification): done/total, elapsed, ETA."""

import sys
import time


class Progress:
    """Report progress over `total` units of work on `stream` (stderr by default).

    The ETA extrapolates the mean time per unit since `start()` (call it after a compile, so
    the compile does not inflate the estimate). On a terminal the line is rewritten in place;
    otherwise one line is printed per update. `enabled=False` prints nothing (e.g. on every
    process of a multi-host run but the first).

    Example (to a non-terminal stream: one line per update):

    >>> import io
    >>> stream = io.StringIO()
    >>> progress = Progress(4, "sweep", stream=stream)
    >>> progress.start()
    >>> progress.update(2, "2 kg")
    >>> stream.getvalue().split(",")[0]
    'sweep [##########..........] 2/4 chunks'
    """

    def __init__(self, total, label, unit="chunks", stream=None, enabled=True):
        self.total, self.label, self.unit = total, label, unit
        self.stream = sys.stderr if stream is None else stream
        self.enabled = enabled
        self.started = time.perf_counter()

    def start(self):
        """Start the clock for the elapsed time and the ETA.

        Example:

        >>> import io
        >>> progress = Progress(2, "tune", stream=io.StringIO())
        >>> progress.start()
        >>> progress.started > 0
        True
        """
        self.started = time.perf_counter()

    def update(self, done, note=""):
        """Report `done` of the total, with the elapsed time and the ETA, and an optional note.

        Example (disabled: nothing is written):

        >>> import io
        >>> stream = io.StringIO()
        >>> Progress(2, "tune", stream=stream, enabled=False).update(1)
        >>> stream.getvalue()
        ''
        """
        if not self.enabled:
            return
        elapsed = time.perf_counter() - self.started
        eta = elapsed / done * (self.total - done) if done else float("nan")
        width = 20
        filled = int(round(width * done / self.total)) if self.total else width
        line = (f"{self.label} [{'#' * filled}{'.' * (width - filled)}] {done}/{self.total} "
                f"{self.unit}, {elapsed:.1f} s, ETA {eta:.1f} s{(' ' + note) if note else ''}")
        terminal = getattr(self.stream, "isatty", lambda: False)()
        end = "\n" if not terminal or done == self.total else ""
        self.stream.write(("\r" if terminal else "") + line + end)
        self.stream.flush()
