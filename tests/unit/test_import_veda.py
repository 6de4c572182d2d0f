"""vedapy import-veda: VEDA's own files (shared/veda-reference) as vedapy configs and results.

Oracles: VEDA's decoded inputs (each folder's inputs.json: every input with its value and
whether it came from the example or the tool's default), the hand-written examples that
reproduce VEDA's runs (their parsed configs must equal the imported ones on every key the
importer writes), and VEDA's curves as CSV beside each run.xml.
"""
import json
import math
import subprocess
import sys
import warnings

import numpy as np
import pandas as pd
import pytest

from tests.conftest import REFERENCE

pytest.importorskip("defusedxml")

from vedapy import examples  # noqa: E402
from vedapy.api import parse  # noqa: E402
from vedapy.config.sample import build_sample  # noqa: E402
from vedapy.veda_files import VedaFileError, import_inputs, import_results  # noqa: E402
from vedapy.veda_files.defaults import DEFAULTS  # noqa: E402
from vedapy.veda_files.inputs import fortran_float  # noqa: E402
from vedapy.veda_files.results import read_curves  # noqa: E402

FOLDERS = sorted(p.name for p in REFERENCE.glob("*") if (p / "driver.xml").exists()) if REFERENCE.exists() else []
RUNS = ["AMAC_EX1", "AMAC_EX2", "AMAC_adv_Ex1", "AMAC_adv_Ex2", "FZ_Ex1", "ForceViewer_Ex1"]

# VEDA inputs that vedapy cannot express yet, per folder (a regression shows as a change here)
UNSUPPORTED = {"fmac", "peakforcebasic"}
EXPECTED_UNMAPPED: dict = {}     # folder -> the inputs it has that vedapy cannot express

# the examples that reproduce a VEDA folder (their Provenance comments)
PAIRS = {**{f"am-approach-basic/{i}": f"AMAC_EX{i}" for i in (1, 2, 3)},
         **{f"am-approach-advanced/{i}": f"AMAC_adv_Ex{i}" for i in range(1, 6)},
         **{f"am-scan-basic/{i}": f"AMS_Ex{i}" for i in range(1, 6)},
         "am-scan-advanced/1": "AMS_adv_Ex1", "contact-scan/1": "scancontact_ex1",
         **{f"force-distance/{i}": f"FZ_Ex{i}" for i in (1, 2, 3)},
         **{f"force-viewer/{i}": f"ForceViewer_Ex{i}" for i in (1, 2, 3)},
         "frequency-sweep/1": "FreqSweep_Ex1", "frequency-sweep/2": "FreqSweep_Ex2_E5",
         "frequency-sweep/3": "FreqSweep_Ex3_down",
         **{f"am-approach-steady-state/{i}": f"Amp_Red_Avg_Ex{e}"
            for i, e in ((1, "1A"), (2, "4"), (3, "5C"), (4, "6D"), (5, "9"), (6, "11"))}}
# where an example deliberately differs from what VEDA's file says, and why
KNOWN_DIFFERENCES = {
    # VEDA's steps per cycle in a scan: pad = ceil(numincycle f_d / f_s); 750 x 350 / 1000 =
    # 262.5 -> 263 -> 751 steps, VEDA's own Misc output; the example rounds to 750
    ("am-scan-basic/1", "noise.samples_per_cycle"),
    # 1000 x 50 / 1000 = 50 exactly, but VEDA's floating-point ceiling made it 51 (1020 steps,
    # its Misc output), which the example copies; the import computes 50 (1000)
    ("am-scan-advanced/1", "noise.samples_per_cycle"),
    # VEDA's file rounds f_2/f_1 to the nearest 1/30 (a value its GUI no longer offers), read
    # as the closest p/q with q <= 30; the example uses the default 1 decimal: both 13/2
    ("am-approach-steady-state/5", "excitation.ratio_max_denominator"),
}


