"""Shared helpers of the Python tests."""
import contextlib
import ctypes

import pytest


# ---- OpenMP thread count of this process (helpers of test_dynamics.py) ----------------
# The module's column loops use OpenMP; on a small, shared machine the many tiny parallel
# regions of a small scene cost more than they gain (a busy core stalls the barrier), so the
# long small-scene runs set one thread. Results do not depend on the thread count
# (test_dynamics.py::test_bits_do_not_depend_on_thread_count), only the wall time does.

def _libgomp():
    try:
        return ctypes.CDLL("libgomp.so.1")  # the runtime _mesolith is linked with (already loaded)
    except OSError:  # pragma: no cover - another OpenMP runtime: leave the thread count alone
        return None


@contextlib.contextmanager
def omp_threads(n):
    """Within the block, OpenMP parallel regions started from this thread use n threads."""
    gomp = _libgomp()
    if gomp is None:  # pragma: no cover
        yield
        return
    before = gomp.omp_get_max_threads()
    gomp.omp_set_num_threads(int(n))
    try:
        yield
    finally:
        gomp.omp_set_num_threads(before)


@pytest.fixture
def single_thread():
    """Runs the test with one OpenMP thread (restored afterwards)."""
    with omp_threads(1):
        yield
