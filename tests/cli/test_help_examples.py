"""Every command's help ends with examples that its own parser accepts, and the
model options list every model there is."""

from __future__ import annotations

import shlex

import pytest

from crashlpm.cli.main import COMMANDS, build_parser

#: the fit command's help is laid out with its option groups
WITH_EXAMPLES = sorted(set(COMMANDS) - {"fit"})


def _sub(name):
    parser = build_parser()
    action = next(a for a in parser._actions if a.dest == "command")
    return parser, action.choices[name]


@pytest.mark.parametrize("name", WITH_EXAMPLES)
def test_help_ends_with_examples_the_parser_accepts(name):
    parser, sub = _sub(name)
    text = sub.format_help().rstrip()
    head, _, block = text.rpartition("\nexamples:\n")
    assert head, f"{name}: no examples at the end of its help"
    lines = block.splitlines()
    assert 1 <= len(lines) <= 2
    for line in lines:
        assert line.startswith(f"  $ crashlpm {name}"), line
        args = parser.parse_args(shlex.split(line.strip()[2:])[1:])   # a usage error exits
        assert args.command == name


def test_simulate_lists_every_model_and_modal_says_it_is_double_smd_only():
    import re

    from crashlpm.models import MODELS

    def named(help_text):
        return {m for m in MODELS if re.search(rf"(?<![\w-]){re.escape(m)}(?![\w-])", help_text)}

    _, sim = _sub("simulate")
    model = next(a for a in sim._actions if a.dest == "model")
    assert named(model.help) == set(MODELS)
    _, modal = _sub("modal")
    model = next(a for a in modal._actions if a.dest == "model")
    assert named(model.help) == {"double-smd"}
    assert "Only double-smd is linear" in " ".join(modal.format_help().split())