def _driver(folder):
    path = REFERENCE / folder / "driver.xml"
    if not path.exists():
        pytest.skip(f"VEDA reference data not found at {path}")
    return path


def _quiet_parse(config):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return parse(config)


@pytest.mark.parametrize("folder", FOLDERS or ["AMAC_EX1"])
def test_every_driver_imports_or_says_what_cannot_be_mapped(folder):
    imp = import_inputs(_driver(folder))
    tool_def = json.loads((REFERENCE / folder / "inputs.json").read_text())["tool_definition"]
    assert tool_def == f"rappture/{imp.veda_tool}/tool.xml"        # the tool is recognised
    names = {n for n, _ in imp.unmapped}
    if imp.veda_tool in UNSUPPORTED:
        assert imp.config is None and names == {"tool"}
        assert "yet" in imp.unmapped[0][1] and imp.veda_tool in imp.unmapped[0][1]
        return
    assert names == EXPECTED_UNMAPPED.get(folder, set())
    for name, reason in imp.unmapped:       # specific: what VEDA's value is, what vedapy offers
        assert len(reason) > 40 and "vedapy" in reason
    assert imp.defaulted == []               # VEDA's GUI writes every input
    parsed = _quiet_parse(imp.config)
    assert parsed.tool == imp.tool
    text = imp.toml()
    import tomllib
    assert tomllib.loads(text) == imp.config          # the TOML is the config
    for name, _ in imp.unmapped:
        assert f"# {name}:" in text.replace("#   ", "# ")


def _dump(parsed):
    out = {}
    for name, section in parsed.sections.items():
        out[name] = section.model_dump()
        if name == "feature" and out[name].get("sample"):
            s = build_sample(out[name]["sample"], "feature.sample")
            out[name]["sample"] = {"model": s.model, **s.params.model_dump()}
    if parsed.sample is not None:
        out["sample"] = {"model": parsed.sample.model, **parsed.sample.params.model_dump(),
                         **{k: p.model_dump() for k, p in parsed.sample.additive}}
    return out


def _keys(config, prefix=""):
    """Dotted keys of a raw config, down to the tables the importer wrote."""
    for k, v in config.items():
        if k == "tool":
            continue
        if isinstance(v, dict) and k not in ("viscoelastic",):
            yield from _keys(v, f"{prefix}{k}.")
        else:
            yield f"{prefix}{k}"


def _get(d, dotted):
    for part in dotted.split("."):
        d = d[part]
    return d


def _same(a, b):
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, float) or isinstance(b, float):
        return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-30)
    return a == b


@pytest.mark.parametrize("example", sorted(PAIRS))
def test_imported_config_equals_the_hand_written_example(example):
    """Parsed values (SI, after each field's validation) agree on every key the import
    writes, to 1e-9 relative, except where the table above says why not."""
    imp = import_inputs(_driver(PAIRS[example]))
    mine, theirs = _dump(_quiet_parse(imp.config)), _dump(_quiet_parse(examples.load(example)))
    compared = 0
    for key in _keys(imp.config):
        a, b = _get(mine, key), _get(theirs, key)
        if (example, key) in KNOWN_DIFFERENCES:
            assert not _same(a, b), f"{example} {key}: the known difference is gone; drop it"
            continue
        assert _same(a, b), f"{example}: {key}: imported {a!r}, example {b!r}"
        compared += 1
    assert compared >= 8


def test_defaults_are_veda_tool_defaults():
    """Every VEDA tool default the reference runs recorded is the importer's default."""
    if not FOLDERS:
        pytest.skip("VEDA reference data not found")
    checked = 0
    for folder in FOLDERS:
        info = json.loads((REFERENCE / folder / "inputs.json").read_text())
        table = DEFAULTS[info["tool_definition"].split("/")[1]]
        for item in info["inputs"]:
            if item["source"] != "tool_default":
                continue
            parts = [p.split("(")[1].rstrip(")") for p in item["path"].split(".")[1:-1]]
            name = ".".join(parts)
            key = name if name in table else f"{name}:{item['type']}"
            if key in table:
                assert table[key] == item["value"], (folder, key)
                checked += 1
    assert checked > 500


