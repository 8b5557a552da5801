"""Array arguments read once, the way the engine reads them: real numbers only. A bool array
is not radians, a complex one would lose its imaginary part, and text or objects are not
numbers; each is refused naming the argument instead of being cast."""

from __future__ import annotations

import numpy as np

from .errors import InputError, invalid

#: numpy dtype kinds that are real numbers: signed and unsigned integers, floating point.
REAL_KINDS = "iuf"


def real_array(value, field: str) -> np.ndarray:
    """``value`` as a float64 array, or an InputError naming ``field`` when it is not made of
    real numbers (bool, complex, text, objects) or cannot be an array at all (ragged)."""
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError) as err:
        reason = f"expected an array of real numbers ({err})"
        raise invalid(InputError, field, value, reason) from None
    if raw.dtype.kind not in REAL_KINDS:
        raise invalid(
            InputError,
            field,
            # The value itself when short ("home"), else what it is made of.
            value if raw.size <= 8 else f"dtype {raw.dtype}",
            "expected real numbers (an integer or floating array), "
            "not bool, complex, text or objects",
        )
    return raw.astype(np.float64, copy=False)
