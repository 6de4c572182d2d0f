"""The ``vedapy`` command line."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

__all__ = ["main"]


def _cmd_run(args) -> int:
    from . import examples
    from .api import ProgressBar, parse, run
    from .config.load import load_raw
    from .results.io import write_csv, write_netcdf
    from .results.targets import check_distinct, check_target, free_name
    from .tools import TOOLS

    if (args.config is None) == (args.example is None):
        raise UsageError("run: give a CONFIG file (TOML or a result .nc) or --example NAME")
    inputs = [] if args.config is None else [args.config]
    source = examples.load(args.example) if args.example else load_raw(args.config)
    parsed = parse(source, args.set or ())
    tool = TOOLS.get(parsed.tool)

    # every output is checked before the run (an error after an hour's run loses the hour)
    out = args.output
    note = ""
    if out is None and args.plot is None and args.csv is None and args.movie is None:
        if args.example:
            stem = args.example.replace("/", "-")
        else:
            stem = Path(args.config).stem + ("-rerun" if Path(args.config).suffix == ".nc" else "")
        wanted = Path(f"{stem}.nc")
        out = free_name(wanted, inputs, overwrite=args.overwrite)
        if out != wanted:
            note = f" ({wanted} exists and is kept; -o {wanted} or --overwrite replaces it)"
    targets = {"-o": out, "--plot": args.plot, "--csv": args.csv, "--movie": args.movie}
    kinds = {"-o": "result", "--plot": "figure", "--csv": "csv", "--movie": "movie"}
    for option, path in targets.items():
        if path is not None:
            check_target(option, path, kinds[option], inputs)
    check_distinct(targets)
    if args.movie is not None:
        _check_movie(args.movie, tool, parsed)

    bar = None if args.quiet else (ProgressBar(auto=False, file=sys.stderr, leave=False)
                                   if sys.stderr.isatty() else _notes_only(sys.stderr))
    ds = run(parsed, progress=bar, allow_long_run=args.yes)
    if _INTERRUPTED:
        # a Ctrl-C that landed where a library swallowed it (numba's compiler): the user
        # asked to stop, so nothing is written
        raise KeyboardInterrupt
    if args.example:
        ds.attrs["example"] = args.example
    if out is not None:
        write_netcdf(ds, out, ds.attrs["config"])
        print(f"wrote {out}{note}")
    if args.csv:
        for p in write_csv(ds, args.csv):
            print(f"wrote {p}")
    if args.plot:
        _save_figure(_tool_figure(ds), args.plot)
        print(f"wrote {args.plot}")
    if args.movie:
        from .results.movie import surface_movie
        surface_movie(ds, args.movie)
        print(f"wrote {args.movie}")
    return 0


def _notes_only(file):
    """The progress sink of a run whose stderr is not a terminal (a log): no bar, but the
    notes (compiling the engine, how long it took) as lines, so no minute is silent."""
    from .tools.base import Progress

    class Notes(Progress):
        def note(self, text):
            print(text, file=file, flush=True)
    return Notes()


def _cmd_sweep(args) -> int:
    from . import examples
    from .config.load import load_raw
    from .results.io import write_netcdf
    from .results.targets import check_target
    from .sweep import plan_sweep, sweep_into
    if (args.config is None) == (args.example is None):
        raise UsageError("sweep: give a CONFIG file (TOML or a result .nc) or --example NAME")
    vary = {}
    for item in args.vary or ():
        key, sep, values = item.partition("=")
        if not sep or not key.strip():
            raise UsageError(f"--vary {item!r}: expected KEY=VALUES, e.g. --vary "
                             "sample.youngs_modulus=\"1,5,10 GPa\" or --vary cantilever.Q=100:500:5")
        if key.strip() in vary:
            raise UsageError(f"--vary {key.strip()}: given twice; give its values once")
        vary[key.strip()] = values
    if not vary:
        raise UsageError("sweep: say what to vary: --vary KEY=VALUES (e.g. --vary "
                         "sample.youngs_modulus=\"1,5,10 GPa\")")
    inputs = [] if args.config is None else [args.config]
    stem = args.example.replace("/", "-") if args.example else Path(args.config).stem
    out = args.output if args.output is not None else Path(f"{stem}-sweep.zarr")
    suffix = out.suffix.lower()
    if suffix == ".nc":
        check_target("-o", out, "result", inputs)
        store = out.with_name(out.name + ".zarr")
    elif suffix == ".zarr":
        store = out
    else:
        raise UsageError(f"-o {out}: a sweep is written to a Zarr store (.zarr, a folder) or a "
                         f"NetCDF file (.nc) (got {out.suffix or 'no extension'!r})")
    _check_store_target(store, inputs)
    source = examples.load(args.example) if args.example else load_raw(args.config)
    plan = plan_sweep(source, vary, zip=args.zip or (), design=args.design, samples=args.samples,
                      seed=args.seed, overrides=args.set or (), allow_long_run=args.yes)
    progress = not args.quiet and sys.stderr.isatty()
    try:
        ds = sweep_into(plan, store, workers=args.workers, scheduler=args.scheduler, batch=args.batch,
                        retry_failed=args.retry_failed, overwrite=args.overwrite, progress=progress,
                        bar_options={"file": sys.stderr, "leave": False} if progress else None)
    except KeyboardInterrupt:
        if store.exists():
            print(f"\nvedapy: the finished runs are kept in {store}; the same command resumes the sweep",
                  file=sys.stderr)
        raise
    st = ds["run_status"].values
    done, failed = int((st == 1).sum()), int((st == 2).sum())
    print(f"{st.size} runs: {done} done, {failed} failed")
    if failed:
        for key, message in _failures(ds)[:3]:
            print(f"  failed: {key}: {message}")
        print("  (each failed run's message is in the variable run_message)")
    if suffix == ".nc":
        write_netcdf(ds, out, ds.attrs["config"], status=ds.attrs.get("status", "complete"))
        import shutil
        shutil.rmtree(store)
    print(f"wrote {out}")
    return 0


def _failures(ds) -> list:
    """(the run's coordinates, its message) of the failed runs."""
    import numpy as np
    out = []
    for pos in zip(*np.nonzero(ds["run_status"].values == 2)):
        sel = ds.isel(dict(zip(ds["run_status"].dims, pos)))
        where = ", ".join(f"{d} = {sel[d].values.item()!r}" for d in ds["run_status"].dims)
        out.append((where, str(sel["run_message"].values.item())))
    return out


def _check_store_target(store: Path, inputs) -> None:
    """A sweep's Zarr store: its folder exists and is writable; it is not an input; an
    existing one must be a sweep store (checked with the sweep's runs later)."""
    import os
    from .results.targets import OutputPathError, same_file
    from .sweep import is_sweep_store
    folder = store.parent
    if not folder.is_dir():
        raise OutputPathError(f"-o {store}: the folder {str(folder)!r} does not exist; create it first")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputPathError(f"-o {store}: cannot write in the folder {str(folder)!r} (permission denied)")
    if store.exists() and not is_sweep_store(store):
        raise OutputPathError(f"-o {store}: exists and is not a vedapy sweep store; it is kept: "
                              "choose another name")
    for source in inputs:
        if same_file(store, source):
            raise OutputPathError(f"-o {store}: is the sweep's input {str(source)!r}; choose another name")


def _check_movie(path, tool, parsed) -> None:
    """--movie: the tool records the sample surface and the model resolves it; an .mp4
    needs ffmpeg."""
    from .results.targets import OutputPathError
    from .tools import TOOLS
    params = getattr(parsed.sample, "params", None)
    if not (tool.movie and hasattr(params, "surface_profile")):
        raise OutputPathError(
            f"--movie {path}: this run has no sample surface to animate (tool {parsed.tool!r}, model "
            f"{getattr(parsed.sample, 'model', None)!r}); movies need a model that resolves the surface "
            f"(sample.model = 'attard') in one of the tools that record it: "
            f"{', '.join(n for n in TOOLS.names() if TOOLS.get(n).movie)}")
    if Path(path).suffix.lower() == ".mp4":
        from matplotlib import animation
        if not animation.writers.is_available("ffmpeg"):
            raise OutputPathError(f"--movie {path}: an .mp4 needs ffmpeg, which is not installed; "
                                  "write a .gif instead")


def _tool_figure(ds):
    from .tools import TOOLS
    fig = TOOLS.get(ds.attrs["tool"]).figure(ds)
    return fig


def _save_figure(fig, path):
    from .results.atomic import atomic_path
    path = Path(path)
    with atomic_path(path, suffix=path.suffix or ".png") as tmp:
        fig.savefig(tmp, dpi=120)


def _cmd_continue(args) -> int:
    """Continue the periodic orbits of an approach or frequency-sweep config (issue 16)."""
    from . import examples
    from .config.load import load_raw
    from .continuation.run import run_continuation
    from .results.io import write_csv, write_netcdf
    from .results.targets import check_distinct, check_target

    if (args.config is None) == (args.example is None):
        raise UsageError("continue: give a CONFIG file (TOML or a result .nc) or --example NAME")
    inputs = [] if args.config is None else [args.config]
    source = examples.load(args.example) if args.example else load_raw(args.config)
    stem = args.example.replace("/", "-") if args.example else Path(args.config).stem
    out, note = _output(args.output, Path(f"{stem}-continuation.nc"), inputs)
    targets = {"-o": out, "--plot": args.plot, "--csv": args.csv}
    kinds = {"-o": "result", "--plot": "figure", "--csv": "csv"}
    for option, path in targets.items():
        if path is not None:
            check_target(option, path, kinds[option], inputs)
    check_distinct(targets)
    on_point = None
    if not args.quiet and sys.stderr.isatty():
        def on_point(n, p):
            where = f"Z = {p * 1e9:.4f} nm" if p < 1e-3 else f"f = {p / 1e3:.5f} kHz"
            print(f"\rcontinuation: {n} orbits, {where}   ", end="", file=sys.stderr, flush=True)
    ds = run_continuation(source, args.set or (), on_point)
    if on_point is not None:
        print(file=sys.stderr)
    if _INTERRUPTED:
        raise KeyboardInterrupt
    if args.example:
        ds.attrs["example"] = args.example
    write_netcdf(ds, out, ds.attrs["config"], ds.attrs["status"])
    print(f"wrote {out}{note}: {ds.sizes['point']} orbits, folds at {ds.attrs['folds_text']}; "
          f"{ds.attrs['continuation_status']}")
    if args.csv:
        for p in write_csv(ds, args.csv):
            print(f"wrote {p}")
    if args.plot:
        from .continuation.figure import continuation_figure
        _save_figure(continuation_figure(ds), args.plot)
        print(f"wrote {args.plot}")
    return 0 if ds.attrs["status"] == "complete" else 1


def _cmd_examples(args) -> int:
    from . import examples
    if args.action == "list":
        for name in examples.names():
            print(f"{name:28s} {examples.summary(name)}")
        return 0
    if not args.name:
        raise UsageError("examples show: give an example NAME (see `vedapy examples list`)")
    sys.stdout.write(examples.text(args.name))
    return 0


def _cmd_plot(args) -> int:
    from .results.images import image_figure, is_image
    from .results.overlay import overlay_figure
    from .results.io import read_result
    from .tools import plot_defaults
    from .results.targets import check_target
    datasets = [read_result(f) for f in args.files]
    stems = [Path(f).stem for f in args.files]
    labels = stems if len(set(stems)) == len(stems) else [str(f) for f in args.files]
    datasets, labels = _runs_of_sweeps(datasets, labels)
    images = [is_image(ds) for ds in datasets]
    if any(images) and len(datasets) > 1:
        which = next(f for f, im in zip(args.files, images) if im)
        raise UsageError(f"plot: {which} holds images (on y and x), which cannot be overlaid: plot one "
                         "image result at a time (--var chooses its channels)")
    if any(images) and args.x is not None:
        raise UsageError(f"plot: {args.files[0]} holds images; --x does not apply (they are drawn on x and y)")
    default = Path(args.files[0]).with_name(Path(args.files[0]).stem + ("-images.png" if any(images)
                                                                        else "-overlay.png"))
    out, note = _output(args.output, default, args.files)
    check_target("-o", out, "figure", args.files)
    if any(images):
        fig = image_figure(datasets[0], args.var, label=labels[0])
    else:
        fig = overlay_figure(datasets, labels, args.var, args.x, defaults=plot_defaults)
    _save_figure(fig, out)
    print(f"wrote {out}{note}")
    return 0


def _runs_of_sweeps(datasets, labels):
    """A sweep's results drawn as one result per finished run (a line per sweep value)."""
    from .sweep.view import is_sweep, split_runs
    out, names = [], []
    for ds, label in zip(datasets, labels):
        if is_sweep(ds):
            runs, run_labels = split_runs(ds, label if len(datasets) > 1 else "")
            out += runs
            names += run_labels
        else:
            out.append(ds)
            names.append(label)
    return out, names


def _cmd_export(args) -> int:
    from .results.gwyddion import export_images
    from .results.images import RETRACE, image_channels, image_variables, is_image
    from .results.io import read_result, write_csv
    from .results.targets import check_distinct, check_target
    if args.gsf is None and args.gwy is None and args.csv is None:
        raise UsageError("export: say what to write: --gsf FILE.gsf or --gwy FILE.gwy (images for "
                         "Gwyddion) and/or --csv FILE.csv")
    ds = read_result(args.result)
    inputs = [args.result]
    targets = {"--gsf": args.gsf, "--gwy": args.gwy, "--csv": args.csv}
    for option, kind in (("--gsf", "gsf"), ("--gwy", "gwy"), ("--csv", "csv")):
        if targets[option] is not None:
            check_target(option, targets[option], kind, inputs)
    check_distinct(targets)
    names = []
    if args.gsf is not None or args.gwy is not None:
        if not is_image(ds):
            raise UsageError(f"export: {args.result} holds no images (a result on {', '.join(ds.dims)}); "
                             "images come from a scan with scan.lines; --csv exports any result")
        available = image_variables(ds)
        if args.var:
            bad = [v for v in args.var if v not in available]
            if bad:
                raise UsageError(f"export: {bad[0]!r} is not an image of {args.result}; its images: "
                                 f"{', '.join(available)}")
            names = list(args.var)
        else:
            names = [n for base in image_channels(ds) for n in (base, base + RETRACE) if n in available]
    elif args.var:
        raise UsageError("export: --var chooses the images of --gsf/--gwy; --csv writes every variable")
    written = []
    if args.gsf is not None:
        if len(names) > 1:      # one file a channel: each checked before any is written
            for n in names:
                check_target("--gsf", args.gsf.with_name(f"{args.gsf.stem}_{n}.gsf"), "gsf", inputs)
        written += export_images(ds, args.gsf, names, "gsf")
    if args.gwy is not None:
        written += export_images(ds, args.gwy, names, "gwy")
    if args.csv is not None:
        written += write_csv(ds, args.csv)
    for p in written:
        print(f"wrote {p}")
    return 0


def _output(given, default, inputs):
    """The output path: the one given (it may replace a file), or the default name, moved
    to the next free name if a file has it (a default never replaces a file); and a note
    saying so."""
    from .results.targets import free_name
    if given is not None:
        return Path(given), ""
    out = free_name(default, inputs)
    return out, (f" ({default} exists and is kept; -o {default} replaces it)" if out != Path(default) else "")


def _cmd_models(args) -> int:
    from .interactions import ADDITIVE_FORCES, MODELS
    from .registry import did_you_mean
    known = MODELS.names() + ADDITIVE_FORCES.names()
    if args.name is not None and args.name not in known:
        raise UsageError(f"models: unknown model {args.name!r}{did_you_mean(args.name, known)}; "
                         f"known: {', '.join(known)}")
    for title, reg in (("Tip-sample models (sample.model)", MODELS),
                       ("Additive forces (tables under [sample])", ADDITIVE_FORCES)):
        names = [n for n in reg.names() if args.name in (None, n)]
        if not names:
            continue
        print(title)
        for name in names:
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
    from .results.targets import check_distinct, check_target
    data_path = Path(args.data)
    stem = data_path.with_suffix("")
    out, note_out = _output(args.output, Path(f"{stem}-prony.toml"), [data_path])
    png, note_png = _output(args.plot, Path(f"{stem}-prony.png"), [data_path])
    # never write over the input, nor the fragment over the figure; checked before the fit
    check_target("-o", out, "toml", [data_path])
    check_target("--plot", png, "figure", [data_path])
    check_distinct({"-o": out, "--plot": png})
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
    print(f"wrote {out}{note_out}\nwrote {png}{note_png}")
    return 0


def _cmd_import_veda(args) -> int:
    """VEDA's driver.xml / run.xml as a vedapy config (or, --results, its curves as a
    result file); every output checked before anything is read or written."""
    from .results.atomic import atomic_path
    from .results.targets import check_target
    from .veda_files import import_inputs, import_results
    source = Path(args.file)
    if args.results:
        out, note = _output(args.output, source.with_name(f"{source.stem}-veda.nc"), [source])
        check_target("-o", out, "result", [source])
        from .results.io import write_netcdf
        ds = import_results(source, args.veda_tool)
        write_netcdf(ds, out, ds.attrs.get("config", ""))
        names = [n for n in ds.data_vars if not n.startswith("veda_")]
        kept = [n for n in ds.data_vars if n.startswith("veda_")]
        print(f"VEDA's {ds.attrs['veda_tool']} run as {len(ds.data_vars)} variables: {', '.join(names)}"
              + (f"; kept under VEDA's names: {', '.join(kept)}" if kept else ""))
        print(f"wrote {out}{note}")
        return 0
    out, note = _output(args.output, source.with_suffix(".toml") if source.suffix != ".toml"
                        else source.with_name(source.stem + "-vedapy.toml"), [source])
    check_target("-o", out, "toml", [source])
    imported = import_inputs(source, args.veda_tool)
    if imported.config is None:
        reasons = "; ".join(f"{n}: {r}" for n, r in imported.unmapped)
        raise UsageError(f"import-veda: {source} cannot be imported: {reasons}")
    text = imported.toml()
    try:
        with atomic_path(out, suffix=".toml") as tmp:
            tmp.write_text(text)
    except OSError as exc:
        raise UsageError(f"import-veda: cannot write {exc.filename or out}: {exc.strerror}") from None
    print(f"VEDA tool rappture/{imported.veda_tool} -> vedapy tool {imported.tool}: "
          f"{len(imported.mapped)} inputs mapped")
    if imported.unmapped:
        print(f"not mapped ({len(imported.unmapped)}, kept as comments in {out.name}):")
        for name, reason in imported.unmapped:
            print(f"  {name}: {reason}")
    if imported.defaulted:
        print(f"taken from the VEDA tool's defaults: {', '.join(imported.defaulted)}")
    print(f"wrote {out}{note}")
    return 0


def _cmd_warmup(args) -> int:
    from ._numba_cache import cache_root
    from .warmup import jobs, warmup
    if args.list:
        for name in jobs():
            print(name)
        return 0
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"warmup: --workers {args.workers}: give 1 or more processes")
    try:
        seconds = warmup(args.workers, args.only, report=lambda line: print(line, flush=True))
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    print(f"vedapy: warmup done in {seconds:.0f} s; compiled kernels are cached in {cache_root()}")
    return 0