def test_a_silent_file_takes_the_tool_defaults(tmp_path):
    """VEDA's default where the file is silent: Q = 100 and DMT in the basic approach
    tool (docs/veda-algorithms.md 6.1-6.2), and the import says it took them."""
    text = _driver("AMAC_EX1").read_text()
    for ident in ("Quality1", "fts_model"):
        start = text.index(f'id="{ident}"><current>')
        end = text.index("</current>", start) + len("</current>")
        text = text[:start] + f'id="{ident}">' + text[end:]
    path = tmp_path / "driver.xml"
    path.write_text(text)
    imp = import_inputs(path)
    assert imp.config["cantilever"]["Q"] == 100 and imp.config["sample"]["model"] == "dmt"
    assert set(imp.defaulted) == {"op.Quality1", "ts.fts_model"}
    assert "Taken from the VEDA tool's defaults" in imp.toml()


def test_values_with_units_and_fortran_numbers(tmp_path):
    text = _driver("AMAC_EX1").read_text()
    text = text.replace('id="omega1"><current>350<', 'id="omega1"><current>0.35MHz<')
    text = text.replace('id="Rtip"><current>20<', 'id="Rtip"><current>2.0E+001<')
    path = tmp_path / "driver.xml"
    path.write_text(text)
    imp = import_inputs(path)
    assert imp.config["cantilever"]["f"] == "350 kHz"
    assert imp.config["sample"]["tip_radius"] == "20 nm"
    assert fortran_float("1.234-105") == 1.234e-105
    assert fortran_float("-5.5+100") == -5.5e100
    assert fortran_float("3.4929714E+001") == 34.929714
    assert fortran_float("1.0D-03") == 1e-3
    with pytest.raises(ValueError, match="not a number"):
        fortran_float("12-3-4")


def test_fortran_exponents_in_curves(tmp_path):
    """gfortran writes 1.234-105 for 1.234E-105: such numbers are read as VEDA meant them."""
    run = tmp_path / "run.xml"
    run.write_text("<run><input><phase id='op'><number id='Z0'><current>5</current></number>"
                   "<number id='Zf'><current>-1</current></number><choice id='vel_model'><current>1"
                   "</current></choice></phase></input><output><curve id='FtsGrad'><about><label>k</label>"
                   "</about><xaxis><label>tip-sample gap</label><units>nm</units></xaxis><yaxis><label>k"
                   "</label><units>nN/nm</units></yaxis><component><xy> 1.0E+000 1.234-105\n"
                   " 2.0E+000 -2.5+100</xy></component></curve></output></run>")
    (c,) = read_curves(run)
    np.testing.assert_array_equal(c.y, [1.234e-105, -2.5e100])


