"""PNG plots of a result file and of a study summary (matplotlib, Agg backend).

``plot_result``: per distributed component the envelope (min and max over time) of the
displacement and of the tension along xi, one figure of every body's responses over time, the
natural frequencies when ``/modes`` is present (and the mode shapes along each rope and beam
against ``x`` [m] with the bodies' participation, when ``/modes`` has them: ``sdsm modes -o``),
and the resonance map of a ``/frequency_map``
(each tracked mode's frequency against the position, the excitation bands shaded, the crossings
marked). ``plot_summary``: a metric against one
parameter (a line per value of nothing else) or against two (a colour map on the grid of the
two, or a scatter when the values do not form a grid).
"""
from __future__ import annotations

import math
import os
import re
from pathlib import Path
from typing import Optional

import numpy as np

from sdsm.errors import SdsmError
from sdsm.output.atomic import Artefact, atomic_path, file_mode, head


class PlotError(SdsmError):
    """A plot cannot be made as asked (unknown column, not a result file; exit code 2)."""

    exit_code = 2


def _pyplot():
    try:
        import matplotlib
    except ImportError:
        raise SdsmError("plotting needs matplotlib: pip install 'sdsm[plot]'") from None
    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _safe(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_\-]+", "_", text).strip("_")


PNG = Artefact("plot", lambda path: head(path).startswith(b"\x89PNG")
               and b"Software\x00sdsm" in head(path))
"""A PNG sdsm wrote (its ``Software`` text chunk says sdsm)."""


def _save(fig, path: Path) -> Path:
    """Save ``fig`` as PNG through :func:`sdsm.output.atomic.atomic_path` (replacing only a
    plot of sdsm)."""
    import sdsm

    try:
        with atomic_path(path, file_mode(), artefact=PNG) as tmp, open(tmp, "wb") as fh:
            fig.savefig(fh, dpi=100, format="png",
                        metadata={"Software": f"sdsm {sdsm.__version__}"})
    except OSError as exc:
        from sdsm.errors import OutputError

        raise OutputError(f"cannot write {path}: {exc.strerror or exc}") from None
    finally:
        import matplotlib.pyplot as plt

        plt.close(fig)
    return path


def plot_file(source: str | os.PathLike, *, x: Optional[str] = None, y: Optional[str] = None,
              metric: Optional[str] = None, directory: Optional[str | os.PathLike] = None
              ) -> list[Path]:
    """Plot a result (.h5) or a summary (summary.csv / summary.h5); returns the PNGs written."""
    source = Path(source)
    if not source.is_file():
        raise PlotError(f"{source}: no such file")
    out = Path(directory) if directory is not None else source.parent
    if directory is not None:
        _make_directory(out)
    if not out.is_dir():
        raise PlotError(f"{out}: no such directory")
    if source.suffix.lower() == ".csv":
        return [plot_summary(source, x=x, y=y, metric=metric, directory=out)]
    import h5py

    try:
        with h5py.File(source, "r") as f:
            is_summary = "metrics" in f and "index" in f
    except OSError:
        raise PlotError(f"{source}: not an HDF5 file (expected a result .h5 or a summary "
                        ".csv/.h5)") from None
    if is_summary:
        return [plot_summary(source, x=x, y=y, metric=metric, directory=out)]
    if x or y or metric:
        raise PlotError(f"{source}: --x, --y and --metric are for summaries, this is a result")
    return plot_result(source, directory=out)


