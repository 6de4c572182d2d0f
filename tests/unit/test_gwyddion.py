"""Images out of vedapy: Gwyddion Simple Field (.gsf) and Gwyddion (.gwy) files read back,
`vedapy export` and `vedapy plot` on an image result, image figures."""
import numpy as np
import pytest
import xarray as xr

from vedapy.cli import main
from vedapy.results.dataset import variable
from vedapy.results.gwyddion import MAGIC, fields, read_gsf, write_gsf
from vedapy.results.images import image_figure, is_image
from vedapy.results.io import read_result, write_netcdf

NM = 1e-9


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt
    plt.close("all")


def image_ds(ny=5, nx=7, retrace=True):
    """An image result: 7 x 5 pixels of 2 nm x 3 nm, centred at (i + 1/2) dx, (j + 1/2) dy."""
    x = (np.arange(nx) + 0.5) * 2 * NM
    y = (np.arange(ny) + 0.5) * 3 * NM
    X, Y = np.meshgrid(x, y)
    topo = 1e-9 * np.sin(X / (4 * NM)) + 0.1 * Y
    data = {"topography": variable("topography", ("y", "x"), topo),
            "lockin_phase": variable("lockin_phase", ("y", "x"), 90 + 10 * np.cos(Y / (3 * NM))),
            "amplitude_ratio": variable("amplitude_ratio", ("y", "x"), 0.9 + 0 * X),
            "energy_medium": variable("energy_medium", ("y", "x", "mode"), (1e-19 + 0 * X)[..., None])}
    if retrace:
        data["topography_retrace"] = variable("topography", ("y", "x"), topo + 0.1 * NM)
    ds = xr.Dataset(data, coords={"x": variable("x", "x", x), "y": variable("y", "y", y),
                                  "mode": variable("mode", "mode", [1])})
    ds.attrs.update({"tool": "am-scan-basic", "title": "synthetic", "size_x_m": nx * 2 * NM,
                     "size_y_m": ny * 3 * NM})
    return ds