@pytest.mark.parametrize("folder", RUNS)
def test_run_curves_equal_the_csv(folder):
    """Every curve of VEDA's run.xml equals its CSV (7 significant digits both), and the
    Dataset holds it under vedapy's name in SI units."""
    path = REFERENCE / folder / "run.xml"
    if not path.exists():
        pytest.skip(f"VEDA reference data not found at {path}")
    curves = {c.id: c for c in read_curves(path)}
    index = json.loads((REFERENCE / folder / "outputs_index.json").read_text())["curves"]
    assert set(curves) == set(index)
    for cid, c in curves.items():
        csv = pd.read_csv(REFERENCE / folder / "curves" / f"{cid}.csv", comment="#")
        if len(csv) == c.x.size:
            x, y = c.x, c.y
        else:           # a decimated CSV (its header says which fraction it kept)
            step = round(c.x.size / len(csv))
            x, y = c.x[::step][:len(csv)], c.y[::step][:len(csv)]
        np.testing.assert_allclose(csv["x"], x, rtol=1e-6, atol=1e-12, err_msg=cid)
        np.testing.assert_allclose(csv["y"], y, rtol=1e-6, atol=1e-12, err_msg=cid)
    ds = import_results(path)
    in_gui_units = {"amplitude": 1e9, "phase": 1, "mean_force": 1e9, "peak_force_attractive": 1e9,
                    "dissipated_energy": 1 / 1.602176634e-19, "indentation": 1e9, "contact_time": 1e6,
                    "impacts": 1, "lockin_amplitude": 1e9, "interaction_stiffness": 1}
    for name, factor in in_gui_units.items():
        if name in ds and ds[name].attrs["veda_curve"] in curves:
            cid = ds[name].attrs["veda_curve"]
            np.testing.assert_allclose(ds[name].values * factor, curves[cid].y, rtol=1e-12, err_msg=name)
    assert ds.attrs["tool"] == import_inputs(path).tool
    assert not [n for n in ds.data_vars if n.startswith("veda_") and folder != "FZ_Ex1"]


def test_results_of_the_approach_and_fz_and_force_viewer():
    """Coordinates and histories: z from the Z-distance curves, time histories in seconds
    (t/T over the drive frequency), FZ approach + retract over the time samples, the force
    viewer's force NaN at the first gap (VEDA does not evaluate it)."""
    if not (REFERENCE / "AMAC_EX1" / "run.xml").exists():
        pytest.skip("VEDA reference data not found")
    ds = import_results(REFERENCE / "AMAC_EX1" / "run.xml")
    amp = read_curves(REFERENCE / "AMAC_EX1" / "run.xml")[0]
    np.testing.assert_allclose(ds.z.values, amp.x * 1e-9)
    assert ds.force.dims == ("history", "time") and ds.history_amplitude_ratio.values[0] == 0.55
    assert ds.time.attrs["units"] == "s"
    np.testing.assert_allclose(ds.time.values[-1] * 350e3, 5, rtol=1e-3)     # 5 cycles
    fz = import_results(REFERENCE / "FZ_Ex1" / "run.xml")
    assert list(np.unique(fz.direction.values)) == ["approach", "retract"]
    k = 0.87
    static = fz.deflection.values[fz.direction.values == "approach"][-1] * k     # F = k u (5.1)
    assert static == pytest.approx(3.578e-9, rel=2e-3)
    fv = import_results(REFERENCE / "ForceViewer_Ex1" / "run.xml")
    assert np.isnan(fv.force.values[0]) and np.isfinite(fv.force.values[1:]).all()


BOMB = """<?xml version="1.0"?>
<!DOCTYPE lolz [<!ENTITY lol "lol"><!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
<!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">]>
<run><input><phase id="op"><string id="Keq1"><current>&lol3;</current></string></phase></input></run>"""
EXTERNAL = """<?xml version="1.0"?>
<!DOCTYPE run [<!ENTITY x SYSTEM "file:///etc/passwd">]>
<run><input><phase id="op"><string id="Keq1"><current>&x;</current></string></phase></input></run>"""


@pytest.mark.parametrize("text", [BOMB, EXTERNAL], ids=["billion-laughs", "external-entity"])
def test_hostile_xml_is_refused(tmp_path, text):
    path = tmp_path / "driver.xml"
    path.write_text(text)
    with pytest.raises(VedaFileError, match="refused: the file declares a DTD"):
        import_inputs(path)
    with pytest.raises(VedaFileError, match="refused"):
        import_results(path)


def test_not_veda_files(tmp_path):
    bad = tmp_path / "x.xml"
    bad.write_text("<html><body/></html>")
    with pytest.raises(VedaFileError, match="root element is <html>"):
        import_inputs(bad)
    bad.write_text("<run><input>")
    with pytest.raises(VedaFileError, match="not a readable XML file"):
        import_inputs(bad)
    with pytest.raises(VedaFileError, match="no such file"):
        import_inputs(tmp_path / "missing.xml")
    driver = _driver("AMAC_EX1")
    with pytest.raises(VedaFileError, match="no <output> section"):
        import_results(driver)