# --------------------------------------------------------------------------- results
def plot_result(path: Path, *, directory: Path) -> list[Path]:
    import h5py

    from sdsm.output.fields import field_envelope, has_field

    plt = _pyplot()
    written = []
    stem = path.stem
    with h5py.File(path, "r") as f:
        if "time" not in f and "modes" not in f and "frequency_map" not in f:
            raise PlotError(f"{path}: not an sdsm result (no /time, /modes or /frequency_map)")
        name = f.attrs.get("case_name", stem)
        for comp, g in (f["components"].items() if "components" in f else []):
            xi = g["xi"][:]
            fig, axes = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
            for ax, key, label in ((axes[0], "displacement", "displacement [m]"),
                                   (axes[1], "tension", "tension [N]")):
                if not has_field(g, key):
                    ax.set_visible(False)
                    continue
                lo, hi = field_envelope(path, comp, key)  # stored or reconstructed
                ax.fill_between(xi, lo, hi, alpha=0.35, label="envelope (min..max over time)")
                ax.plot(xi, lo, lw=1)
                ax.plot(xi, hi, lw=1)
                ax.set_xlabel("xi = x / l(t) [-]")
                ax.set_ylabel(label)
                ax.grid(True, alpha=0.3)
                ax.legend(loc="best", fontsize=8)
            fig.suptitle(f"{name}: {comp} ({g.attrs.get('direction', '')})")
            written.append(_save(fig, directory / f"{stem}_{_safe(comp)}.png"))
        if "bodies" in f and len(f["bodies"]):
            series = [(f"{b}.{d}", f["bodies"][b][d]) for b in f["bodies"]
                      for d in f["bodies"][b]]
            t = f["time"][:]
            fig, axes = plt.subplots(len(series), 3, figsize=(12, 2.8 * len(series)),
                                     squeeze=False, constrained_layout=True)
            for row, (label, g) in zip(axes, series):
                for ax, key, unit in zip(row, ("displacement", "velocity", "acceleration"),
                                         ("m", "m/s", "m/s^2")):
                    ax.plot(t, g[key][:], lw=1)
                    ax.set_title(f"{label} {key}", fontsize=9)
                    ax.set_xlabel("t [s]")
                    ax.set_ylabel(f"[{unit}]")
                    ax.grid(True, alpha=0.3)
            fig.suptitle(f"{name}: bodies")
            written.append(_save(fig, directory / f"{stem}_bodies.png"))
        if "modes" in f:
            freq = f["modes/frequency"][:]
            fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
            k = np.arange(1, freq.size + 1)
            ax.bar(k, freq)
            for kk, fr in zip(k, freq):
                ax.annotate(f"{fr:.3g}", (kk, fr), ha="center", va="bottom", fontsize=8)
            ax.set_xlabel("mode")
            ax.set_ylabel("frequency [Hz]")
            ax.set_title(f"{name}: natural frequencies at t = {f['modes'].attrs['time']:g} s")
            written.append(_save(fig, directory / f"{stem}_modes.png"))
            if "fields" in f["modes"] or "bodies" in f["modes"]:
                written.append(_plot_mode_shapes(plt, f["modes"], name,
                                                 directory / f"{stem}_mode_shapes.png"))
        if "frequency_map" in f:
            written.append(_plot_frequency_map(plt, f["frequency_map"], name,
                                               directory / f"{stem}_frequency_map.png"))
    if not written:
        raise PlotError(f"{path}: nothing to plot")
    return written