def test_gsf_round_trip(tmp_path):
    ds = image_ds()
    (field,) = fields(ds, ["topography"])
    path = write_gsf(tmp_path / "t.gsf", field)
    raw = path.read_bytes()
    assert raw.startswith(MAGIC)
    start = raw.index(b"\x00")
    data_at = (start // 4 + 1) * 4
    assert 1 <= data_at - start <= 4 and set(raw[start:data_at]) == {0}        # 1-4 NULs
    assert len(raw) - data_at == 4 * 5 * 7
    data, header = read_gsf(path)
    assert data.dtype == np.dtype("<f4") and data.shape == (5, 7)
    np.testing.assert_array_equal(data, ds.topography.values.astype(np.float32))
    assert header["XRes"] == "7" and header["YRes"] == "5"
    assert header["XReal"] == pytest.approx(14 * NM) and header["YReal"] == pytest.approx(15 * NM)
    assert header["XOffset"] == 0.0 and header["YOffset"] == 0.0
    assert header["XYUnits"] == "m" and header["ZUnits"] == "m" and header["Title"] == "topography"
    # the first row of the file is y = 0 (the first line scanned), as Gwyddion's top row
    np.testing.assert_array_equal(data[0], ds.topography.values[0].astype(np.float32))


def test_gsf_dimensionless_channel_and_refusals(tmp_path):
    ds = image_ds()
    (field,) = fields(ds, ["amplitude_ratio"])
    _, header = read_gsf(write_gsf(tmp_path / "r.gsf", field))
    assert header["ZUnits"] == ""
    with pytest.raises(ValueError, match="not an image"):
        fields(ds, ["energy_medium"])
    (tmp_path / "bad.gsf").write_bytes(b"Gwyddion Simple Field 1.0\nXRes = 2\nYRes = 2\n\x00" + b"\x00" * 8)
    with pytest.raises(ValueError, match="1.25 values, the header says 2 x 2"):
        read_gsf(tmp_path / "bad.gsf")
    (tmp_path / "no.gsf").write_bytes(b"hello")
    with pytest.raises(ValueError, match="not a Gwyddion Simple Field file"):
        read_gsf(tmp_path / "no.gsf")


def test_export_command_writes_gsf_gwy_and_csv(tmp_path, capsys):
    ds = image_ds()
    nc = write_netcdf(ds, tmp_path / "img.nc", 'tool = "am-scan-basic"\n')
    assert main(["export", str(nc), "--gsf", str(tmp_path / "one.gsf"), "--var", "lockin_phase"]) == 0
    data, header = read_gsf(tmp_path / "one.gsf")
    np.testing.assert_allclose(data, ds.lockin_phase.values, rtol=1e-6)
    assert header["ZUnits"] == "deg"
    # several channels: a file each, named by the channel
    assert main(["export", str(nc), "--gsf", str(tmp_path / "all.gsf"), "--csv", str(tmp_path / "all.csv")]) == 0
    out = capsys.readouterr().out
    for name in ("topography", "topography_retrace", "lockin_phase"):
        assert f"all_{name}.gsf" in out
        data, _ = read_gsf(tmp_path / f"all_{name}.gsf")
        np.testing.assert_allclose(data, ds[name].values, rtol=1e-6)
    assert (tmp_path / "all_y_x.csv").exists()
    gwyfile = pytest.importorskip("gwyfile")
    assert main(["export", str(nc), "--gwy", str(tmp_path / "img.gwy")]) == 0
    channels = gwyfile.util.get_datafields(gwyfile.load(str(tmp_path / "img.gwy")))
    assert set(channels) == {"topography", "topography_retrace", "lockin_phase"}
    topo = channels["topography"]
    np.testing.assert_array_equal(topo.data, ds.topography.values)
    assert topo.xreal == pytest.approx(14 * NM) and topo.yreal == pytest.approx(15 * NM)
    assert topo.si_unit_xy.unitstr == "m" and topo.si_unit_z.unitstr == "m"
    assert channels["lockin_phase"].si_unit_z.unitstr == "deg"


def test_export_refusals(tmp_path, capsys):
    nc = write_netcdf(image_ds(), tmp_path / "img.nc", 'tool = "am-scan-basic"\n')
    line = image_ds().isel(y=0)
    line_nc = write_netcdf(line, tmp_path / "line.nc", 'tool = "am-scan-basic"\n')
    for argv, needle in (
            (["export", str(nc)], "say what to write"),
            (["export", str(nc), "--gsf", str(tmp_path / "a.tif")], "needs the extension .gsf"),
            (["export", str(nc), "--gsf", str(tmp_path / "a.gsf"), "--var", "phase"],
             "'phase' is not an image"),
            (["export", str(line_nc), "--gsf", str(tmp_path / "a.gsf")], "holds no images"),
            (["export", str(nc), "--gsf", str(tmp_path / "a.gsf"), "--gwy", str(tmp_path / "a.gsf")],
             "needs the extension .gwy")):
        assert main(argv) == 2
        assert needle in capsys.readouterr().err, argv
    assert not list(tmp_path.glob("a*.gsf"))


def test_image_figure_and_plot_command(tmp_path, capsys):
    ds = image_ds()
    assert is_image(ds) and not is_image(ds.isel(y=0))
    fig = image_figure(ds)
    axes = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    titles = [ax.get_title() for ax in axes if ax.get_visible()]
    assert titles == ["topography: trace", "topography: retrace", "lockin_phase"]
    image = next(ax for ax in axes if ax.get_title() == "topography: trace")
    assert image.get_xlabel() == "x [nm]" and image.get_ylabel() == "y [nm]"
    left, right, bottom, top = image.images[0].get_extent()
    assert (left, right) == pytest.approx((0, 14)) and (top, bottom) == pytest.approx((0, 15))
    nc = write_netcdf(ds, tmp_path / "img.nc", 'tool = "am-scan-basic"\n')
    assert main(["plot", str(nc)]) == 0
    assert (tmp_path / "img-images.png").stat().st_size > 10000
    assert main(["plot", str(nc), str(nc)]) == 2
    assert "cannot be overlaid" in capsys.readouterr().err
    assert main(["plot", str(nc), "--var", "phase"]) == 2
    assert "'phase' is not an image" in capsys.readouterr().err
    back = read_result(nc)
    assert back.topography.dims == ("y", "x")
