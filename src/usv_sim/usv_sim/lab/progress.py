"""A progress bar on stderr for long batches (runs done, time taken, time left)."""

import sys
import time


class Progress:
    """A progress bar on stderr once the work takes more than a couple of seconds."""

    def __init__(self, total: int, done: int = 0) -> None:
        """Start the clock for ``total`` runs of which ``done`` are done (a resumed batch)."""
        self.total, self.done, self.t0 = total, done, time.monotonic()
        self._first = done
        self.shown = False
        self.tty = sys.stderr.isatty()
        self._last = 0.0

    def tick(self) -> None:
        """Count one finished run."""
        self.done += 1
        now = time.monotonic() - self.t0
        if now < 2.0 and self.done < self.total:
            return
        if not self.tty and self.done < self.total and now - self._last < 5.0:
            return
        self._last = now
        width = 30
        fill = int(width * self.done / self.total)
        eta = now / max(1, self.done - self._first) * (self.total - self.done)
        line = (f'[{"#" * fill}{"." * (width - fill)}] {self.done}/{self.total} runs, '
                f'{now:.1f} s, about {eta:.0f} s left')
        print(('\r' if self.tty else '') + line, end='' if self.tty else '\n', file=sys.stderr,
              flush=True)
        self.shown = True

    def close(self) -> None:
        """End the bar's line."""
        if self.shown and self.tty:
            print(file=sys.stderr)
