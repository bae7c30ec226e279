"""The argument checks of the generated Python modules (trackslip_gen.emit.python copies the
functions a module needs into it, below its imports of math and numpy)."""

import numpy as np


def _numeric(value: object, function: str, name: str) -> np.ndarray:
    try:
        array = np.asarray(value)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{function}(): argument {name!r} must be real numbers: {error}") from None
    if array.dtype.kind not in "biuf":
        raise ValueError(
            f"{function}(): argument {name!r} must be real numbers, got {type(value).__name__}"
        )
    return array.astype(float)


def _scalar(value: object, function: str, name: str) -> float:
    if type(value) is float:
        return value
    array = _numeric(value, function, name)
    if array.shape not in ((), (1,)):
        raise ValueError(
            f"{function}(): argument {name!r} expects shape () (a float), got shape {array.shape}"
        )
    return float(array.reshape(()))


def _array(value: object, function: str, name: str, shape: tuple[int, ...]) -> list[float]:
    array = _numeric(value, function, name)
    if array.shape != shape:
        raise ValueError(
            f"{function}(): argument {name!r} expects shape {shape}, got shape {array.shape}"
        )
    return array.ravel(order="F").tolist()
