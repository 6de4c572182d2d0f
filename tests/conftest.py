"""Shared test helpers: locating VEDA's reference data (../shared/veda-reference)."""
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

REPO = Path(__file__).resolve().parents[1]
REFERENCE = REPO.parent / "shared" / "veda-reference"


def veda_curve(folder: str, name: str):
    """(x, y) of one of VEDA's output curves, in its CSV units (nm, nN, deg, us, eV)."""
    path = REFERENCE / folder / "curves" / f"{name}.csv"
    if not path.exists():
        pytest.skip(f"VEDA reference data not found at {path}")
    d = pd.read_csv(path, comment="#")
    return d["x"].to_numpy(), d["y"].to_numpy()


def veda_json(folder: str, name: str):
    """A JSON file of VEDA's reference data (key numbers, step responses)."""
    import json
    path = REFERENCE / folder / name
    if not path.exists():
        pytest.skip(f"VEDA reference data not found at {path}")
    return json.loads(path.read_text())


def interp_on(x_new, x, y):
    """Linear interpolation that accepts decreasing x."""
    order = np.argsort(x)
    return np.interp(x_new, np.asarray(x)[order], np.asarray(y)[order])


def example_config(name: str, **sections) -> dict:
    """A worked example's config with some sections' keys changed (``approach={...}``)."""
    import vedapy
    cfg = vedapy.examples.load(name)
    for sec, values in sections.items():
        cfg.setdefault(sec, {}).update(values)
    return cfg


def run_example(name: str, **sections):
    """Run a worked example with some sections' keys changed (see example_config)."""
    import vedapy
    return vedapy.run(example_config(name, **sections))
