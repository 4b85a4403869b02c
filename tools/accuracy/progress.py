# SPDX-License-Identifier: GPL-2.0-or-later
"""A progress bar on stderr: redrawn in place on a terminal (with the current
render's own progress), one line per finished render otherwise."""

import sys
import time

BAR_WIDTH = 30
REDRAW_INTERVAL = 0.1  # seconds between redraws of the same render
LOG_INTERVAL = 30.0    # without a terminal: a line at most this often during a long render


def _clock(s):
    s = int(s)
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"


class Progress:
    def __init__(self, total, stream=None, enabled=True):
        self.total, self.done = max(1, total), 0
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.tty = enabled and hasattr(self.stream, "isatty") and self.stream.isatty()
        self.t0 = time.perf_counter()
        self.label = ""
        self._last = 0.0

    def _line(self, fraction):
        f = min(1.0, (self.done + fraction) / self.total)
        n = int(round(f * BAR_WIDTH))
        return (f"[{'#' * n}{'.' * (BAR_WIDTH - n)}] {self.done}/{self.total} "
                f"{_clock(time.perf_counter() - self.t0)} {self.label}")

    def start(self, label):
        """A render begins."""
        self.label = label
        self._last = time.perf_counter()
        if self.tty:
            self._draw(0.0, force=True)

    def render_progress(self, fraction):
        """Callback of the render in flight (fraction of its tiles)."""
        if self.tty:
            self._draw(fraction)
        elif self.enabled and time.perf_counter() - self._last >= LOG_INTERVAL:
            self._last = time.perf_counter()
            self.stream.write(self._line(fraction) + f" {100 * fraction:.0f}%\n")
            self.stream.flush()

    def finish(self, note=""):
        """The render begun last has ended."""
        self.done += 1
        if self.tty:
            self._draw(0.0, force=True)
        elif self.enabled:
            self.stream.write(self._line(0.0) + (f" {note}" if note else "") + "\n")
            self.stream.flush()

    def close(self):
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()

    def _draw(self, fraction, force=False):
        now = time.perf_counter()
        if not force and now - self._last < REDRAW_INTERVAL:
            return
        self._last = now
        line = self._line(fraction)
        self.stream.write("\r" + line[:160].ljust(100))
        self.stream.flush()
