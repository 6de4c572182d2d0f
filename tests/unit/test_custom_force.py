"""Custom force laws: a Python function and a table reproduce a built-in model; bad
laws give clear errors."""
from __future__ import annotations

import copy
import math

import numpy as np
import pytest

import vedapy
from vedapy.config.errors import ConfigError
from vedapy.examples.forces import A0, HR6, K_HERTZ as K
from vedapy.examples.forces import dmt as dmt_by_hand     # manual eq. 8 written out
from vedapy.interactions.dmt import dmt_force, DMTParams


def _point(sample, z="25 nm", cycles=100):
    cfg = copy.deepcopy(dict(vedapy.examples.load("am-approach-basic/1")))
    cfg["tool"] = "single-point"
    cfg.pop("approach")
    cfg.pop("output", None)
    cfg["simulation"].pop("points")          # (single-point records point.cycles)
    cfg["point"] = {"z": z, "cycles": cycles}
    cfg["sample"] = sample
    return cfg


@pytest.fixture(scope="module")
def reference():
    return vedapy.run(_point(dict(vedapy.examples.load("am-approach-basic/1")["sample"])))


def test_the_by_hand_law_is_the_packaged_dmt():
    p = DMTParams(tip_radius="20 nm", youngs_modulus="1.2 GPa", hamaker="7.1e-20 J",
                  intermolecular_distance="0.164 nm").pack()
    for d in (1e-9, 0.3e-9, 0.1e-9, -0.5e-9):
        b = 0 if d > A0 else 1
        assert dmt_by_hand(d, 0.0) == pytest.approx(dmt_force(b, d, 0.0, np.zeros(0), p), rel=1e-12)


def test_python_function_reproduces_the_builtin_model(reference, tmp_path):
    """Declared switching gap a0: amplitude, phase, peak force, indentation and contact
    time equal the built-in DMT run's (measured 3e-6 nm, 3e-6 deg)."""
    f = tmp_path / "forces.py"
    f.write_text("import math\n"
                 f"A0, HR6, K = {A0!r}, {HR6!r}, {K!r}\n"
                 "def dmt(gap, rate):\n"
                 "    if gap > A0:\n"
                 "        return -HR6 / (gap * gap)\n"
                 "    d = A0 - gap\n"
                 "    return -HR6 / (A0 * A0) + K * d * math.sqrt(d)\n")
    ds = vedapy.run(_point({"model": "custom", "force": f"{f}:dmt", "switching_gaps": ["0.164 nm"]}))
    assert abs(float(ds.amplitude - reference.amplitude)) < 1e-5 * 1e-9
    assert abs(float(ds.phase - reference.phase)) < 1e-4
    assert float(ds.peak_force_repulsive) == pytest.approx(float(reference.peak_force_repulsive), rel=1e-5)
    assert float(ds.indentation) == pytest.approx(float(reference.indentation), rel=1e-5)
    assert float(ds.contact_time) == pytest.approx(float(reference.contact_time), rel=1e-5)


def test_function_object_from_python(reference):
    ds = vedapy.run(_point({"model": "custom", "force": dmt_by_hand, "switching_gaps": [A0 * 1e9]}))
    assert abs(float(ds.amplitude - reference.amplitude)) < 1e-5 * 1e-9


def test_table_reproduces_the_builtin_model(reference, tmp_path):
    """The DMT law tabulated every 0.002 nm (PCHIP between points, the switching gap at
    a0 a table point): amplitude within 1e-4 nm, phase within 1e-3 deg."""
    gaps = np.concatenate([np.arange(-3.0, 0.164, 0.002), [0.164], np.arange(0.166, 40.0, 0.002)])
    rows = "\n".join(f"{float(g)!r},{dmt_by_hand(float(g) * 1e-9, 0.0) * 1e9!r}" for g in gaps)
    t = tmp_path / "dmt.csv"
    t.write_text("gap [nm],force [nN]\n" + rows + "\n")
    ds = vedapy.run(_point({"model": "custom-table", "table": str(t), "switching_gaps": ["0.164 nm"]}))
    assert abs(float(ds.amplitude - reference.amplitude)) < 1e-4 * 1e-9
    assert abs(float(ds.phase - reference.phase)) < 1e-3


def not_finite(gap, rate):
    return -1e-9 * math.sqrt(gap)      # NaN inside the sample


def not_numba(gap, rate):
    return {"a": gap}["a"] + object().__hash__()


@pytest.mark.parametrize("force, message", [
    (not_finite, "returns nan at gap = -5 nm"),
    (not_numba, "cannot be compiled by numba"),
    ("nofile.py:f", "no file nofile.py"),
    ("math:nothing", "has no function 'nothing'"),
    ("just-a-name", "expected 'file.py:function'"),
])
def test_bad_function_gives_a_clear_error(force, message):
    with pytest.raises(ConfigError) as exc:
        vedapy.run(_point({"model": "custom", "force": force}))
    assert message in str(exc.value)


@pytest.mark.parametrize("text, message", [
    ("gap [nm],force [nN]\n1,2\n", "at least 2 rows"),
    ("gap [nm],force [nN]\n1,2\n0.5,3\n", "gaps must increase"),
    ("gap [nm],value [nN]\n1,2\n2,3\n", "must name the columns gap and force"),
])
def test_bad_table_gives_a_clear_error(tmp_path, text, message):
    t = tmp_path / "t.csv"
    t.write_text(text)
    with pytest.raises(ConfigError) as exc:
        vedapy.run(_point({"model": "custom-table", "table": str(t)}))
    assert message in str(exc.value)
