"""PNG plots of a result file and of a study summary (matplotlib, Agg backend).

``plot_result``: per distributed component the envelope (min and max over the run) of the
displacement and of the tension against the physical position x [m] (on a fixed x grid over
[0, max l(t)]: :func:`envelope_along_x`) and the tension at both rope ends against time and
against the car position; per car the acceleration along the travel with the ISO 18738-1
measures of :mod:`sdsm.post.ride` marked (:func:`plot_engineering`); one figure of every
body's responses over time, the natural frequencies when ``/modes`` is present (and the mode
shapes along each rope and beam against ``x`` [m] with the bodies' participation, when
``/modes`` has them: ``sdsm modes -o``), and the resonance map of a ``/frequency_map`` (each
tracked mode's frequency against the position, the excitation bands shaded, the crossings
marked). ``plot_summary``: a metric against one parameter, or against two: one line per value
of the second when the values form a grid (a scatter coloured by the metric when they do
not). Every axis names its quantity and unit.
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

    plt = _pyplot()
    written = []
    stem = path.stem
    with h5py.File(path, "r") as f:
        if "time" not in f and "modes" not in f and "frequency_map" not in f:
            raise PlotError(f"{path}: not an sdsm result (no /time, /modes or /frequency_map)")
        name = f.attrs.get("case_name", stem)
        written += plot_engineering(path, f, directory=directory)
        if "bodies" in f and len(f["bodies"]):
            series = [(f"{b}.{d}", f["bodies"][b][d]) for b in f["bodies"]
                      for d in f["bodies"][b]]
            t = f["time"][:]
            fig, axes = plt.subplots(len(series), 3, figsize=(12, 2.8 * len(series)),
                                     squeeze=False, constrained_layout=True)
            for row, (label, g) in zip(axes, series):
                for ax, key in zip(row, ("displacement", "velocity", "acceleration")):
                    ax.plot(t, g[key][:], lw=1)
                    ax.set_title(f"{label} {key}", fontsize=9)
                    ax.set_xlabel("t [s]")
                    ax.set_ylabel(f"{key} [{_text(g[key].attrs.get('units', ''))}]")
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
            ax.set_xlabel("mode number [-]")
            ax.set_ylabel("frequency [Hz]")
            ax.set_title(f"{name}: natural frequencies at t = {f['modes'].attrs['time']:g} s")
            written.append(_save(fig, directory / f"{stem}_modes.png"))
            if len(f["modes"].get("fields", ())) or len(f["modes"].get("bodies", ())):
                written.append(_plot_mode_shapes(plt, f["modes"], name,
                                                 directory / f"{stem}_mode_shapes.png"))
            for pid, g in f["modes"].get("plates", {}).items():
                written += _plot_plate_modes(plt, g, f["modes/frequency"][:], f"{name} {pid}",
                                             directory / f"{stem}_{_safe(pid)}")
        for pid, g in f.get("plates", {}).items():
            written.append(_plot_plate_fields(plt, g, f"{name} {pid}",
                                              directory / f"{stem}_{_safe(pid)}_fields.png"))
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
    plates = set(g["plates"]) if "plates" in g else set()
    body_cols = [k for k, h in enumerate(holders) if h not in dict(comps) and h not in plates]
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


def _plate_panel(plt, fig, ax, x, y, values, title: str, units: str, diverging=True):
    """One colour map of a plate field over ``(x, y)`` [m], true aspect, with a colour bar
    (the plate figures are laid out by ``subplots_adjust``: constrained layout with a colour
    bar per panel cost most of their drawing time)."""
    top = float(np.abs(values).max()) or 1.0
    kw = dict(cmap="RdBu_r", vmin=-top, vmax=top) if diverging else dict(cmap="viridis")
    # pcolormesh, not contourf: a tenth of the drawing time for the same picture on the grid
    image = ax.pcolormesh(x, y, np.asarray(values).T, shading="gouraud", **kw)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title, fontsize=9)
    fig.colorbar(image, ax=ax, shrink=0.8, label=units)


def _plot_plate_modes(plt, g, freq, name, stem: Path) -> list[Path]:
    """``<stem>_mode_shapes.png``: the displacement of every mode of a plate (contours over
    the plate, divided by its largest value); ``<stem>_mode_moments.png`` (plates): the
    moments Mx, My, Mxy and shear forces Qx, Qy of the first mode, in its scale."""
    x, y = g["x"][:], g["y"][:]
    w = g["displacement"][()]
    count = w.shape[0]
    cols = min(3, count)
    rows = math.ceil(count / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.6 * rows), squeeze=False)
    for k, ax in enumerate(axes.ravel()):
        if k >= count:
            ax.set_visible(False)
            continue
        scale = float(np.abs(w[k]).max()) or 1.0
        _plate_panel(plt, fig, ax, x, y, w[k] / scale, f"mode {k + 1}: {freq[k]:.4g} Hz",
                     "w / max|w| [-]")
    fig.suptitle(f"{name}: mode shapes")
    fig.subplots_adjust(wspace=0.45, hspace=0.4)
    out = [_save(fig, stem.with_name(stem.name + "_mode_shapes.png"))]
    names = [n for n in ("Mx", "My", "Mxy", "Qx", "Qy") if n in g]
    if names:
        fig, axes = plt.subplots(2, 3, figsize=(13, 7.5), squeeze=False)
        panels = ["displacement"] + names
        for ax, key in zip(axes.ravel(), panels):
            _plate_panel(plt, fig, ax, x, y, g[key][0], f"mode 1 {key}",
                         f"{key} [{_text(g[key].attrs.get('units', ''))}]")
        for ax in axes.ravel()[len(panels):]:
            ax.set_visible(False)
        fig.subplots_adjust(wspace=0.45, hspace=0.35)
        fig.suptitle(f"{name}: moments and shear forces of mode 1 ({freq[0]:.4g} Hz; the "
                     "scale of the mass-normalised shape)")
        out.append(_save(fig, stem.with_name(stem.name + "_mode_moments.png")))
    return out


def _plot_plate_fields(plt, g, name, target: Path) -> Path:
    """The fields of a plate run at the output time of its largest deflection: w and (plates)
    the moments Mx, My, Mxy and shear forces Qx, Qy over the plate, and w at its peak point
    against time."""
    x, y = g["x"][:], g["y"][:]
    w = g["displacement"]
    peak = np.abs(w[()]).reshape(w.shape[0], -1).max(axis=1)
    k = int(np.argmax(peak))
    i, j = np.unravel_index(int(np.argmax(np.abs(w[k]))), w.shape[1:])
    names = ["displacement"] + [n for n in ("Mx", "My", "Mxy", "Qx", "Qy") if n in g]
    fig, axes = plt.subplots(3, 3 if len(names) > 2 else 2, figsize=(13, 11), squeeze=False)
    t = g["time"][:] if "time" in g else np.arange(w.shape[0])
    for ax, key in zip(axes.ravel(), names):
        _plate_panel(plt, fig, ax, x, y, g[key][k], f"{key} at t = {t[k]:.4g} s",
                     f"{key} [{_text(g[key].attrs.get('units', ''))}]")
    ax = axes.ravel()[len(names)]
    ax.plot(t, w[:, i, j], lw=1)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("w [m]")
    ax.set_title(f"w at ({x[i]:.3g}, {y[j]:.3g}) m", fontsize=9)
    ax.grid(True, alpha=0.3)
    for ax in axes.ravel()[len(names) + 1:]:
        ax.set_visible(False)
    fig.subplots_adjust(wspace=0.45, hspace=0.35)
    fig.suptitle(f"{name}: fields at the largest deflection")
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
        return cols, inner, _sibling_units(path)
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
            _grid_lines(ax, xs, ys, values, uy, label(y))
            ax.set_xlabel(label(x))
            ax.set_ylabel(label(metric))
        else:
            mesh = ax.scatter(xs, ys, c=values, s=40)
            fig.colorbar(mesh, ax=ax, label=label(metric))
            ax.set_xlabel(label(x))
            ax.set_ylabel(label(y))
        target = directory / f"{path.stem}_{_safe(metric)}_vs_{_safe(x)}_{_safe(y)}.png"
    ax.set_title(f"{metric} ({path.name})")
    return _save(fig, target)


# --------------------------------------------------------------------------- engineers' plots
ENVELOPE_POINTS = 4001
"""Most points of the fixed x grid of :func:`envelope_along_x`."""
_ROW_VALUES = 2_000_000  # interpolated values held at once by envelope_along_x


def envelope_along_x(f, component: str, name: str, *, points: Optional[int] = None
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(x, lo, hi)``: the min and max over the run of the grid field ``name`` of
    ``component`` at each fixed physical position ``x`` [m] from the space-fixed end.

    The stored grid moves with the length: its points are at ``x = xi l(t)``. So the envelope
    is taken on a fixed grid ``x_k = k L / (n - 1)``, ``L = max_t l(t)``: at each output time
    the field is interpolated linearly in ``xi`` (as the channels ``<rope>.<field>@<xi>`` read
    it) at ``xi = x_k / l(t)`` for every ``x_k <= l(t)``, and each ``x_k`` keeps the min and
    max over the times at which the rope reaches it (a point beyond ``l(t)`` has no value at
    ``t``; every ``x_k`` has one at the time of ``L``). ``n`` (``points``) defaults to the
    grid's spacing at the shortest length, ``min_t l(t) / (ng - 1)``, over ``[0, L]``, at
    least ``ng`` and at most :data:`ENVELOPE_POINTS`, so the shortest rope's profile is
    resolved. The field is read or reconstructed in blocks of output times
    (:func:`sdsm.output.fields.field_blocks`).

    Parameters
    ----------
    f : h5py.File
        An open result file.
    component, name : str
        The distributed component and its grid field (``displacement``, ``tension``, ...).
    points : int, optional
        Points of the fixed x grid.
    """
    from sdsm.output.fields import field_blocks

    g = f[f"components/{component}"]
    xi = g["xi"][:]
    length = g["length"][:]
    top = float(length.max())
    if points is None:
        spacing = float(length.min()) / max(xi.size - 1, 1)
        points = int(np.clip(math.ceil(top / spacing) + 1 if spacing > 0 else xi.size,
                             xi.size, ENVELOPE_POINTS))
    x = np.linspace(0.0, top, points)
    lo, hi = np.full(points, np.inf), np.full(points, -np.inf)
    step = max(1, _ROW_VALUES // points)
    for start, stop, values in field_blocks(f, component, name):
        for a in range(0, stop - start, step):
            v = np.asarray(values[a:a + step], dtype=float)
            s = x[None, :] / length[start + a:start + a + v.shape[0], None]
            inside = s <= 1.0 + 1e-12
            s = np.minimum(s, 1.0)
            j = np.clip(np.searchsorted(xi, s, side="right") - 1, 0, xi.size - 2)
            w = (s - xi[j]) / (xi[j + 1] - xi[j])
            rows = np.arange(v.shape[0])[:, None]
            at = (1.0 - w) * v[rows, j] + w * v[rows, j + 1]
            lo = np.minimum(lo, np.where(inside, at, np.inf).min(axis=0))
            hi = np.maximum(hi, np.where(inside, at, -np.inf).max(axis=0))
    return x, lo, hi


def _plot_rope_along_x(plt, f, comp: str, name: str, target: Path) -> Path:
    """Envelopes (min..max over the run) of the displacement and of the tension of one rope
    against the physical position x [m] (:func:`envelope_along_x`)."""
    from sdsm.output.fields import has_field

    g = f[f"components/{comp}"]
    length = g["length"][:]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    for ax, key, label in ((axes[0], "displacement", f"{_text(g.attrs.get('direction', ''))} "
                            "displacement w [m]"), (axes[1], "tension", "tension [N]")):
        if not has_field(g, key):
            ax.set_visible(False)
            continue
        x, lo, hi = envelope_along_x(f, comp, key)
        ax.fill_between(x, lo, hi, alpha=0.35, label="envelope (min..max over the run)")
        ax.plot(x, lo, lw=1, gid=f"{key}_min")
        ax.plot(x, hi, lw=1, gid=f"{key}_max")
        ax.set_xlim(0.0, float(x[-1]))
        ax.set_xlabel("position x from the space-fixed end [m]")
        ax.set_ylabel(label.strip())
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    fig.suptitle(f"{name}: {comp} ({_text(g.attrs.get('direction', ''))}), length l(t) "
                 f"{length.min():.4g} m to {length.max():.4g} m over the run")
    return _save(fig, target)


def _ride_spec(f):
    """The ``results.ride`` of the case stored in the file, ``(spec or None, note)``; None
    when the case has none or its text cannot be read back."""
    from sdsm.case import case_from_text
    from sdsm.errors import SdsmError

    text = f.attrs.get("case_text")
    if text is None:
        return None, "no case text in the file"
    path = _text(f.attrs.get("case_path", ""))
    try:
        doc = case_from_text(_text(text), base_dir=Path(path).parent if path else Path.cwd())
    except (SdsmError, OSError) as exc:
        return None, f"case text not readable: {str(exc).splitlines()[0] if str(exc) else exc!r}"
    return doc.case.results.ride, ""


def _car_position(f, spec) -> tuple[Optional[np.ndarray], str]:
    """The nominal axial position of the ride car (``results.ride.car``) and its axis label,
    ``(None, "")`` when the case names no car with an axial coordinate."""
    if spec is None:
        return None, ""
    key = f"bodies/{spec.car}/axial/nominal_position"
    if key not in f:
        return None, ""
    return f[key][:], f"car position ({spec.car}, nominal, positive down) [m]"


def _plot_end_tensions(plt, path: Path, f, comp: str, name: str, spec, target: Path) -> Path:
    """The tension at both ends of one rope (``<rope>.tension@top`` at x = 0 and
    ``@end`` at x = l(t)) against the time and against the car position (the nominal
    position of ``results.ride.car``, else the rope's length l(t))."""
    from sdsm.output.fields import read_channels

    ends = read_channels(path, [f"{comp}.tension@top", f"{comp}.tension@end"])
    t = f["time"][:]
    position, xlabel = _car_position(f, spec)
    if position is None:
        position, xlabel = f[f"components/{comp}/length"][:], f"rope length l(t) of {comp} [m]"
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    for ax, along, label in ((axes[0], t, "time t [s]"), (axes[1], position, xlabel)):
        for (channel, values), text in zip(ends.items(), ("x = 0 (space-fixed end)",
                                                          "x = l(t) (far end)")):
            ax.plot(along, values, lw=1.2, label=text, gid=channel)
        ax.set_xlabel(label)
        ax.set_ylabel("tension [N]")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    fig.suptitle(f"{name}: {comp}, tension at both ends")
    return _save(fig, target)


def _ride_cars(f, spec):
    """The ride specs to draw: the case's ``results.ride``, else one with the default
    parameters per body that moves along the travel (a nominal axial velocity that is not
    zero, or a lateral-only body when exactly one rope changes length: its length rate is
    the speed)."""
    from sdsm.case.results import RideSpec

    if spec is not None:
        return [spec]
    out = []
    moving = [c for c, g in f.get("components", {}).items()
              if "length_rate" in g and np.any(g["length_rate"][:] != 0.0)]
    for body, g in f.get("bodies", {}).items():
        if "axial" in g and "nominal_velocity" in g["axial"]:
            if np.any(g["axial/nominal_velocity"][:] != 0.0):
                out.append(RideSpec(car=body))
        elif "lateral" in g and len(moving) == 1:
            out.append(RideSpec(car=body, speed_from=moving[0]))
    return out


def ride_of_file(f, spec):
    """:func:`sdsm.post.evaluate.ride_signals` of the car of ``spec`` from the open result
    file ``f``: the signals and ISO 18738-1 measures ``/ride/<car>`` holds, with the same
    code."""
    from sdsm.post.evaluate import ride_signals

    series = {}
    for direction, g in f[f"bodies/{spec.car}"].items():
        for key, ds in g.items():
            if ds.ndim == 1 and not ds.is_scale:
                series[f"bodies/{spec.car}/{direction}/{key}"] = ds[:]
    if spec.speed_from is not None:
        key = f"components/{spec.speed_from}/length_rate"
        series[key] = f[key][:]
    return ride_signals(series, spec, f["time"][:])


def _plot_ride(plt, f, spec, name: str, note: str, target: Path) -> Path:
    """The car acceleration with the ISO 18738-1 measures marked (:func:`ride_of_file`).

    Top: the low-passed vertical acceleration along the travel (``d a``, ``d`` the sign of
    the speed at its peak, so the acceleration phase is positive and the deceleration phase
    negative), with horizontal lines at ``max_acceleration``, ``a95_acceleration``,
    ``-max_deceleration`` and ``-a95_deceleration`` (each line's ``gid`` is the measure) and
    the constant-speed region shaded. Below, per direction of the car: the weighted
    vibration against time, and its peak-to-peak values in the constant-speed region with
    lines at ``max_peak_to_peak`` and ``a95_peak_to_peak`` (gids
    ``<measure>_<direction>``)."""
    from sdsm.post.ride import peak_to_peak

    rs = ride_of_file(f, spec)
    t, base = rs.time, rs.base
    peak = int(np.argmax(np.abs(rs.speed)))
    d = math.copysign(1.0, rs.speed[peak]) if rs.speed[peak] != 0.0 else 1.0
    rows = 1 + len(rs.vibration)
    fig, axes = plt.subplots(rows, 2, figsize=(12, 3.6 * rows), squeeze=False,
                             constrained_layout=True,
                             gridspec_kw={"width_ratios": (2.2, 1.0)})
    ax = axes[0, 0]
    lowpass = "" if spec.lowpass is None else f", low-passed at {spec.lowpass:g} Hz"
    source = ("vertical acceleration" if f"bodies/{spec.car}/axial" in f
              else f"d/dt of {spec.speed_from}.length_rate")
    ax.plot(t, d * rs.motion, lw=1, color="tab:blue", label=f"{source}{lowpass}")
    for key, sign, style in (("max_acceleration", 1.0, "-"), ("a95_acceleration", 1.0, "--"),
                             ("max_deceleration", -1.0, "-"), ("a95_deceleration", -1.0, "--")):
        value = getattr(base, key)
        ax.axhline(sign * value, color="tab:red" if key.startswith("max") else "tab:orange",
                   ls=style, lw=1, gid=key, label=f"{key} {value:.3g} m/s^2")
    if base.constant_speed is not None:
        for a in axes[:, 0]:
            a.axvspan(*base.constant_speed, color="tab:green", alpha=0.1)
        ax.plot([], [], color="tab:green", alpha=0.3, lw=6, label="constant-speed region")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("acceleration along the travel [m/s^2]")
    ax.set_title(f"max jerk {base.max_jerk:.3g} m/s^3", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=7)
    ax = axes[0, 1]
    ax.plot(t, np.abs(rs.speed), lw=1.2, color="tab:gray")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("car speed |v| [m/s]")
    ax.grid(True, alpha=0.3)
    for row, (direction, vib) in enumerate(rs.vibration.items(), start=1):
        rq = rs.measures[direction]
        weighting = "Wk" if direction == "axial" else "Wd"
        ax = axes[row, 0]
        ax.plot(t, vib, lw=0.8, color="tab:purple")
        ax.set_xlabel("time t [s]")
        ax.set_ylabel(f"{weighting}-weighted {direction} acceleration [m/s^2]")
        ax.grid(True, alpha=0.3)
        ax = axes[row, 1]
        region = (t >= rq.constant_speed[0]) & (t <= rq.constant_speed[1])
        pp = peak_to_peak(vib[region])
        ax.plot(np.arange(1, pp.size + 1), pp, ".", color="tab:purple", ms=3,
                label="peak-to-peak values")
        for key, style in (("max_peak_to_peak", "-"), ("a95_peak_to_peak", "--")):
            value = getattr(rq, key)
            ax.axhline(value, color="tab:red", ls=style, lw=1, gid=f"{key}_{direction}",
                       label=f"{key} {value:.3g} m/s^2")
        ax.set_xlabel("half-cycle pair in the constant-speed region [-]")
        ax.set_ylabel(f"{direction} peak-to-peak [m/s^2]")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=7)
    fig.suptitle(f"{name}: ride quality of {spec.car} (ISO 18738-1{note})")
    return _save(fig, target)


