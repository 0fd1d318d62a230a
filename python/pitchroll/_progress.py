"""Progress for long calls: ``progress=True`` shows a tqdm bar (``tqdm.auto``: a widget in
a notebook, text in a terminal); a callable is called with ``(done, planned)``."""

from __future__ import annotations

from typing import Any, Callable, Optional, Tuple, Union

Callback = Callable[[int, int], Any]
ProgressArg = Union[bool, None, Callback]


class _Bar:
    """A tqdm bar fed ``(done, planned)``, closed by :meth:`close`."""

    def __init__(self, label: str) -> None:
        try:
            from tqdm.auto import tqdm
        except ImportError as e:
            raise ImportError("progress=True needs tqdm: pip install tqdm") from e
        self._bar = tqdm(total=0, desc=label, unit="run")

    def __call__(self, done: int, planned: int) -> None:
        if self._bar.total != planned:
            self._bar.total = planned
        self._bar.update(done - self._bar.n)

    def close(self) -> None:
        self._bar.close()


def callback(progress: ProgressArg, label: str) -> Tuple[Optional[Callback], Callable[[], None]]:
    """The native call's callback for ``progress``, and what closes it afterwards."""
    if progress is None or progress is False:
        return None, lambda: None
    if progress is True:
        bar = _Bar(label)
        return bar, bar.close
    if callable(progress):
        return progress, lambda: None
    raise TypeError(
        f"progress must be True, False or a callable (done, planned), not {type(progress).__name__}"
    )
