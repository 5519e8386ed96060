"""The wall time spent in DOLFINx's JIT (compiling, or loading from its cache, every form and
expression), as one clock: compilation is reported as JIT in every analysis type, whichever
part of the code first needs a form."""

from __future__ import annotations

import time
from types import TracebackType

import dolfinx.jit


class JitClock:
    """While active (a context manager), every call of ``dolfinx.jit.ffcx_jit`` adds its wall
    time to :attr:`seconds`. Clocks nest: an inner clock's time counts in the outer one too.

    DOLFINx's ``fem.form`` and ``fem.Expression`` call ``dolfinx.jit.ffcx_jit`` through the
    module attribute, which is wrapped for the duration and restored on exit.
    """

    def __init__(self) -> None:
        self.seconds = 0.0
        self._original = None

    def __enter__(self) -> JitClock:
        original = dolfinx.jit.ffcx_jit

        def timed(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return original(*args, **kwargs)
            finally:
                self.seconds += time.perf_counter() - t0

        self._original = original
        dolfinx.jit.ffcx_jit = timed
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        dolfinx.jit.ffcx_jit = self._original


class Stopwatch:
    """Wall time since creation without the JIT time of ``clock`` in the same interval."""

    def __init__(self, clock: JitClock) -> None:
        self.clock = clock
        self.start = time.perf_counter()
        self.jit_start = clock.seconds

    def read(self) -> float:
        elapsed = time.perf_counter() - self.start
        return max(0.0, elapsed - (self.clock.seconds - self.jit_start))


__all__ = ["JitClock", "Stopwatch"]
