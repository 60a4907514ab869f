"""The synthetic crash test that ships inside crashlpm.

``embedded:demo`` is a full frontal impact of a 1500 kg car into a rigid
wall at 56 km/h with a belted 75 kg occupant, made by a reference model
richer than the lumped models crashlpm fits (two masses, elasto-plastic
crush, engine strike, belt slack; see ``tools/make_demo_test.py``), with
sensor noise, ringing, bias and 20 ms of pre-trigger at 10 kHz. The demo
and the tests run on it with no data on disk.
"""

from __future__ import annotations

import json
from importlib import resources

import numpy as np

from ..units import G, kmh_to_mps
from .test import Channel, ChannelInfo, CrashTest, Vehicle

__all__ = ["DEMO_PATH", "load_demo", "is_embedded"]

#: the path string that names the embedded test everywhere a path is taken
DEMO_PATH = "embedded:demo"


def is_embedded(path) -> bool:
    """Whether ``path`` names the embedded test."""
    return str(path).strip().lower() in (DEMO_PATH, "demo", "@demo")


def _files():
    return resources.files("crashlpm") / "data"


def load_demo() -> CrashTest:
    """The embedded synthetic test as a :class:`CrashTest` (SI units)."""
    base = _files()
    meta = json.loads((base / "demo_test.json").read_text(encoding="ascii"))
    with (base / "demo_test.csv").open("r", encoding="ascii") as fh:
        raw = np.loadtxt(fh, delimiter=",", skiprows=1)
    time = raw[:, 0]
    dt = float(np.median(np.diff(time)))
    infos = []
    for key, ch in sorted(meta["channels"].items(), key=lambda kv: int(kv[0])):
        infos.append(
            ChannelInfo(
                number=int(key),
                name=ch["name"],
                quantity="acceleration",
                unit="m/s2",
                source_unit="g",
                vehicle=1,
                location=ch["location"],
                axis="XG",
                sensor="AC",
                position=ch["position"],
                file=f"{DEMO_PATH}#{key}",
                n_samples=int(time.size),
                dt_s=dt,
                status="synthetic",
            )
        )

    def loader(info: ChannelInfo) -> Channel:
        return Channel(info=info, time=time, values=raw[:, info.number] * G)

    return CrashTest(
        source=DEMO_PATH,
        format="embedded",
        test_id=meta["test_id"],
        title=meta["title"],
        test_type=meta["test_type"],
        closing_speed_mps=kmh_to_mps(meta["speed_kmh"]),
        vehicles=(
            Vehicle(number=1, mass_kg=float(meta["mass_kg"]),
                    speed_mps=kmh_to_mps(meta["speed_kmh"]),
                    description="synthetic 1500 kg car (reference model)"),
        ),
        channels=tuple(infos),
        metadata={
            "occupant_mass_kg": meta["occupant_mass_kg"],
            "reference": meta["reference"],
            "generator": meta["generator"],
        },
        _loader=loader,
    )
