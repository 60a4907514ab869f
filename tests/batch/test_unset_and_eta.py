"""A fit entry unsets a [defaults] key with ``key = false``; the ETA follows the observed rate."""

from __future__ import annotations

import pytest

from crashlpm.batch.manifest import parse_manifest
from crashlpm.batch.progress import Progress, observed_eta_s
from crashlpm.errors import FormatError

TWO = '''[defaults]
path = "embedded:demo"
channel = 1
model = "kelvin-piecewise"
unloading = "plastic"
predict_speeds_kmh = [40, 64]

[[fit]]
name = "one"

[[fit]]
name = "two"
model = "two-vehicle"
'''


def _cfg(manifest, name):
    return next(t.config for t in manifest.tasks if t.kind == "fit" and t.name == name)


def test_a_default_the_model_does_not_take_is_refused_without_unset():
    with pytest.raises(FormatError, match="two-vehicle' has no option 'unloading'"):
        parse_manifest(TWO, path="m.toml")


def test_key_false_unsets_a_default_for_one_entry():
    m = parse_manifest(TWO + "unloading = false\npredict_speeds_kmh = false\n", path="m.toml")
    one, two = _cfg(m, "one"), _cfg(m, "two")
    assert one["unloading"] == "plastic" and "unloading" not in two
    # the other defaults stay; the prediction of "two" is gone with its key
    assert two["channel"] == 1
    assert [t.name for t in m.tasks if t.kind == "predict"] == ["one/predict"]


def test_unset_entry_hashes_as_if_the_key_was_never_there():
    unset = parse_manifest(TWO + "unloading = false\n", path="m.toml")
    alone = parse_manifest(TWO.replace('unloading = "plastic"\n', '')
                           .replace('name = "one"\n', 'name = "one"\nunloading = "plastic"\n'),
                           path="m.toml")
    for name in ("one", "two"):
        a = next(t for t in unset.tasks if t.name == name)
        b = next(t for t in alone.tasks if t.name == name)
        assert a.config == b.config and a.config_hash == b.config_hash


def test_false_is_a_value_for_a_boolean_key():
    text = TWO.replace('unloading = "plastic"\n', 'free_line_ends = true\n') \
        .replace('model = "two-vehicle"\n', 'free_line_ends = false\n')
    m = parse_manifest(text, path="m.toml")
    assert _cfg(m, "one")["free_line_ends"] is True and _cfg(m, "two")["free_line_ends"] is False


def test_unsetting_a_required_key_is_an_error():
    with pytest.raises(FormatError, match="path is missing"):
        parse_manifest(TWO + "unloading = false\npath = false\n", path="m.toml")


# -- the ETA -------------------------------------------------------------------------------

def test_eta_of_a_steady_rate_is_exact():
    # 2 workers, tasks of 4 s, first start at t = 10: two finish every 4 s
    done = [14.0, 14.0, 18.0, 18.0, 22.0, 22.0]
    for k in range(2, 7, 2):
        eta = observed_eta_s(done[:k], first_start=10.0, remaining=20 - k)
        assert eta == pytest.approx((20 - k) / 2 * 4.0)


def test_eta_counts_from_the_first_task_start_not_the_batch_start():
    # 30 s of cluster start and test reading before the first task: not a rate
    assert observed_eta_s([31.0, 32.0], first_start=30.0, remaining=8) == pytest.approx(8.0)


def test_eta_after_a_burst_of_quick_tasks_follows_the_recent_rate():
    # ten quick tasks done in the first 2 s, then one per 4 s for 20 s
    done = [0.2 * (i + 1) for i in range(10)] + [2.0 + 4.0 * (i + 1) for i in range(5)]
    eta = observed_eta_s(done, first_start=0.0, remaining=10)
    # the latest quarter (3 tasks in 12 s) is slower than the whole run (15 in 22 s):
    # ten more at one per 4 s
    assert eta == pytest.approx(40.0)
    assert eta > 10 * 22.0 / 15


def test_eta_after_a_slow_start_uses_the_whole_run():
    # a slow first task (worker warm-up), then one per second
    done = [5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0, 12.0]
    eta = observed_eta_s(done, first_start=0.0, remaining=4)
    assert eta == pytest.approx(4 * 12.0 / 8)  # the slower, whole-run rate


def test_eta_without_data():
    assert observed_eta_s([], first_start=None, remaining=3) is None
    assert observed_eta_s([5.0], first_start=5.0, remaining=3) is None
    assert observed_eta_s([5.0], first_start=1.0, remaining=0) == 0.0


def test_progress_takes_each_task_start_from_its_worker_time():
    p = Progress(total=4, skipped=0, started=0.0)
    p.observe({"elapsed_s": 3.0}, now=13.0)  # began at 10, after 10 s of start-up
    p.done += 1
    p.observe({"elapsed_s": 3.0}, now=16.0)
    p.done += 1
    assert p.first_start == 10.0 and p.finished_at == [13.0, 16.0]
    assert observed_eta_s(p.finished_at, first_start=p.first_start,
                          remaining=p.total - p.finished) == pytest.approx(6.0)
