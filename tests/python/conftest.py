"""Helpers shared by the pytest files: the CLI under test ($GCMAP_CLI, set by ctest) and a GIL probe."""
import os
import subprocess
import threading


def run_cli(*args):
    return subprocess.run([os.environ["GCMAP_CLI"], *map(str, args)], capture_output=True, text=True)


def cli(*args):
    r = run_cli(*args)
    assert r.returncode == 0, r.stderr
    return r


class GilProbe:
    """Counts ticks of a Python thread while a call runs: a call that releases the GIL lets it tick."""

    def __enter__(self):
        self.ticks = []
        self._stop = threading.Event()

        def count():
            while not self._stop.is_set():
                self.ticks.append(1)
                self._stop.wait(0.001)

        self._thread = threading.Thread(target=count)
        self._thread.start()
        self.before = len(self.ticks)
        return self

    def __exit__(self, *exc):
        self.during = len(self.ticks) - self.before
        self._stop.set()
        self._thread.join()
        return False
