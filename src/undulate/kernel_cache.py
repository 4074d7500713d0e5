"""Whether numba's on-disk cache already holds a compiled kernel, and the word before a compile.

Every kernel (``*_nb.py``) is compiled on its first call with ``cache=True``: numba then
stores the machine code beside the source (``__pycache__``), or, where that folder cannot
be written (a read-only ``site-packages``), in the user's cache folder
(``~/.cache/numba``, or ``NUMBA_CACHE_DIR``).  A later process loads it in milliseconds.
The first run after installing therefore compiles what it uses; :func:`cold` says which
kernels that will be, so that a run can choose a path that needs no compile (the
self-intersection test by libigl alone, ``docs/performance.md``) and announce the
compile that remains (:func:`announce_compile`).
"""

from __future__ import annotations

import sys
from contextlib import contextmanager

from undulate.progress import write_line


def is_cached(dispatcher) -> bool:
    """Whether ``dispatcher`` (a numba ``njit`` function) needs no compile in this process.

    Parameters
    ----------
    dispatcher : numba Dispatcher
        A kernel compiled with ``cache=True``.

    Returns
    -------
    bool
        True when it is compiled in this process already, or numba's cache index holds a
        version for the current source, bytecode and machine (the key numba loads by);
        False when it will compile, or when the cache cannot be read (then a run takes
        the path that needs no compile, which is always correct).
    """
    if dispatcher.signatures:
        return True
    try:
        cache = dispatcher._cache
        index = cache._cache_file._load_index()
        codegen = dispatcher.targetctx.codegen()
        return any(cache._index_key(key[0], codegen) == key for key in index)
    except Exception:  # noqa: BLE001 - numba's internals moved: treat as cold
        return False


def cold(dispatchers) -> list:
    """The dispatchers among ``dispatchers`` that will compile (:func:`is_cached` False)."""
    return [d for d in dispatchers if not is_cached(d)]


def announce_compile(what: str, seconds: float | None, *, enabled: bool | None = None) -> None:
    """Say on stderr that ``what`` kernels compile now, once, and about how long it takes.

    Parameters
    ----------
    what : str
        The kernels, as a reader names them ("fish deformation and measure").
    seconds : float or None
        The expected compile time (s; None: not said), from the measured cold compiles of
        ``docs/performance.md`` on 2 quiet cores.
    enabled : bool, optional
        Force the line on or off; default on only when stderr is a terminal, as the
        progress lines (:mod:`undulate.progress`).
    """
    if enabled is None:
        enabled = sys.stderr.isatty()
    if enabled:
        about = f", about {seconds:.0f} s" if seconds is not None else ""
        write_line(f"compiling the {what} kernels once{about}; later runs reuse them")


#: The kernel families a run compiles, by the module that holds them: the name the
#: announcement gives and its cold compile (CPU s, docs/performance.md, "The first run"),
#: the first match in this order.
FAMILIES = {
    "undulate.mesh.intersect": ("self-intersection", 145),
    "undulate.measure.metrics_nb": ("measure", 9),
    "undulate.deform.fish.table_nb": ("fish deformation", 1),
    "undulate.deform.human.hybrid_nb": ("hybrid deformation", 10),
    "undulate.deform.human.spine_nb": ("hybrid deformation", 10),
    "undulate.deform.human": ("human deformation", 5),
    "undulate.mesh.io.stl_nb": ("STL writing", 2),
    "undulate.outputs.graphics.gltf_nb": ("glTF writing", 1),
    "undulate.bench.chain_kernel_nb": ("bench", 1),
}


def family(module: str) -> tuple[str, float | None]:
    """The announced name and the expected compile (s) of the kernels of ``module``."""
    for prefix, (name, seconds) in FAMILIES.items():
        if module == prefix or module.startswith(prefix + "."):
            return name, seconds
    return module.rsplit(".", 1)[-1], None


@contextmanager
def announcing_compiles(*, enabled: bool | None = None):
    """Within the block, say before each kernel family's first compile that it compiles.

    Parameters
    ----------
    enabled : bool, optional
        As :func:`announce_compile` (default: only when stderr is a terminal).

    Notes
    -----
    A numba listener on ``"numba:compile"``, the event numba raises only when it
    compiles (a kernel loaded from its cache raises none): a run whose kernels are all
    cached says nothing, and one that compiles says so once per family, before the
    compile starts.  Kernels a kernel calls compile inside its event and are not named.
    """
    if enabled is None:
        enabled = sys.stderr.isatty()
    if not enabled:
        yield
        return
    from numba.core import event

    said: set[str] = set()

    class Announce(event.Listener):
        depth = 0

        def on_start(self, ev):
            Announce.depth += 1
            if Announce.depth > 1:
                return
            py = getattr(ev.data.get("dispatcher"), "py_func", None)
            name, seconds = family(getattr(py, "__module__", "") or "")
            if name not in said:
                said.add(name)
                announce_compile(name, seconds, enabled=True)

        def on_end(self, ev):
            Announce.depth -= 1

    listener = Announce()
    event.register("numba:compile", listener)
    try:
        yield
    finally:
        event.unregister("numba:compile", listener)
