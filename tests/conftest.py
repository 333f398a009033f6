"""Shared test settings: property tests are seeded, so a run is the same on every machine.

``make test`` runs the suite on two pytest workers (``-n 2``), one per core of the machines it is
aimed at. Each worker, and every command it starts, keeps its numerical libraries to one thread:
torch and OpenMP otherwise take every core in each worker, and two workers' threads then spin
against each other (one run so, beside a benchmark: the retraining test took 553 s, not 142 s).
"""

import os

for _name in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

from hypothesis import settings  # noqa: E402

settings.register_profile("seeded", derandomize=True, deadline=None, print_blob=True)
settings.load_profile("seeded")
