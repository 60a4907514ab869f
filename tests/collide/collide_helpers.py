"""Hand-written barrier fits for the collision tests (no calibration needed)."""

from __future__ import annotations

from crashlpm.models import get_model


def linear_fit(k: float, c: float = 0.0, *, mass_kg: float = 1500.0,
               speed_kmh: float = 56.0) -> dict:
    """A kelvin-linear fit file (elastic spring ``k`` N/m, damper ``c`` N s/m)."""
    return {"model": "kelvin-linear", "parameters": {"k": k, "c": c}, "mass_kg": mass_kg,
            "speed_kmh": speed_kmh}


def front_fit(*, scale: float = 1.0, rate: str | None = "cowper-symonds", segments: int = 6,
              mass_kg: float = 1500.0, speed_kmh: float = 56.0, **params) -> dict:
    """A front-structure fit file with crashlpm's typical parameters, forces times
    ``scale``, the rest given by ``params``."""
    model = get_model("front-structure", segments=segments, rate=rate)
    p = model.typical()
    for i in range(segments + 1):
        p[f"f{i}"] *= scale
    p.update(params)
    return {"model": "front-structure", "model_options": model.options(), "parameters": p,
            "mass_kg": mass_kg, "speed_kmh": speed_kmh}
