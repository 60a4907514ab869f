"""The first compilation of a crashlpm kernel says so on a terminal, once; nothing else does."""

from __future__ import annotations

import os
import pty
import subprocess
import sys

import pytest

from crashlpm._compile_notice import MESSAGE

PROBE = """
import types
from numba import njit
import crashlpm._compile_notice as notice
notice.install()
ours = types.ModuleType("crashlpm._probe")
exec("def f(x):\\n    return x + 1\\ndef g(x):\\n    return x * 2", ours.__dict__)
theirs = types.ModuleType("elsewhere")
exec("def h(x):\\n    return x - 1", theirs.__dict__)
njit(theirs.h)(1.0)          # not crashlpm's: no word
njit(ours.f)(1.0)            # crashlpm's, compiled: the line
njit(ours.f)(2)              # a second compilation: no second line
njit(ours.g)(1.0)
print("done", flush=True)
"""


def _run(tmp_path, *, terminal: bool) -> str:
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    if not terminal:
        proc = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True,
                              env=env, timeout=300, check=True)
        assert proc.stdout.strip() == "done"
        return proc.stderr
    master, slave = pty.openpty()
    try:
        proc = subprocess.run([sys.executable, "-c", PROBE], stdout=subprocess.PIPE,
                              stderr=slave, text=True, env=env, timeout=300, check=True)
        os.close(slave)
        slave = -1
        chunks = []
        while True:
            try:
                data = os.read(master, 4096)
            except OSError:   # the terminal's other end is closed: all read
                break
            if not data:
                break
            chunks.append(data)
    finally:
        if slave >= 0:
            os.close(slave)
        os.close(master)
    assert proc.stdout.strip() == "done"
    return b"".join(chunks).decode()


def test_a_terminal_is_told_once_when_a_kernel_compiles(tmp_path):
    err = _run(tmp_path, terminal=True)
    assert err.replace("\r\n", "\n") == MESSAGE + "\n"


def test_a_pipe_is_told_nothing(tmp_path):
    assert _run(tmp_path, terminal=False) == ""


@pytest.mark.parametrize("module", ["crashlpm.models.engine", "crashlpm.models.engine_sdof",
                                    "crashlpm.models.engine_chain"])
def test_the_engines_install_the_notice(module):
    code = (f"import {module}, crashlpm._compile_notice as n; "
            "print(n._state['installed'])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120, check=True).stdout
    assert out.strip() == "True"
