"""One BLAS thread for the process: OpenBLAS takes a thread limit from the main thread only, so
the entry point takes it there, and the pool's and a worker's BLAS calls then use one thread."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

CODE = """
import threading
import scipy.linalg.cython_blas
from threadpoolctl import threadpool_info
from mocap_studio.kernels.blas_threads import one_blas_thread_for_the_process
from mocap_studio.kernels.parallel import submit

def counts():
    return sorted({i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"})

taken = []
worker = threading.Thread(target=lambda: taken.append(one_blas_thread_for_the_process()))
worker.start(); worker.join()
print(taken[0], one_blas_thread_for_the_process())
seen = []
worker = threading.Thread(target=lambda: seen.append(counts()))
worker.start(); worker.join()
print(counts(), submit(counts).result(), seen[0])
"""


@pytest.mark.slow
def test_the_limit_taken_on_the_main_thread_holds_on_every_thread():
    proc = subprocess.run([sys.executable, "-c", CODE], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    refused, taken = proc.stdout.splitlines()[0].split()
    assert (refused, taken) == ("False", "True")  # not from a worker thread; from the main thread
    assert proc.stdout.splitlines()[1] == "[1] [1] [1]"


@pytest.mark.slow
def test_the_entry_point_takes_it_for_commands_that_average(tmp_path):
    def blas_threads_after(command: str) -> str:
        code = (
            f"from mocap_studio.cli.main import main; main({command!r}.split() + [{str(tmp_path / 'none')!r}]);"
            "import scipy.linalg.cython_blas; from threadpoolctl import threadpool_info;"
            "print(sorted({i['num_threads'] for i in threadpool_info() if i['user_api'] == 'blas'}))"
        )
        proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr
        return proc.stdout.strip().splitlines()[-1]

    assert blas_threads_after("evaluate") == "[1]"  # fails on the missing report, after taking it
    if (os.cpu_count() or 1) > 1:  # one core: BLAS has one thread anyway
        assert blas_threads_after("info") != "[1]"  # a command that never averages starts without it
