"""Call a numba kernel on the hot path without numba's per-call type dispatch.

Calling a numba dispatcher types every argument (a fingerprint each), looks the types up among the
compiled signatures and then calls that signature's compiled function. The loop's two kernels take
many arguments (the SDRE law's update 21, the plant's lateral hold 16), so the dispatch is most of
the call: measured here, a 20-argument kernel that does nothing costs 0.91 µs through its dispatcher
and 0.38 µs through the compiled function itself (issue 9).

:func:`compiled_entry` gives that compiled function, for the argument types of a sample call
(numba's ``Dispatcher.compile(sig)``: loaded from numba's cache or compiled, as the first call would).
The compiled function converts each argument to its signature's type as the dispatcher's call does,
and refuses an array of another dtype, but it does not check an array's number of dimensions or its
layout: callers pass it the same buffers they bound it with (arrays they own, allocated once) and
numbers where the sample had numbers.
"""

from __future__ import annotations

import numpy as np


#: the compiled functions found, by kernel and the arguments' Python types (_type_key): numba's typeof
#: and compile() cost ≈ 0.1 ms a lookup, and a law looks its update up each time it sets it up anew
_ENTRIES: dict = {}


def compiled_entry(kernel, *sample_args):
    """``kernel``'s compiled function for the types of ``sample_args`` (nothing is called), or ``kernel``
    itself where it is not a numba dispatcher (numba missing: the plain Python function)."""
    compile_sig = getattr(kernel, "compile", None)
    if compile_sig is None or not hasattr(kernel, "py_func"):
        return kernel
    key = (kernel, tuple(map(_type_key, sample_args)))
    entry = _ENTRIES.get(key)
    if entry is None:
        from numba import typeof

        entry = _ENTRIES[key] = compile_sig(tuple(typeof(a) for a in sample_args))
    return entry


def _type_key(a):
    """What numba's type of an argument depends on: an array's dtype, dimensions, layout, alignment and
    writability (numba's ``Array(dtype, ndim, layout, readonly, aligned)``); any other value's Python type."""
    if isinstance(a, np.ndarray):
        f = a.flags
        return np.ndarray, a.dtype.str, a.ndim, f.c_contiguous, f.f_contiguous, f.aligned, f.writeable
    return type(a)