def _cmd_gui(args) -> int:
    try:
        import panel  # noqa: F401
    except ImportError:
        raise UsageError('gui: needs the gui extra: python -m pip install "vedapy[gui]"') from None
    if args.workers < 1:
        raise UsageError(f"gui: --workers {args.workers}: give 1 or more")
    if not args.time_limit > 0:
        raise UsageError(f"gui: --time-limit {args.time_limit:g}: give a number of seconds > 0")
    from .gui import serve
    serve(port=args.port, address=args.address, show=args.show, workers=args.workers,
          time_limit=args.time_limit)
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
    r.add_argument("--overwrite", action="store_true",
                   help="let the default result name replace an existing file (a name given "
                   "with -o always does; the run's input is never replaced)")
    r.add_argument("-y", "--yes", action="store_true",
                   help="run even if the run is estimated to take more than 10 minutes or 2 GiB "
                   "(the config's simulation.allow_long_run = true)")
    r.set_defaults(func=_cmd_run)

    sw = sub.add_parser("sweep", help="a parameter study: many runs of a config with keys varied, "
                        "in parallel, into one result (resumable)")
    sw.add_argument("config", nargs="?", help="TOML config, or a result .nc (its config)")
    sw.add_argument("--example", help="start from a worked example of the manual")
    sw.add_argument("--vary", action="append", metavar="KEY=VALUES",
                    help='a key and its values: a list "1,5,10 GPa", a linear range start:stop:n '
                    '(100:500:5), a log range start:stop:n:log ("1:100:3:log GPa"); for --design '
                    'random/lhs a range start:stop (or start:stop:log). Repeat for more keys (crossed)')
    sw.add_argument("--zip", action="append", metavar="KEY1,KEY2",
                    help="varied keys that step together along one dimension (their lists of the "
                    "same length) instead of being crossed")
    sw.add_argument("--design", choices=["grid", "random", "lhs"], default="grid",
                    help="grid (lists and ranges, crossed or zipped; the default), random (uniform) "
                    "or lhs (Latin hypercube) points in the keys' ranges")
    sw.add_argument("--samples", type=int, help="number of points of a random or lhs design")
    sw.add_argument("--seed", type=int, default=0, help="seed of a random/lhs design and of the "
                    "runs' noise (default 0)")
    sw.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a value of the "
                    "base config, as for vedapy run")
    sw.add_argument("-o", "--output", type=Path, help="result: a Zarr store (.zarr, written run by "
                    "run; the same command resumes it) or a NetCDF file (.nc, written at the end from "
                    "the store OUTPUT.zarr) (default CONFIG-sweep.zarr)")
    sw.add_argument("--workers", type=int, help="local worker processes (default: all cores; 1: "
                    "serial, in this process)")
    sw.add_argument("--scheduler", metavar="ADDRESS", help="a Dask distributed scheduler, e.g. "
                    "tcp://host:8786 (pip install distributed), instead of the local pool")
    sw.add_argument("--batch", type=int, help="runs per task (default: about 2 s of runs per task)")
    sw.add_argument("--retry-failed", action="store_true", help="run again the runs recorded as failed")
    sw.add_argument("--overwrite", action="store_true", help="replace an existing store, also one "
                    "written by another sweep")
    sw.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    sw.add_argument("-y", "--yes", action="store_true", help="allow runs estimated to take more "
                    "than 10 minutes or 2 GiB each")
    sw.set_defaults(func=_cmd_sweep)

    ct = sub.add_parser("continue", help="continue the periodic orbits of an approach (or frequency "
                        "sweep) config: stable and unstable branches, folds, Floquet multipliers")
    ct.add_argument("config", nargs="?", help="TOML config of am-approach-basic/-advanced or "
                    "frequency-sweep, with an optional [continuation] section; or a result .nc")
    ct.add_argument("--example", help="continue a worked example (see `vedapy examples list`)")
    ct.add_argument("-o", "--output", type=Path, help="result file (.nc)")
    ct.add_argument("--plot", type=Path, help="figure of the branch (.png): unstable parts dashed")
    ct.add_argument("--csv", type=Path, help="also export CSV")
    ct.add_argument("--set", action="append", metavar="KEY=VALUE",
                    help='override a config value, e.g. --set continuation.end="20 nm"')
    ct.add_argument("-q", "--quiet", action="store_true", help="no progress line")
    ct.set_defaults(func=_cmd_continue)

    e = sub.add_parser("examples", help="list or show the worked examples")
    e.add_argument("action", choices=["list", "show"])
    e.add_argument("name", nargs="?")
    e.set_defaults(func=_cmd_examples)

    pl = sub.add_parser("plot", help="overlay results of several runs")
    pl.add_argument("files", nargs="+", help="result files (.nc) written by vedapy run")
    pl.add_argument("--var", nargs="+", help="variables to plot, one panel each (default: the "
                    "tool's, e.g. amplitude phase for approach curves, force "
                    "interaction_stiffness for the force viewer)")
    pl.add_argument("--x", help="draw against this variable or dimension, e.g. z, "
                    "amplitude_ratio, time, gap (default: the tool's)")
    pl.add_argument("-o", "--output", type=Path, help="figure file (default FIRST-overlay.png)")
    pl.set_defaults(func=_cmd_plot)

    x = sub.add_parser("export", help="export a result: images for Gwyddion (.gsf, .gwy), CSV")
    x.add_argument("result", help="result file (.nc) written by vedapy run")
    x.add_argument("--gsf", type=Path, help="Gwyddion Simple Field image(s): one channel as FILE.gsf, "
                   "several as FILE_<name>.gsf")
    x.add_argument("--gwy", type=Path, help="one Gwyddion file (.gwy) with every channel (needs the "
                   "package gwyfile: pip install \"vedapy[gwyddion]\")")
    x.add_argument("--csv", type=Path, help="CSV files for spreadsheets (every variable, one file per "
                   "group of dimensions)")
    x.add_argument("--var", nargs="+", help="the images to export (default: topography, "
                   "measurement_error, amplitude_error, lockin_amplitude, lockin_phase, "
                   "dissipated_energy and their retraces, those the result has)")
    x.set_defaults(func=_cmd_export)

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

    iv = sub.add_parser("import-veda", help="import a VEDA file: its inputs as a vedapy config, "
                        "or (--results) its curves as a result file")
    iv.add_argument("file", help="VEDA's driver.xml or run.xml (Rappture)")
    iv.add_argument("-o", "--output", type=Path, help="the config (.toml; default FILE.toml) or, "
                    "with --results, the result file (.nc; default FILE-veda.nc)")
    iv.add_argument("--results", action="store_true", help="read VEDA's output curves of a run.xml "
                    "into a result file (vedapy's variable names), for `vedapy plot veda.nc mine.nc`")
    iv.add_argument("--veda-tool", choices=["dac", "adac", "scanbasic", "scanning", "scan_contact",
                                            "fzcurves_new", "forceViewer", "freqsweep", "fmac",
                                            "amp_red_avg", "peakforcebasic"],
                    help="the VEDA tool that wrote the file (default: recognised from its inputs)")
    iv.set_defaults(func=_cmd_import_veda)

    w = sub.add_parser("warmup", help="compile every kernel into the cache now (after installing), "
                       "in parallel processes, so that no later run compiles")
    w.add_argument("--workers", type=int, help="processes (default and at most: the machine's cores)")
    w.add_argument("--only", nargs="+", metavar="JOB", help="only these jobs (e.g. engine, \"model dmt\", "
                   "or model for every model; see --list)")
    w.add_argument("--list", action="store_true", help="list the jobs and exit")
    w.set_defaults(func=_cmd_warmup)

    g = sub.add_parser("gui", help="the browser GUI, served on localhost (needs the gui extra)")
    g.add_argument("--port", type=int, default=5006, help="port to listen on (default 5006)")
    g.add_argument("--address", default="127.0.0.1", help="address to listen on (default 127.0.0.1: "
                   "this machine only; 0.0.0.0 opens it to the network)")
    g.add_argument("--show", action="store_true", help="open the page in the default browser")
    g.add_argument("--workers", type=int, default=1, help="simulations run at once, each in its own "
                   "process (default 1)")
    g.add_argument("--time-limit", type=float, default=900.0, help="seconds a run may take before it "
                   "is stopped (default 900)")
    g.set_defaults(func=_cmd_gui)
    return p