def _plot_frequency_map(plt, g, name, target: Path) -> Path:
    """The resonance map: each tracked mode's frequency against the position (else the time),
    the excitation bands shaded, the crossings marked (the ascending frequencies when the file
    has no tracks)."""
    tracks = g.get("tracks")
    if "position" in g and _text(g["position"].attrs.get("position_name")) != "none":
        x, xlabel = g["position"][:], f"{_text(g['position'].attrs.get('position_name'))} [m]"
    else:
        x, xlabel = g["time"][:], "t [s]"
    fig, ax = plt.subplots(figsize=(8, 5), constrained_layout=True)
    if tracks is not None:
        freq = tracks["frequency"][:]
        labels = [_text(v) for v in tracks.attrs.get("labels", [])]
    else:
        freq, labels = g["frequency"][:], []
    for k in range(freq.shape[1]):
        ax.plot(x, freq[:, k], lw=1.5,
                label=labels[k] if k < len(labels) else f"f{k + 1}")
    crossings = g.get("crossings")
    if crossings is not None:
        band = float(crossings.attrs.get("band", 0.0))
        for f0 in np.atleast_1d(crossings.attrs.get("excitation_hz", [])):
            ax.axhspan(f0 * (1.0 - band), f0 * (1.0 + band), color="tab:red", alpha=0.15)
            ax.axhline(f0, color="tab:red", lw=0.8, ls="--")
    if crossings is not None and crossings["excitation"].shape[0]:
        ax.plot(crossings["position"][:] if xlabel != "t [s]" else crossings["time"][:],
                crossings["frequency"][:], "o", color="tab:red", mfc="none", ms=8,
                label="crossings")
    positive = freq[freq > 0.0]
    if positive.size and positive.max() > 20.0 * positive.min():
        ax.set_yscale("log")  # rope frequencies fall as 1/l over a long trip
    ax.set_xlabel(xlabel)
    ax.set_ylabel("frequency [Hz]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(f"{name}: resonance map ({_text(g.attrs.get('transport'))} transport)")
    return _save(fig, target)


def _make_directory(out: Path) -> None:
    """Create the output directory ``out`` (and its parents) when it does not exist."""
    if out.exists():
        return
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise PlotError(f"{out}: cannot create directory ({exc.strerror or exc})") from None


def _mode_scale(g) -> np.ndarray:
    """Per mode the largest displacement [m] over every rope, beam and body translation: what
    :func:`_plot_mode_shapes` divides by, so the shapes of one mode keep their relative sizes."""
    count = g["frequency"].shape[0]
    largest = np.zeros(count)
    for c in (g["fields"].values() if "fields" in g else ()):
        w = c["displacement"][()] + 1j * c["displacement_imaginary"][()]
        largest = np.maximum(largest, np.abs(w).max(axis=1, initial=0.0))
    for b in (g["bodies"].values() if "bodies" in g else ()):
        for key in b:
            if key.endswith("_imaginary") or _text(b[key].attrs.get("units")) != "m":
                continue
            largest = np.maximum(largest, np.abs(b[key][()] + 1j * b[f"{key}_imaginary"][()]))
    return np.where(largest > 0.0, largest, 1.0)


def _plot_mode_shapes(plt, g, name, target: Path) -> Path:
    """The physical mode shapes of ``/modes``: one panel per rope and beam with each mode's
    displacement against ``x`` [m], divided by the mode's largest displacement over all
    components and body translations (:func:`_mode_scale`), labelled with its frequency
    (a travelling wave: the real part solid, the imaginary part dashed), and a bar chart of
    each mode's kinetic-energy share in every body coordinate."""
    freq = g["frequency"][:]
    count = freq.size
    scale = _mode_scale(g)
    comps = list(g["fields"].items()) if "fields" in g else []
    holders = [_text(v) for v in g["holder"][:]] if "holder" in g else []
    body_cols = [k for k, h in enumerate(holders) if h not in dict(comps)]
    panels = len(comps) + (1 if body_cols else 0)
    if panels == 0:
        raise PlotError(f"{name}: /modes has no rope, beam or body shapes to plot")
    fig, axes = plt.subplots(panels, 1, figsize=(9, 3.2 * panels), squeeze=False,
                             constrained_layout=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, (comp, c) in zip(axes[:, 0], comps):
        x = c["x"][:]
        real, imag = c["displacement"][()], c["displacement_imaginary"][()]
        for k in range(count):
            colour = colours[k % len(colours)]
            ax.plot(x, real[k] / scale[k], color=colour, lw=1.5,
                    label=f"mode {k + 1}: {freq[k]:.4g} Hz")
            if np.abs(imag[k]).max(initial=0.0) > 1e-9 * scale[k]:
                ax.plot(x, imag[k] / scale[k], color=colour, lw=1.0, ls="--")
        ax.axhline(0.0, color="0.5", lw=0.6)
        ax.set_xlim(x[0], x[-1])
        ax.set_xlabel(f"x along {comp} [m] (0: start, {float(c.attrs.get('length', x[-1])):g} "
                      "m: end)")
        ax.set_ylabel(f"{_text(c.attrs.get('direction', ''))} displacement / max [-]")
        ax.set_title(f"{comp} ({_text(c.attrs.get('type', ''))}); dashed: imaginary part "
                     "(travelling wave)" if np.abs(imag).max(initial=0.0) > 0.0 else
                     f"{comp} ({_text(c.attrs.get('type', ''))})", fontsize=10)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    if body_cols:
        ax = axes[-1, 0]
        share = g["energy_share"][()]
        width = 0.8 / len(body_cols)
        k = np.arange(1, count + 1)
        for j, col in enumerate(body_cols):
            ax.bar(k - 0.4 + width * (j + 0.5), share[:, col], width, label=holders[col])
        ax.set_xticks(k, [f"{kk}\n{fr:.3g} Hz" for kk, fr in zip(k, freq)])
        ax.set_ylim(0.0, 1.0)
        ax.set_xlabel("mode (frequency [Hz])")
        ax.set_ylabel("kinetic energy share [-]")
        ax.set_title("body participation: share of each mode's kinetic energy", fontsize=10)
        ax.grid(True, axis="y", alpha=0.3)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    fig.suptitle(f"{name}: mode shapes at t = {float(g.attrs['time']):g} s "
                 f"({_text(g.attrs.get('transport', ''))} transport)")
    return _save(fig, target)


def _text(value) -> str:
    return value.decode("utf-8") if isinstance(value, bytes) else str(value)


# --------------------------------------------------------------------------- summaries
def _summary_columns(path: Path) -> tuple[dict[str, np.ndarray], list[str], dict[str, str]]:
    """Columns (done rows only), their names, and their units (summary.h5 only; a CSV has
    none)."""
    if path.suffix.lower() == ".csv":
        import csv

        with open(path, encoding="utf-8", newline="") as fh:
            rows = list(csv.DictReader(fh))
            header = list(rows[0]) if rows else []
        rows = [r for r in rows if r.get("status") == "done"]
        if "status" not in header or "exit_code" not in header:
            raise PlotError(f"{path}: not an sdsm summary (no status and exit_code columns)")
        inner = header[header.index("status") + 1:header.index("exit_code")]

        def number(v):
            try:
                return float(v)
            except ValueError:
                return math.nan

        cols = {c: np.array([number(r[c]) for r in rows]) for c in inner}
        return cols, inner, {}
    import h5py

    with h5py.File(path, "r") as f:
        done = np.array([s.decode() if isinstance(s, bytes) else s for s in f["status"][:]]) \
            == "done"
        cols = {}
        params = list(f["parameters"])
        metrics = list(f["metrics"])
        for name in params:
            data = f["parameters"][name][:]
            cols[name] = data[done].astype(float) if data.dtype.kind == "f" else np.full(
                int(done.sum()), math.nan)
        for name in metrics:
            cols[name] = f["metrics"][name][:][done]
        units = {name: str(group[name].attrs.get("units", ""))
                 for group in (f["parameters"], f["metrics"]) for name in group}
    return cols, params + metrics, units


def plot_summary(path: Path, *, x: Optional[str], y: Optional[str], metric: Optional[str],
                 directory: Path) -> Path:
    cols, names, units = _summary_columns(path)

    def label(name: str) -> str:
        unit = units.get(name, "")
        return f"{name} [{unit}]" if unit and unit != "unknown" else name

    if metric is None:
        raise PlotError(f"{path}: give --metric NAME (columns: {', '.join(names)})")
    if x is None:
        raise PlotError(f"{path}: give --x PARAMETER (columns: {', '.join(names)})")
    for option, name in (("--metric", metric), ("--x", x), ("--y", y)):
        if name is not None and name not in cols:
            raise PlotError(f"{option} {name}: no such column in {path} (columns: "
                            f"{', '.join(names)})")
    values = cols[metric]
    if values.size == 0 or not np.isfinite(values).any():
        raise PlotError(f"{path}: no finished case with a value of {metric}")
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 5), constrained_layout=True)
    xs = cols[x]
    if y is None:
        order = np.argsort(xs, kind="stable")
        ax.plot(xs[order], values[order], "o-")
        ax.set_xlabel(label(x))
        ax.set_ylabel(label(metric))
        ax.grid(True, alpha=0.3)
        target = directory / f"{path.stem}_{_safe(metric)}_vs_{_safe(x)}.png"
    else:
        ys = cols[y]
        ux, uy = np.unique(xs), np.unique(ys)
        if ux.size * uy.size == xs.size and ux.size > 1 and uy.size > 1:
            grid = np.full((uy.size, ux.size), np.nan)
            grid[np.searchsorted(uy, ys), np.searchsorted(ux, xs)] = values
            mesh = ax.pcolormesh(ux, uy, grid, shading="nearest")
        else:
            mesh = ax.scatter(xs, ys, c=values, s=40)
        fig.colorbar(mesh, ax=ax, label=label(metric))
        ax.set_xlabel(label(x))
        ax.set_ylabel(label(y))
        target = directory / f"{path.stem}_{_safe(metric)}_vs_{_safe(x)}_{_safe(y)}.png"
    ax.set_title(f"{metric} ({path.name})")
    return _save(fig, target)
