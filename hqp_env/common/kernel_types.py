"""The argument types of the compiled kernels' explicit signatures.

Inputs take any strides and may be read-only (a C-contiguous writable array converts to them
at no cost), so one compiled version serves every caller; outputs are C-contiguous and
writable.
"""

from __future__ import annotations

from numba import types

__all__ = ["IN1", "IN2", "INDEX1", "INDEX2", "OUT1", "OUT2", "OUT_INDEX1"]

#: float64 inputs, 1-D and 2-D.
IN1 = types.Array(types.float64, 1, "A", readonly=True)
IN2 = types.Array(types.float64, 2, "A", readonly=True)
#: intp (index) inputs, 1-D and 2-D.
INDEX1 = types.Array(types.intp, 1, "A", readonly=True)
INDEX2 = types.Array(types.intp, 2, "A", readonly=True)
#: float64 outputs, 1-D and 2-D, and intp outputs, 1-D.
OUT1 = types.Array(types.float64, 1, "C")
OUT2 = types.Array(types.float64, 2, "C")
OUT_INDEX1 = types.Array(types.intp, 1, "C")
