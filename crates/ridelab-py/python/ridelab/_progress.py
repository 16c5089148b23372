"""The progress bar of ``progress=True`` (``tune``, ``robustness``): ``tqdm.auto``, a
widget in a Jupyter notebook and a text bar in a terminal. tqdm is optional
(``pip install tqdm``, or the extra ``ridelab[progress]``)."""

from typing import Any


class Bar:
    """A callable ``bar(done, total)`` that draws ``done`` of ``total`` (in ``unit``) and
    ``close()`` that ends the bar; made when the call starts, so that a missing tqdm is
    an error before any work."""

    def __init__(self, desc: str, unit: str) -> None:
        try:
            from tqdm.auto import tqdm
        except ImportError as e:
            raise ImportError(
                "progress=True draws a tqdm progress bar, and tqdm is not installed: "
                "pip install tqdm (or ridelab[progress]), or pass a callable "
                "progress(done, total)"
            ) from e
        self._tqdm = tqdm
        self._desc = desc
        self._unit = unit
        self._bar: Any = None

    def __call__(self, done: int, total: int) -> None:
        if self._bar is None:
            self._bar = self._tqdm(total=total, desc=self._desc, unit=self._unit)
        self._bar.update(done - self._bar.n)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
