"""The browser GUI (Panel): ``vedapy gui`` serves it on localhost; ``vedapy.gui.app()``
shows it in a Jupyter notebook. Needs the ``gui`` extra (``pip install "vedapy[gui]"``).

It uses the public API only (``vedapy.run``, ``vedapy.parse``, ``vedapy.examples``,
the result writers and figures); its forms are generated from the config schemas.
"""
from __future__ import annotations

__all__ = ["app", "serve"]


def app(example: str = "am-approach-basic/1"):
    """The GUI as a Panel layout: displayed inline by Jupyter (the last expression of a
    cell), its runs in worker processes of this kernel. Unlike the served page, a config
    here may name files of this machine (custom forces, height-map files)."""
    import panel as pn
    pn.extension("codeeditor")
    from .session import VedapyApp
    return VedapyApp(example, files_allowed=True).view()


def serve(*args, **kwargs):
    """Serve the GUI on localhost (see server.serve)."""
    from .server import serve as _serve
    return _serve(*args, **kwargs)
