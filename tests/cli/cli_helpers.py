"""Helpers of the command-line tests: write an input file, run a command in-process."""

from __future__ import annotations

import json

from crashlpm.cli.main import main


def write_input(tmp_path, name, obj) -> str:
    """``obj`` (text, or JSON of anything else) written to ``tmp_path/name``; its path."""
    p = tmp_path / name
    p.write_text(obj if isinstance(obj, str) else json.dumps(obj), encoding="utf-8")
    return str(p)


def run_cli(capsys, argv):
    """``crashlpm ARGV`` in-process: exit code, stdout, stderr."""
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err
