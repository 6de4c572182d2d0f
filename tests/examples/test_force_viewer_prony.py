"""force-viewer/2 (manual III H 2): a single tap on polypropylene (7-term Prony series)
at 10 us and 0.1 us, against VEDA's own runs (veda-reference/ForceViewer_Ex2 and
ForceViewer_Ex2_t0.1us): the force history, the release before the tip leaves the
undeformed surface, and the dissipated energy."""
import re

import numpy as np
import pytest

import vedapy
from tests.conftest import REFERENCE, veda_curve

EV = 1.602176634e-19
RUNS = {"10 us": "ForceViewer_Ex2", "0.1 us": "ForceViewer_Ex2_t0.1us"}


@pytest.fixture(scope="module", params=sorted(RUNS))
def tap(request):
    cfg = vedapy.examples.load("force-viewer/2")
    cfg["motion"]["duration"] = request.param
    return RUNS[request.param], vedapy.run(cfg)


def test_example_file():
    text = vedapy.examples.text("force-viewer/2")
    assert text.startswith("# force-viewer/2: ") and "Provenance" in text.splitlines()[1]
    cfg = vedapy.parse(vedapy.examples.load("force-viewer/2"))
    ve = cfg.sample.params.viscoelastic
    assert ve.model == "prony" and len(ve.moduli) == 7 and ve.relaxation_times[-1] == pytest.approx(1e-7)


def test_force_history_matches_veda(tap):
    """Measured: 0.09 % (10 us) and 0.07 % (0.1 us) of the peak force at worst; the
    contact ends at the same sample (VEDA's 1000 samples)."""
    folder, ds = tap
    t, f_veda = veda_curve(folder, "FtsTime")            # s, nN
    f = np.interp(t, ds.time.values, ds.force.values * 1e9)
    assert np.abs(f - f_veda).max() < 3e-3 * f_veda.max()
    end = t[np.nonzero(f_veda > 0)[0][-1]]
    assert abs(float(ds.time[ds.force > 0][-1]) - end) <= 1.01 * (t[1] - t[0])


def test_sample_relaxes_behind_the_tip(tap):
    """The contact ends while the tip is still below the undeformed surface, the force
    is never attractive, and the faster tap meets a stiffer sample."""
    _, ds = tap
    last = ds.force.values > 0
    assert float(ds.gap[last][-1]) < 0.0 and float(ds.force.min()) >= 0.0
    peak = float(ds.peak_force_repulsive)
    assert (peak > 18e-9) if ds.attrs["duration_s"] < 1e-6 else (13e-9 < peak < 15e-9)


def test_dissipated_energy_matches_veda(tap):
    folder, ds = tap
    path = REFERENCE / folder / "output_string_VirialDiss.txt"
    if not path.exists():
        pytest.skip(f"VEDA reference data not found at {path}")
    want = float(re.search(r"Dissipation:\s*([-\d.eE+]+)", path.read_text()).group(1))
    assert float(ds.dissipated_energy) / EV == pytest.approx(want, rel=2e-3)
