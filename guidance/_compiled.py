"""Call a numba kernel on the hot path without numba's per-call type dispatch.

Calling a numba dispatcher types every argument (a fingerprint each), looks the types up among the
compiled signatures and then calls that signature's compiled function. The loop's two kernels take
many arguments (the SDRE law's update 20, the plant's lateral hold 17), so the dispatch is most of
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


def compiled_entry(kernel, *sample_args):
    """``kernel``'s compiled function for the types of ``sample_args`` (nothing is called), or ``kernel``
    itself where it is not a numba dispatcher (numba missing: the plain Python function)."""
    compile_sig = getattr(kernel, "compile", None)
    if compile_sig is None or not hasattr(kernel, "py_func"):
        return kernel
    from numba import typeof

    return compile_sig(tuple(typeof(a) for a in sample_args))
