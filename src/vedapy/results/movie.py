"""Movies of the sample surface under the tip (Attard's model, manual IV B 8): the
deformed surface u(r) and the paraboloidal tip at each sample of a result that holds
``surface_profile`` (the force viewer's timed programs), as an animated GIF (Pillow) or
an MP4 (ffmpeg, if installed), written atomically."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .atomic import atomic_path

__all__ = ["surface_movie"]


def surface_movie(ds, path, *, frames: int = 150, fps: int = 20, tip_radius: float | None = None,
                  history: int = 0) -> Path:
    """Write the movie of ``ds.surface_profile`` to ``path`` (.gif or .mp4).

    Parameters
    ----------
    ds : xarray.Dataset
        A result with ``surface_profile`` (time, radius), ``gap`` and ``force``.
    frames, fps
        Number of frames (evenly spaced samples) and frames per second.
    tip_radius
        R [m] of the drawn tip (default: the result's ``tip_radius_m`` attribute).
    history
        Which time history, in a result with several (dimension ``history``:
        am-approach-steady-state's).
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib import animation

    if "surface_profile" not in ds:
        raise ValueError("the result has no surface_profile: movies need a model that resolves "
                         "the sample surface (sample.model = 'attard') on a timed program")
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"movie {path}: use a .gif or .mp4 file name")
    if "history" in ds.surface_profile.dims:
        ds = ds.isel(history=history)
    if tip_radius is None:
        tip_radius = float(ds.attrs["tip_radius_m"])
    dim = ds.surface_profile.dims[0]
    idx = np.unique(np.linspace(0, ds.sizes[dim] - 1, frames).round().astype(int))
    r = ds.radius.values * 1e9
    rr = np.concatenate([-r[::-1], r])
    prof = ds.surface_profile.values * 1e9
    gap = ds.gap.values * 1e9
    t = ds[dim].values
    lo = min(prof.min(), gap.min()) - 1.0
    hi = min(gap.max(), 10.0) + 2.0
    fig, ax = plt.subplots(figsize=(6, 3.6))
    (surf,) = ax.plot([], [], color="tab:brown", lw=1.5, label="sample surface")
    (tip,) = ax.plot([], [], color="0.2", lw=1.5, label="tip")
    text = ax.text(0.02, 0.95, "", transform=ax.transAxes, fontsize=8, va="top")
    ax.set_xlim(rr[0], rr[-1])
    ax.set_ylim(lo, hi)
    ax.set_xlabel("radial position [nm]", fontsize=8)
    ax.set_ylabel("height above the undeformed surface [nm]", fontsize=8)
    ax.legend(fontsize=7, loc="upper right")
    ax.tick_params(labelsize=7)
    R = tip_radius * 1e9

    def draw(j):
        i = idx[j]
        surf.set_data(rr, np.concatenate([prof[i][::-1], prof[i]]))
        tip.set_data(rr, gap[i] + rr**2 / (2 * R))
        unit = "ms" if t[-1] > 1e-3 else "us"
        scale = 1e3 if unit == "ms" else 1e6
        text.set_text(f"t = {t[i] * scale:.3f} {unit}   gap = {gap[i]:.2f} nm   "
                      f"F = {float(ds.force.values[i]) * 1e9:.3f} nN")
        return surf, tip, text

    anim = animation.FuncAnimation(fig, draw, frames=len(idx), blit=True)
    writer = animation.PillowWriter(fps=fps) if suffix == ".gif" else animation.FFMpegWriter(fps=fps)
    try:
        with atomic_path(path, suffix=suffix) as tmp:
            anim.save(tmp, writer=writer)
    finally:
        plt.close(fig)
    return path
