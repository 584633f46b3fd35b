"""How much of a result is round-off: the same runs under another BLAS kernel.

A matrix product's last bits depend on the BLAS kernel that computes it, which OpenBLAS picks
by the CPU: the same run on another machine differs from the first tick at round-off.  On
most draws the IDRNN's learning loop damps such a difference; on some it grows until the run
ends elsewhere.  :func:`run_with_kernel` runs jobs in fresh worker processes whose OpenBLAS
uses another kernel (``OPENBLAS_CORETYPE``, read when the library loads), so a table can say
how many of its draws change side of a threshold with the last bits.

Examples
--------
>>> kernel = blas_kernel()  # 'Haswell' on an AVX2 x86-64 machine; None if not OpenBLAS
>>> other_kernel() in (None, "Sandybridge", "ARMV8") and other_kernel() != kernel
True
"""

from __future__ import annotations

import os
import platform
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context

#: A kernel every CPU of the architecture runs (AVX for x86-64), other than the usual native one.
GENERIC_KERNEL = {"x86_64": "Sandybridge", "AMD64": "Sandybridge", "aarch64": "ARMV8"}


def blas_kernel() -> str | None:
    """The kernel of the OpenBLAS numpy uses (threadpoolctl), or ``None`` for another BLAS."""
    import numpy  # noqa: F401  (loads the BLAS threadpoolctl reports)
    from threadpoolctl import threadpool_info

    return next((i.get("architecture") for i in threadpool_info()
                 if i.get("internal_api") == "openblas"), None)


def other_kernel() -> str | None:
    """:data:`GENERIC_KERNEL` of this machine where it differs from :func:`blas_kernel`; else
    ``None`` (not OpenBLAS, an unknown architecture, or already the generic kernel)."""
    native, generic = blas_kernel(), GENERIC_KERNEL.get(platform.machine())
    return generic if native and generic and generic.lower() != native.lower() else None


def run_with_kernel(fn: Callable, args: Sequence, kernel: str, jobs: int = 2) -> list | None:
    """``[fn(a) for a in args]`` in ``jobs`` fresh processes whose OpenBLAS uses ``kernel``;
    ``None`` where the workers' OpenBLAS does not take it (checked in a worker first).

    ``fn`` must be picklable (a module-level function); its processes are spawned, so they
    load numpy anew with ``OPENBLAS_CORETYPE = kernel`` in their environment.
    """
    before = os.environ.get("OPENBLAS_CORETYPE")
    os.environ["OPENBLAS_CORETYPE"] = kernel
    try:
        with ProcessPoolExecutor(max(1, jobs), mp_context=get_context("spawn")) as pool:
            if (pool.submit(blas_kernel).result() or "").lower() != kernel.lower():
                return None
            return list(pool.map(fn, args, chunksize=1))
    finally:
        if before is None:
            del os.environ["OPENBLAS_CORETYPE"]
        else:
            os.environ["OPENBLAS_CORETYPE"] = before


if __name__ == "__main__":
    from studies.command import library_help

    library_help(__doc__, "studies.roundoff")