def _show_vedapy_warnings() -> None:
    """Print vedapy's warnings as one line ``vedapy: warning: ...`` (others as Python does)."""
    import warnings
    from .notices import VedapyWarning
    default = warnings.showwarning
    if getattr(default, "vedapy", False):
        return

    def show(message, category, filename, lineno, file=None, line=None):
        if issubclass(category, VedapyWarning):
            print(f"vedapy: warning: {message}", file=sys.stderr)
        else:
            default(message, category, filename, lineno, file, line)
    show.vedapy = True
    warnings.showwarning = show


class UsageError(ValueError):
    """A command used wrongly (the message says how to use it)."""


_INTERRUPTED = []      # set by the Ctrl-C handler (see _on_interrupt)


def _on_interrupt(signum, frame):
    """Ctrl-C: remember it, then interrupt as Python does."""
    _INTERRUPTED.append(signum)
    raise KeyboardInterrupt


def main(argv=None) -> int:
    """Run the command line; returns the exit status.

    Every failure is one line on stderr, ``vedapy: error: ...`` (status 2; 130 for
    Ctrl-C, which may come at any moment, start-up included), never a traceback; set
    VEDAPY_TRACEBACK=1 to see the traceback of an unexpected error.
    """
    import signal
    import threading
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, _on_interrupt)
    _INTERRUPTED.clear()
    try:
        args = build_parser().parse_args(argv)
        _show_vedapy_warnings()
        return args.func(args)
    except KeyboardInterrupt:
        print("\nvedapy: interrupted; no result file was written", file=sys.stderr)
        return 130
    except BrokenPipeError:      # (output piped into a command that exited, e.g. head)
        return 0
    except Exception as exc:  # noqa: BLE001 - the one place that turns failures into messages
        return _report(exc)


def _report(exc: Exception) -> int:
    """The one-line message for a failure (and its status)."""
    import os
    from .numerics.status import SimulationError
    if isinstance(exc, (ValueError, SimulationError)):       # ConfigError is a ValueError
        message = str(exc)
    elif isinstance(exc, OSError):
        where = f" {exc.filename}" if getattr(exc, "filename", None) else ""
        message = f"cannot use{where}: {exc.strerror or exc}"
    else:
        if os.environ.get("VEDAPY_TRACEBACK"):
            raise exc
        message = (f"internal error, {type(exc).__name__}: {exc} (this is a bug in vedapy: please "
                   "report it with the command; VEDAPY_TRACEBACK=1 shows where it happened)")
    print(f"vedapy: error: {message}", file=sys.stderr)
    return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