def _cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "vedapy.cli", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=120)


def test_cli_import_and_plot(tmp_path):
    """The command line: a TOML that validates, unmapped inputs printed and kept as
    comments, outputs checked before anything is read, errors as one line."""
    # VEDA's "approach to a setpoint" Z range (not in vedapy yet), written into a real file
    (tmp_path / "veda").mkdir()
    driver = tmp_path / "veda" / "driver.xml"
    driver.write_text(_driver("AMAC_adv_Ex5_x2").read_text().replace(
        '<choice id="Zrange"><current>2</current>', '<choice id="Zrange"><current>3</current>'))
    r = _cli("import-veda", driver, "-o", "mine.toml", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "op.Zrange: VEDA's Z range option 3" in r.stdout and "wrote mine.toml" in r.stdout
    text = (tmp_path / "mine.toml").read_text()
    assert "# Not mapped (1)" in text
    assert _quiet_parse(tmp_path / "mine.toml").tool == "am-approach-advanced"
    r = _cli("import-veda", driver, "-o", "mine.txt", cwd=tmp_path)
    assert r.returncode == 2 and "vedapy: error: -o mine.txt: a TOML config needs the extension .toml" in r.stderr
    r = _cli("import-veda", REFERENCE / "FMAC_Ex1" / "driver.xml", cwd=tmp_path)
    assert r.returncode == 2 and "its files are not imported yet" in r.stderr and not list(tmp_path.glob("driver*"))
    (tmp_path / "bomb.xml").write_text(BOMB)
    r = _cli("import-veda", "bomb.xml", cwd=tmp_path)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "refused" in r.stderr
    run = REFERENCE / "ForceViewer_Ex1" / "run.xml"
    if run.exists():
        r = _cli("import-veda", run, "--results", "-o", "veda.nc", cwd=tmp_path)
        assert r.returncode == 0, r.stderr
        r = _cli("plot", "veda.nc", "-o", "veda.png", cwd=tmp_path)
        assert r.returncode == 0, r.stderr
        assert (tmp_path / "veda.png").stat().st_size > 0


def test_fz_curves_share_the_time_samples():
    """The FZ tool's _A and _R curves against Z run over its time samples: their Z is ZT's
    and their force FtsT's (which is why deflection and indentation go on time)."""
    path = REFERENCE / "FZ_Ex1" / "run.xml"
    if not path.exists():
        pytest.skip("VEDA reference data not found")
    c = {x.id: x for x in read_curves(path)}
    np.testing.assert_array_equal(np.concatenate([c["DeflZ_A"].x, c["DeflZ_R"].x]), c["ZT"].y)
    np.testing.assert_array_equal(np.concatenate([c["FtsZ_A"].y, c["FtsZ_R"].y]), c["FtsT"].y)
    fz = import_results(path)
    np.testing.assert_allclose(fz.z.values, c["ZT"].y * 1e-9)


def test_imported_force_viewer_run_reproduces_veda():
    """End to end (cheap: the force viewer, no dynamics): VEDA's ForceViewer_Ex1 inputs run
    by vedapy give VEDA's force curve within 1e-3 of its peak (VEDA's 7 digits, linear
    interpolation across the DMT kink at a0)."""
    import vedapy
    imp = import_inputs(_driver("ForceViewer_Ex1"))
    ds = vedapy.run(imp.config)
    veda = import_results(REFERENCE / "ForceViewer_Ex1" / "run.xml")
    order = np.argsort(ds.gap.values)
    mine = np.interp(veda.gap.values[1:], ds.gap.values[order], ds.force.values[order])
    theirs = veda.force.values[1:]
    assert np.abs(mine - theirs).max() < 1e-3 * np.abs(theirs).max()
