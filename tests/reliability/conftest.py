"""Hypothesis profile of the reliability suites: fixed seed, 200 examples.

The profile ``crashlpm-reliability`` (derandomize=True, database=None,
deadline=None, max_examples=200) is loaded while the test modules of this
folder are collected, so every ``@given`` test here that does not say
otherwise runs 200 examples from a fixed seed, in CI and on every machine
alike; the previous profile is restored afterwards, so tests elsewhere keep
their own settings.

``CRASHLPM_HOSTILE_TALLY=PATH`` writes, at the end of the session, how many
cases of each class of hostile input the suites tried and what happened
(``hostile_tally.py``): the numbers of docs/reliability.md.
"""

from __future__ import annotations

import os

import pytest
from hypothesis import HealthCheck, settings

PROFILE = "crashlpm-reliability"

settings.register_profile(
    PROFILE,
    derandomize=True,
    database=None,
    deadline=None,
    max_examples=200,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)


@pytest.hookimpl(wrapper=True)
def pytest_make_collect_report(collector):
    """Collect (import) this folder's modules under the reliability profile."""
    if not isinstance(collector, pytest.Module):
        return (yield)
    before = settings._current_profile or "default"
    settings.load_profile(PROFILE)
    try:
        return (yield)
    finally:
        settings.load_profile(before)


def pytest_sessionfinish(session):
    path = os.environ.get("CRASHLPM_HOSTILE_TALLY")
    if path:
        from hostile_tally import dump

        dump(path)
