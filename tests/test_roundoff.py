import os

import pytest

from ideomotor_ctrl.experiments import roundoff

other = roundoff.other_kernel()
needs_openblas = pytest.mark.skipif(other is None, reason="numpy's BLAS takes no other kernel")


@needs_openblas
def test_the_workers_run_with_the_kernel_asked_for_and_the_parent_is_left_as_it_was():
    before = os.environ.get("OPENBLAS_CORETYPE")
    assert roundoff.run_with_kernel(os.getenv, ["OPENBLAS_CORETYPE"] * 2, other, jobs=1) == [
        other, other]
    assert os.environ.get("OPENBLAS_CORETYPE") == before
    assert roundoff.blas_kernel() != other


@needs_openblas
def test_a_kernel_openblas_does_not_take_gives_none_rather_than_the_native_kernel():
    assert roundoff.run_with_kernel(os.getenv, ["HOME"], "NoSuchKernel", jobs=1) is None
