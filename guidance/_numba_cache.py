"""Keep numba's on-disk cache honest across files.

numba caches a compiled function keyed on its *own* source file; a function that calls compiled
code from another module keeps its cached machine code when only that other module changes (numba's
documented limitation), so an edit of, say, :mod:`guidance._sdre_kernel` would leave
:mod:`guidance._path_kernel`'s cached update running the old Riccati step. :func:`drop_stale` is
called by each kernel module before it defines its functions: it stores a digest of the sources the
module's compiled code depends on next to the cache and, when they changed, deletes that module's
cache entries so numba compiles them again. It looks after the in-tree ``__pycache__`` (where a
checkout's cache lives and edits happen); elsewhere (``NUMBA_CACHE_DIR``, an installed copy) it does
nothing.
"""

from __future__ import annotations

import contextlib
import hashlib
from pathlib import Path


def drop_stale(module_file: str, *dependency_files: str) -> bool:
    """Delete the numba cache of ``module_file`` if the sources it depends on changed; True if it did."""
    here = Path(module_file)
    cache = here.parent / "__pycache__"
    digest = hashlib.sha256()
    for f in dependency_files:
        digest.update(Path(f).read_bytes())
    stamp = cache / f"{here.stem}.deps"
    new = digest.hexdigest()
    with contextlib.suppress(OSError):
        if stamp.read_text() == new:
            return False
    dropped = False
    with contextlib.suppress(OSError):
        for p in cache.glob(f"{here.stem}.*.nb[ic]"):
            p.unlink()
            dropped = True
        cache.mkdir(exist_ok=True)
        stamp.write_text(new)
    return dropped
