"""Claims checked by worker processes as they arrive, so that `make derive` checks the claims
of a section while the next sections are derived.

The workers are forked when `Workers` is made (before the derivation: a small process to
copy), or started from a fresh server process when JAX is loaded (its threads make a fork
unsafe; e.g. in a test process that ran the diffrax benchmark's tests), and take claims in
the order they are submitted, each as soon as one is free. A claim
crosses pickled and is rebuilt unevaluated (`claims.loads`), so the worker checks the very
expression trees the parent made; it is checked from an empty SymPy cache (`check_fresh`)
and its `Result` comes back the same way, without the claim but with its forms printed
(`report.derivation.with_texts`: writing the outputs then prints nothing). Without that
start method (or with one process) claims are checked in this process as they are submitted.
"""

from __future__ import annotations

import dataclasses
import multiprocessing
import os
import pickle
import zlib
from multiprocessing.pool import AsyncResult

import sympy as sp

from trackslip_gen.claims import Claim, Result, check, fork_safe, loads
from trackslip_gen.factoring import flint_factoring
from trackslip_gen.report.derivation import with_texts

NICE = 10  # the workers' niceness increment


def check_fresh(claim: Claim) -> Result:
    """``check`` from an empty SymPy cache and a random generator seeded by the claim's id:
    the form of a result can depend on what SymPy has cached (seen: a residual factored or
    expanded after other claims), and its path on a factorisation's random points
    (``paper._seeded``), so neither may depend on which claims were checked before it,
    nor in which process. Multivariate factorisations are FLINT's (`factoring`)."""
    sp.core.cache.clear_cache()
    sp.core.random.seed(zlib.crc32(claim.id.encode()))
    with flint_factoring():
        return check(claim)


def _checked(claim: Claim) -> Result:
    """`check_fresh`, with the result's forms printed (`with_texts`)."""
    return with_texts(check_fresh(claim))


def _check_pickled(data: bytes) -> bytes:
    return pickle.dumps(dataclasses.replace(_checked(loads(data)), claim=None))


class Workers:
    """Check claims in ``processes`` worker processes (module docstring); a context manager
    that ends the workers on leaving."""

    def __init__(self, processes: int) -> None:
        start = "fork" if fork_safe() else "forkserver"
        self.pool = None
        if processes > 1 and start in multiprocessing.get_all_start_methods():
            # niced: the parent's derivation, which makes the claims, keeps its core
            self.pool = multiprocessing.get_context(start).Pool(processes, os.nice, (NICE,))
        self.submitted: list[tuple[Claim, AsyncResult | Result]] = []

    def __enter__(self) -> Workers:
        return self

    def __exit__(self, kind: type | None, *exc: object) -> None:
        if self.pool is not None:
            if kind is None:
                self.pool.close()  # the workers end on their own once the queue is done
            else:
                self.pool.terminate()
            self.pool.join()

    def submit(self, claim: Claim) -> None:
        """Queue ``claim`` for the next free worker (or check it now, without workers)."""
        if self.pool is None:
            self.submitted.append((claim, _checked(claim)))
        else:
            self.submitted.append((claim, self.pool.apply_async(_check_pickled,
                                                                (pickle.dumps(claim),))))

    def results(self) -> dict[str, Result]:
        """Every submitted claim's result, by claim id, once all are checked."""
        return {claim.id: (pending if isinstance(pending, Result)
                           else dataclasses.replace(loads(pending.get()), claim=claim))
                for claim, pending in self.submitted}
