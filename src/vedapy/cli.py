"""The ``vedapy`` command line."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

__all__ = ["main"]


class _Bar:
    """tqdm progress bar adapter for tools.Progress."""

    def __init__(self, enabled: bool):
        self.enabled = enabled
        self.bar = None

    def start(self, total, description=""):
        if self.enabled:
            from tqdm import tqdm
            self.bar = tqdm(total=total, desc=description, unit="cycle", unit_scale=True,
                            file=sys.stderr, leave=False)

    def update(self, n=1):
        if self.bar is not None:
            self.bar.update(n)

    def close(self):
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def _cmd_run(args) -> int:
    import vedapy
    from .config.load import load_raw
    from .results.io import write_csv, write_netcdf
    from . import examples

    if (args.config is None) == (args.example is None):
        print("vedapy run: give a CONFIG file (TOML or a result .nc) or --example NAME", file=sys.stderr)
        return 2
    source = examples.load(args.example) if args.example else load_raw(args.config)
    bar = _Bar(not args.quiet and sys.stderr.isatty())
    try:
        ds = vedapy.run(source, overrides=args.set or (), progress=bar)
    finally:
        bar.close()
    if args.example:
        ds.attrs["example"] = args.example
    out = args.output
    if out is None and args.plot is None and args.csv is None:
        out = Path((args.example or Path(args.config).stem).replace("/", "-") + ".nc")
    if out is not None:
        write_netcdf(ds, out, ds.attrs["config"])
        print(f"wrote {out}")
    if args.csv:
        for p in write_csv(ds, args.csv):
            print(f"wrote {p}")
    if args.plot:
        _save_figure(_tool_figure(ds), args.plot)
        print(f"wrote {args.plot}")
    if args.movie:
        from .results.movie import surface_movie
        if "surface_profile" not in ds:
            print("vedapy run --movie: the result has no sample surface to animate (use "
                  "sample.model = 'attard' on a timed program)", file=sys.stderr)
            return 2
        surface_movie(ds, args.movie)
        print(f"wrote {args.movie}")
    return 0


def _tool_figure(ds):
    from .tools import TOOLS
    fig = TOOLS.get(ds.attrs["tool"]).figure(ds)
    return fig


def _save_figure(fig, path):
    from .results.atomic import atomic_path
    path = Path(path)
    with atomic_path(path, suffix=path.suffix or ".png") as tmp:
        fig.savefig(tmp, dpi=120)


def _cmd_examples(args) -> int:
    from . import examples
    if args.action == "list":
        for name in examples.names():
            print(f"{name:28s} {examples.summary(name)}")
        return 0
    if not args.name:
        print("vedapy examples show NAME", file=sys.stderr)
        return 2
    sys.stdout.write(examples.text(args.name))
    return 0


def _cmd_plot(args) -> int:
    from .results.figures import overlay_figure
    from .results.io import read_result
    datasets = [read_result(f) for f in args.files]
    variables = args.var or ["amplitude", "phase"]
    for v in variables:
        if not any(v in ds for ds in datasets):
            print(f"vedapy plot: no file has a variable {v!r}", file=sys.stderr)
            return 2
    fig = overlay_figure(datasets, [Path(f).stem for f in args.files], variables)
    out = args.output or Path(args.files[0]).with_name(Path(args.files[0]).stem + "-overlay.png")
    _save_figure(fig, out)
    print(f"wrote {out}")
    return 0


def _cmd_models(args) -> int:
    from .interactions import ADDITIVE_FORCES, MODELS
    for title, reg in (("Tip-sample models (sample.model)", MODELS),
                       ("Additive forces (tables under [sample])", ADDITIVE_FORCES)):
        print(title)
        for name in reg.names():
            m = reg.get(name)
            print(f"  {name:22s} {m.summary} ({m.reference})")
            if args.verbose or args.name == name:
                for pname, unit, default, desc in m.parameters():
                    print(f"      {pname:26s} [{unit or '-'}] default {default!r}: {desc}")
        print()
    return 0


def _cmd_fit_prony(args) -> int:
    from .config.errors import ConfigError
    from .prony import fit_prony, fit_quality, plot_fit, read_dma_csv
    from .results.atomic import atomic_path
    from .units import to_si
    data_path = Path(args.data)
    stem = data_path.with_suffix("")
    out = Path(args.output or f"{stem}-prony.toml")
    png = Path(args.plot or f"{stem}-prony.png")
    # never write over the input, nor the fragment over the figure
    for name, path in (("-o", out), ("--plot", png)):
        if path.resolve() == data_path.resolve():
            raise ConfigError(f"fit-prony: {name} {path} is the input data file; choose another name")
    if out.resolve() == png.resolve():
        raise ConfigError(f"fit-prony: -o and --plot are the same file {out}; choose two names")
    data = read_dma_csv(data_path)
    tau_min = to_si(args.tau_min, "s", name="--tau-min")
    tau_max = to_si(args.tau_max, "s", name="--tau-max")
    series = fit_prony(data, args.terms, tau_min, tau_max, nonlinear=args.nonlinear)
    q = fit_quality(data, series)
    kept = series.moduli.size
    dropped = args.terms - kept
    comment = (f"Prony series fitted by `vedapy fit-prony` to {data_path.name}, tau {tau_min:g} to "
               f"{tau_max:g} s{' (relaxation times refined)' if args.nonlinear else ''}:\n"
               f"{kept} Maxwell arms kept of {args.terms} fitted"
               + (f" ({dropped} fitted to zero and dropped)" if dropped else "") + "\n"
               f"relative deviation: storage rms {q['storage_rms']:.3g} (max {q['storage_max']:.3g}), "
               f"loss rms {q['loss_rms']:.3g} (max {q['loss_max']:.3g})\n"
               "Paste under [sample] (contact model hertz, dmt or hertz-cone) in place of its\n"
               "viscoelastic line, and leave out its youngs_modulus: E_inf is modulus_relaxed.\n"
               "The moduli are read as Young's moduli (for shear data G, E = 2 (1 + nu) G).")
    text = series.to_toml(comment)
    try:    # both files or neither
        with atomic_path(out, suffix=".toml") as tmp_out, \
                atomic_path(png, suffix=png.suffix or ".png") as tmp_png:
            tmp_out.write_text(text)
            try:
                plot_fit(data, series, tmp_png)
            except ValueError as exc:       # matplotlib: an unknown figure format
                raise ConfigError(f"fit-prony: --plot {png}: {exc}") from None
    except OSError as exc:
        raise ConfigError(f"fit-prony: cannot write {exc.filename or out}: {exc.strerror}") from None
    print(text, end="")
    print(f"kept {kept} of {args.terms} Maxwell arms"
          + (f" ({dropped} fitted to zero and dropped)" if dropped else ""))
    print(f"wrote {out}\nwrote {png}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    from . import __version__
    p = argparse.ArgumentParser(prog="vedapy", description="Virtual Environment for Dynamic AFM")
    p.add_argument("--version", action="version", version=f"vedapy {__version__}")
    sub = p.add_subparsers(dest="command", required=True)

    r = sub.add_parser("run", help="run a simulation")
    r.add_argument("config", nargs="?", help="TOML config, or a result .nc to rerun")
    r.add_argument("--example", help="run a worked example of the manual (see `vedapy examples list`)")
    r.add_argument("-o", "--output", type=Path, help="result file (.nc)")
    r.add_argument("--plot", type=Path, help="write the tool's default figure (.png)")
    r.add_argument("--csv", type=Path, help="also export CSV")
    r.add_argument("--movie", type=Path, help="movie of the sample surface (.gif or .mp4; "
                   "models that resolve the surface, e.g. attard)")
    r.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help='override a config value, e.g. --set sample.youngs_modulus="5 GPa"')
    r.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    r.set_defaults(func=_cmd_run)

    e = sub.add_parser("examples", help="list or show the worked examples")
    e.add_argument("action", choices=["list", "show"])
    e.add_argument("name", nargs="?")
    e.set_defaults(func=_cmd_examples)

    pl = sub.add_parser("plot", help="overlay results of several runs")
    pl.add_argument("files", nargs="+")
    pl.add_argument("--var", nargs="+", help="variables to plot (default amplitude phase)")
    pl.add_argument("-o", "--output", type=Path)
    pl.set_defaults(func=_cmd_plot)

    m = sub.add_parser("models", help="list the tip-sample models and their parameters")
    m.add_argument("name", nargs="?", help="show this model's parameters")
    m.add_argument("-v", "--verbose", action="store_true", help="show every model's parameters")
    m.set_defaults(func=_cmd_models)

    fp = sub.add_parser("fit-prony", help="fit DMA storage/loss moduli to a Prony series")
    fp.add_argument("data", help="CSV with columns 'frequency [Hz], storage [Pa], loss [Pa]'")
    fp.add_argument("--terms", type=int, default=7,
                    help="number of Maxwell elements fitted (default 7; at most as many as a "
                    "config's Prony series takes); those that fit to zero are dropped")
    fp.add_argument("--tau-min", default="1e-7", help="shortest relaxation time (s, or with a unit)")
    fp.add_argument("--tau-max", default="2e-3", help="longest relaxation time (s, or with a unit)")
    fp.add_argument("--nonlinear", action="store_true",
                    help="also adjust the relaxation times (within the range)")
    fp.add_argument("-o", "--output", type=Path, help="TOML fragment: the viscoelastic line of "
                    "[sample] (default DATA-prony.toml)")
    fp.add_argument("--plot", type=Path, help="figure of data and fit (default DATA-prony.png)")
    fp.set_defaults(func=_cmd_fit_prony)
    return p


def main(argv=None) -> int:
    from .config.errors import ConfigError
    from .numerics.status import SimulationError
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except KeyboardInterrupt:
        print("\nvedapy: interrupted; no result file was written", file=sys.stderr)
        return 130
    except (ConfigError, SimulationError, ValueError) as exc:
        print(f"vedapy: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