def plot_engineering(path: Path, f, *, directory: Path) -> list[Path]:
    """The engineers' plots of a run result (open file ``f``): per rope the envelopes of the
    displacement and the tension against the position x [m] (``<stem>_<rope>.png``) and the
    tension at both ends against time and car position (``<stem>_<rope>_end_tensions.png``);
    per car the acceleration with the ISO 18738-1 measures (``<stem>_<car>_ride.png``: the
    case's ``results.ride``, else every moving body with the default parameters)."""
    from sdsm.errors import CaseError
    from sdsm.output.fields import has_field

    plt = _pyplot()
    name = _text(f.attrs.get("case_name", path.stem))
    stem = path.stem
    written = []
    if "time" not in f or f["time"].shape[0] < 2:
        return written
    spec, why = _ride_spec(f)
    for comp, g in f.get("components", {}).items():
        if "length" not in g or not (has_field(g, "displacement") or has_field(g, "tension")):
            continue
        written.append(_plot_rope_along_x(plt, f, comp, name,
                                          directory / f"{stem}_{_safe(comp)}.png"))
        if has_field(g, "tension"):
            written.append(_plot_end_tensions(
                plt, path, f, comp, name, spec,
                directory / f"{stem}_{_safe(comp)}_end_tensions.png"))
    note = "" if spec is not None else ", default results.ride parameters" + (
        f": {why}" if why else "")
    for car in _ride_cars(f, spec):
        try:
            written.append(_plot_ride(plt, f, car, name, note,
                                      directory / f"{stem}_{_safe(car.car)}_ride.png"))
        except CaseError:
            continue  # fewer than 3 uniform output times, or a car nothing attaches to
    return written


def _sibling_units(path: Path) -> dict[str, str]:
    """Units of the columns of a summary CSV from the ``summary.h5`` written beside it by the
    same gather (a CSV carries none); empty when there is none."""
    import h5py

    sibling = path.with_suffix(".h5")
    if not sibling.is_file():
        return {}
    try:
        with h5py.File(sibling, "r") as f:
            if "parameters" not in f or "metrics" not in f:
                return {}
            return {name: _text(group[name].attrs.get("units", ""))
                    for group in (f["parameters"], f["metrics"]) for name in group}
    except OSError:
        return {}


def _grid_lines(ax, xs, ys, values, levels, ylabel: str) -> None:
    """A metric on a two-parameter grid: one line against the first parameter per value of
    the second (``levels``), labelled with it (the legend title is ``ylabel``)."""
    for level in levels:
        pick = ys == level
        order = np.argsort(xs[pick], kind="stable")
        ax.plot(xs[pick][order], values[pick][order], "o-", ms=4, label=f"{level:.6g}")
    ax.grid(True, alpha=0.3)
    ax.legend(title=ylabel, loc="best", fontsize=8, title_fontsize=8)
