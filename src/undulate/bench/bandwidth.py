"""The machine's memory bandwidth, measured in the bench's own run, and each step's floor.

A step that only reads its inputs once and writes its outputs once can take no less
than their bytes over the memory bandwidth: that is its **floor**.  The bench times
four bandwidth passes over arrays of the frame's bytes (a copy ``b = a`` and a triad
``a = b + s c``; numpy on one thread, and the same split over threads in chunks,
numpy releasing the GIL in its loops), each against the reference pass in pairs
(:mod:`undulate.bench.pairs`), and takes the fastest as the machine's bandwidth.
The bytes a pass counts are those of STREAM: a copy reads one array and writes one
(``2 N``), a triad reads two and writes one (``3 N``); the write-allocate reads of
the caches are not counted.  :func:`step_bytes` says which bytes each step counts.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

import numpy as np

#: Elements of a chunk of the chunked triad: ``s c`` is written into the output's
#: chunk and read back at once, so the chunk (256 KiB of float64) stays in the core's
#: 512 KiB L2 between the two ufunc calls and the pass moves ``3 N`` bytes, not ``5 N``.
TRIAD_CHUNK = 32_768
#: The triad's scalar.
TRIAD_SCALE = 3.0
#: Arrays each pass reads and writes, in units of the frame's bytes.
PASS_ARRAYS = {"copy": 2, "triad": 3}


def copy_pass(a: np.ndarray, b: np.ndarray) -> None:
    """``b[:] = a`` in one numpy call (the STREAM copy)."""
    np.copyto(b, a)


def triad_pass(a: np.ndarray, b: np.ndarray, c: np.ndarray, s: float = TRIAD_SCALE,
               chunk: int = TRIAD_CHUNK) -> None:
    """``a[:] = b + s c`` chunk by chunk in numpy (the STREAM triad).

    Parameters
    ----------
    a : ndarray, shape (N,)
        The output, float64.
    b, c : ndarray, shape (N,)
        The inputs, float64.
    s : float
        The scalar.
    chunk : int
        Elements per chunk (:data:`TRIAD_CHUNK`).
    """
    for i in range(0, len(a), chunk):
        out = a[i:i + chunk]
        np.multiply(c[i:i + chunk], s, out=out)
        np.add(out, b[i:i + chunk], out=out)


def triad_reference(b: np.ndarray, c: np.ndarray, s: float = TRIAD_SCALE) -> np.ndarray:
    """``b + s c`` as one numpy expression: what :func:`triad_pass` computes, chunk-free."""
    return b + s * c


def split_slices(n: int, parts: int, align: int = 512) -> list[slice]:
    """``parts`` contiguous slices covering ``range(n)``, their bounds multiples of ``align``.

    Aligned bounds (512 float64: 4 KiB, a page) keep two threads from sharing a cache
    line or a page.
    """
    parts = max(int(parts), 1)
    bounds = [min(n, (n * k // parts) // align * align) for k in range(parts)] + [n]
    return [slice(bounds[k], bounds[k + 1]) for k in range(parts)]


def threaded(fn: Callable[..., None], arrays: tuple[np.ndarray, ...], pool: ThreadPoolExecutor,
             threads: int) -> Callable[[], None]:
    """``fn`` over ``arrays`` split into ``threads`` contiguous slices run at once in ``pool``.

    Returns a call without arguments (one pass over the whole arrays).
    """
    parts = split_slices(len(arrays[0]), threads)

    def run() -> None:
        for f in [pool.submit(fn, *(x[s] for x in arrays)) for s in parts]:
            f.result()
    return run


def bandwidth_passes(frame_bytes: int, pool: ThreadPoolExecutor,
                     threads: int) -> dict[str, tuple[Callable[[], None], int]]:
    """The four bandwidth passes over float64 arrays of ``frame_bytes`` bytes each.

    Parameters
    ----------
    frame_bytes : int
        Bytes of one array: those of the frame's vertices (``V.nbytes``).
    pool : ThreadPoolExecutor
        The threads of the threaded passes.
    threads : int
        Slices of the threaded passes (the machine's CPUs).

    Returns
    -------
    dict
        ``name: (pass, bytes)``: ``copy``, ``copy_threaded``, ``triad``,
        ``triad_threaded``, each a call without arguments and the bytes it reads and
        writes (:data:`PASS_ARRAYS` times the array's bytes).
    """
    n = max(int(frame_bytes) // 8, 1)
    rng = np.random.default_rng(0)
    a, b, c = (rng.random(n) for _ in range(3))  # touched: no first-touch faults timed
    nbytes = a.nbytes
    return {
        "copy": (lambda: copy_pass(a, b), PASS_ARRAYS["copy"] * nbytes),
        "copy_threaded": (threaded(copy_pass, (a, b), pool, threads),
                          PASS_ARRAYS["copy"] * nbytes),
        "triad": (lambda: triad_pass(a, b, c), PASS_ARRAYS["triad"] * nbytes),
        "triad_threaded": (threaded(triad_pass, (a, b, c), pool, threads),
                           PASS_ARRAYS["triad"] * nbytes),
    }


def step_bytes(read: tuple = (), written: tuple = ()) -> dict:
    """The bytes a step must read and write at least: each input once, each output once.

    Parameters
    ----------
    read, written : tuple of ndarray or int
        The arrays (or byte counts) the step reads and writes.

    Returns
    -------
    dict
        ``read``, ``written`` and ``total`` bytes.
    """
    def size(xs):
        return sum(int(x) if isinstance(x, (int, np.integer)) else int(x.nbytes) for x in xs)
    r, w = size(read), size(written)
    return {"read": r, "written": w, "total": r + w}


def floor_ratio(over_reference: float | None, reference_s: float, bandwidth_over_reference: float,
                bandwidth_bytes: int, swimmer_reference_s: float, nbytes: int) -> float | None:
    """A step's time over its floor, from ratios taken in pairs.

    ``step / floor = (step / ref) · (ref / ref_sw) · (ref_sw / bw) · (bw_bytes / bytes)``:
    the step's paired ratio to its body's reference pass, that pass over the swimmer's
    (1 for the swimmer's steps), the bandwidth pass's paired ratio to the swimmer's
    reference pass, and the bytes.  The floor is ``bytes`` at the bandwidth pass's rate.
    """
    if over_reference is None or not bandwidth_over_reference or not nbytes:
        return None
    return float(over_reference * (reference_s / swimmer_reference_s)
                 / bandwidth_over_reference * (bandwidth_bytes / nbytes))
