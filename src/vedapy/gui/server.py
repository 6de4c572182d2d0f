"""``vedapy gui``: the app served on localhost, a fresh app (and its own runs) per browser tab."""
from __future__ import annotations

import errno
import sys

__all__ = ["serve", "page"]

TITLE = "vedapy: Virtual Environment for Dynamic AFM"


def page(runner):
    """The page of one browser session: the app in a template, its jobs forgotten when
    the tab closes."""
    import panel as pn
    from .session import VedapyApp
    pn.extension("codeeditor")
    app = VedapyApp(runner=runner)
    pn.state.on_session_destroyed(lambda context: runner.forget(app.session))
    header = pn.pane.HTML(f"<h2 style='margin:0;color:white;font-weight:400'>{TITLE}</h2>",
                          styles={"background": "#1f5f8b", "padding": "12px 20px"},
                          sizing_mode="stretch_width", margin=0)
    return pn.Column(header, app.view(), sizing_mode="stretch_width", margin=0,
                     styles={"max-width": "1800px"})


def serve(port: int = 5006, address: str = "127.0.0.1", *, show: bool = False, workers: int = 1,
          time_limit: float = 900.0, max_jobs: int = 8, max_per_session: int = 2) -> None:
    """Serve the GUI until interrupted (Ctrl-C), printing its URL.

    Listens on `address` (localhost by default: only this machine can reach it); the
    simulations run in `workers` worker processes, at most `max_jobs` queued or running
    (`max_per_session` per browser tab), each stopped after `time_limit` seconds.
    """
    import panel as pn
    from .jobs import shared_runner
    host = "localhost" if address in ("127.0.0.1", "localhost", "::1") else address
    origins = [f"localhost:{port}", f"127.0.0.1:{port}"] + ([f"{address}:{port}"] if host == address else [])
    runners = []
    # the port is taken first (a port in use is an error before any worker starts)
    try:
        server = pn.serve({"/": lambda: page(runners[0])}, port=port, address=address, show=show,
                          start=False, websocket_origin=origins, title=TITLE, threaded=False,
                          websocket_max_message_size=200 * 2**20)
    except OSError as exc:
        if exc.errno == errno.EADDRINUSE:
            raise ValueError(f"gui: port {port} is in use (another vedapy gui?); choose another "
                             "with --port") from None
        raise ValueError(f"gui: cannot listen on {address}:{port}: {exc.strerror or exc}") from None
    runner = shared_runner(workers=workers, time_limit=time_limit, max_jobs=max_jobs,
                           max_per_session=max_per_session, start_workers=True)
    runners.append(runner)
    print(f"vedapy gui: serving on http://{host}:{port}/ (Ctrl-C stops)", flush=True)
    try:
        server.start()
        server.io_loop.start()
    except KeyboardInterrupt:
        print("vedapy gui: stopped", file=sys.stderr)
    finally:
        runner.shutdown()
