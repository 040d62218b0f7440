"""How hydroarm compiles with Numba: the decorators every compiled function takes.

Every Numba option the package uses is set here and nowhere else. Importing this module imports
Numba (about 0.4 s), so the modules compiled on first use (``hydro/drag_coefficient.py``'s
``cd_speed``, ``sensors/gripper.py``'s stepping loop) import it inside the function that
compiles; ``import hydroarm`` stays free of Numba (tests/test_package.py, tests/test_startup.py).

The options (:data:`OPTIONS`, both decorators):

``cache=True``
    The machine code is kept on disk (``__pycache__/*.nbi, *.nbc`` beside the source) and
    loaded by the next process instead of compiled again (seconds to minutes for the
    recursions). Numba keys a cache entry by the argument types, the CPU and the function's
    bytecode, and drops a source file's entries when that file's size or modification time
    changes, but the key holds *no option*: after changing one here, delete the ``*.nbi`` and
    ``*.nbc`` files under ``src/hydroarm`` (or touch every ``*_nb.py`` and the other compiled
    modules), or the other files' functions keep the machine code of the old options.
``nogil=True``
    The compiled code releases the GIL, so Python threads (a thread pool over scenarios, a GUI)
    run kernels side by side. Nothing in the kernels touches Python objects; it costs nothing.
``fastmath=False``
    IEEE arithmetic: no reassociation, no assumption that values are finite. The tests compare
    the kernels with closed forms and with the NumPy references to 1e-12, and NaN must
    propagate to the finiteness checks of the public API; fast-math would break both.
    (``False`` is Numba's default; it is spelled out because Numba inherits ``fastmath`` from the
    caller into callees that do not set it.)
``error_model="numpy"``
    A float division by zero gives ±inf or NaN as in NumPy instead of raising
    ``ZeroDivisionError``: no test-and-branch (and exception path) before every division in the
    hot loops; the public API checks its inputs' and its results' finiteness instead
    (``hydroarm.validation``, ``dynamics/api.py``). Numba's default is "python", and a callee
    that does not set it inherits its caller's: before this module ``cd_speed`` ran with the
    numpy model inside the kernels and with the python one when called from Python.

:data:`kernel` adds one private option:

``_nrt=False``
    No Numba runtime (NRT, reference counting): a function compiled so does not increment and
    decrement (atomically) the reference count of every array view it makes and of every array
    it passes to a call. Measured on 2026-12-21 (2-core VM shared with other work, load ≈ 2;
    seed arm; the resolved entry points, best of 9 rounds of 20 000 calls; six processes of
    each build, alternately; the other build had ``_nrt`` removed here and nothing else): the
    one-buffer ABA ``aba_packed`` in seawater with a current costs 5.5 µs per call without
    NRT against 7.0 µs with it (best of the six; medians 5.7 and 8.5 µs), the rigid ABA
    ``aba_rigid`` 3.2 µs against 4.0 µs: about a fifth of the time of a 3-joint ABA
    (benchmarks/README.md, "Measured reasons", has the history). The price: such a function
    must never allocate (``np.empty``, ``np.zeros``, ``.copy()``, ``a + b`` of arrays; a view
    ``a[i:]`` is fine) nor return an array; Numba refuses to compile one that does ("Only
    accept returning of array passed into the function as argument"). Its callers (:data:`jit`
    functions, or Python) own every array it sees, so nothing is freed early. Numba's callees
    inherit ``_nrt`` unless they set it, so every compiled function here sets its options
    explicitly through one of the two decorators. ``_nrt`` is private to Numba:
    tests/test_jit.py fails, saying what to do, if a Numba release drops it or stops honouring
    it.

:data:`views` adds ``inline="always"`` to :data:`OPTIONS`:

``inline="always"``
    Numba inlines the function into each caller (at its own IR level, before LLVM), where it
    is compiled with the caller's options. For the functions that return the named views of a
    flat buffer (``dynamics/arrays.py``'s ``arm_model``, ``arm_data``; ``spatial_nb.py``'s
    ``view1``-``view3``), called in a :data:`kernel`: there the views are made without
    reference counts (a kernel may not call a function that returns a new array; inlined,
    none is returned). Measured on 2026-12-21 (2-core VM, loaded; seed arm; best of 15
    interleaved rounds): the rigid ``rnea_rigid`` with its 34 views built in ``jit`` calls cost
    7.3 µs against today's 4.0 µs; built in a kernel, 2.3 µs against 2.4 µs.
"""

from __future__ import annotations

from typing import Any, Final

import numba

#: the options of every compiled function in hydroarm
OPTIONS: Final[dict[str, Any]] = {
    "cache": True,
    "nogil": True,
    "fastmath": False,
    "error_model": "numpy",
}
#: the options of the allocation-free kernels: OPTIONS without Numba's reference counting
KERNEL_OPTIONS: Final[dict[str, Any]] = {**OPTIONS, "_nrt": False}

#: entry points, and code that allocates or returns arrays
jit = numba.njit(**OPTIONS)
#: allocation-free kernels and helpers that return no arrays (no reference counting)
kernel = numba.njit(**KERNEL_OPTIONS)
#: the options of the functions that return views of a buffer: OPTIONS, inlined into callers
VIEW_OPTIONS: Final[dict[str, Any]] = {**OPTIONS, "inline": "always"}
#: functions that return (named tuples of) views of a flat buffer, inlined into every caller
views = numba.njit(**VIEW_OPTIONS)

__all__ = ["KERNEL_OPTIONS", "OPTIONS", "VIEW_OPTIONS", "jit", "kernel", "views"]
