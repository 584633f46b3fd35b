"""Test-suite settings: one BLAS thread.

The products in this package are small (100 x 100) and the suite shares a 2-core machine, where
OpenBLAS's own threads make every product many times slower.  Subprocesses started by tests
(executors, the kill test, the examples) inherit the environment variable.
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

from threadpoolctl import threadpool_limits  # noqa: E402

_BLAS_LIMIT = threadpool_limits(limits=1)
