"""The quick form of ``make formal``: the stream contract of the four cheaper cores, the
rate of the two time-shared ones and the sideband of three proven (k-induction,
tanspace/formal.py), and a
proof that must fail does (a latency one cycle shorter than fig2's). ``make formal``
proves every task of every core; LONG=1 runs all of that here too (about two minutes
more on two cores)."""

import os
from dataclasses import replace

import pytest

from tanspace.formal import NOT_CLOSING, TASKS, depth_for, run_proof
from tanspace.model.spec import DEFAULT
from tanspace.registry import CORES, DESIGNS

LONG = os.environ.get("LONG") == "1"
QUICK = [
    ("fig2", "contract"),
    ("fig2", "rate"),
    ("fig2_ii2", "contract"),
    ("fig2_ii2", "rate"),
    ("pipe", "contract"),
    ("robust_u", "contract"),
    ("fig2", "sideband"),
    ("fig2_ii2", "sideband"),
    ("pipe", "sideband"),
]
PROOFS = [(c, t) for c in CORES for t in TASKS if (c, t) not in NOT_CLOSING] if LONG else QUICK


@pytest.mark.parametrize(("core", "task"), PROOFS)
def test_stream_contract_proven(core, task):
    d = DESIGNS[core]
    p = run_proof(d, DEFAULT, task, depth_for(task, d))
    assert p.status == "PASS", f"{core} {task}: {p.status}: {p.detail} (log {p.log})"


def test_fig2_latency_proven_and_tight():
    """fig2's latency (the registry's 8 cycles) is proven, and 7 is refuted."""
    d = DESIGNS["fig2"]
    assert run_proof(d, DEFAULT, "latency", depth_for("latency", d)).status == "PASS"
    short = replace(d, latency=d.latency - 1)
    p = run_proof(short, DEFAULT, "latency", depth_for("latency", short))
    assert p.status == "FAIL", f"a latency of {short.latency} was not refuted: {p.status} {p.detail}"
