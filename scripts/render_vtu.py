#!/usr/bin/env python3
"""Renders frames of the membrane's ParaView series to PNG with matplotlib, without a display and
without the VTK library: the .vtu files (binary data inline as base64, 64-bit headers, written by
`membrane run --vtk` and by the FMUs' `vtk_directory`) are read with the standard library and numpy.

The facets are drawn as their sampled quadrilaterals coloured by a point field (default: the
von Mises stress, the larger of the two faces, on a logarithmic scale: the corner forces make it
singular there), the creases as black lines.

Usage: python scripts/render_vtu.py SERIES.pvd OUT.png [--frames last|first,last|0,5,...|t=0,0.5,10]
                                    [--field von_mises_faces_Pa]
"""

from __future__ import annotations

import argparse
import base64
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

DTYPES = {"Float64": "<f8", "Float32": "<f4", "Int64": "<i8", "Int32": "<i4", "UInt8": "u1"}


def _array(el) -> np.ndarray:
    raw = base64.b64decode("".join(el.text.split()))
    n = int(np.frombuffer(raw[:8], "<u8")[0])
    a = np.frombuffer(raw[8:8 + n], DTYPES[el.get("type")])
    c = int(el.get("NumberOfComponents", "1"))
    return a.reshape(-1, c) if c > 1 else a


def read_vtu(path) -> dict:
    """Points, cells (connectivity, offsets, types), and the point/cell/field arrays by name."""
    root = ET.parse(path).getroot()
    grid = root.find("UnstructuredGrid")
    if root.get("header_type") != "UInt64" or grid is None:
        raise ValueError(f"{path}: not an UnstructuredGrid with UInt64 headers")
    piece = grid.find("Piece")
    out = {
        "points": _array(piece.find("Points/DataArray")),
        "point_data": {a.get("Name"): _array(a) for a in piece.findall("PointData/DataArray")},
        "cell_data": {a.get("Name"): _array(a) for a in piece.findall("CellData/DataArray")},
        "field_data": {a.get("Name"): _array(a) for a in grid.findall("FieldData/DataArray")},
    }
    cells = {a.get("Name"): _array(a) for a in piece.findall("Cells/DataArray")}
    out.update(connectivity=cells["connectivity"], offsets=cells["offsets"], types=cells["types"])
    return out


def read_pvd(path) -> list[tuple[float, list[Path]]]:
    """(time, [part files]) per time step, in file order."""
    path = Path(path)
    frames: dict[float, list[Path]] = {}
    for ds in ET.parse(path).getroot().iter("DataSet"):
        frames.setdefault(float(ds.get("timestep")), []).append(path.parent / ds.get("file"))
    return list(frames.items())


def cells_of(g: dict) -> list[np.ndarray]:
    starts = np.concatenate([[0], g["offsets"][:-1]])
    return [g["connectivity"][s:e] for s, e in zip(starts, g["offsets"])]


def draw(ax, surface: dict, creases: dict | None, field: str, norm, cmap):
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

    p = surface["points"]
    quads = np.array(cells_of(surface))
    values = surface["point_data"][field]
    if values.ndim > 1:
        values = np.linalg.norm(values, axis=1)
    colours = cmap(norm(np.clip(values[quads].mean(axis=1), norm.vmin, norm.vmax)))
    ax.computed_zorder = False  # the creases are drawn over the facets they lie on
    ax.add_collection3d(Poly3DCollection(p[quads], facecolors=colours, edgecolors="none",
                                         linewidths=0.0, zorder=1))
    if creases is not None:
        lines = [creases["points"][c] for c in cells_of(creases)]
        ax.add_collection3d(Line3DCollection(lines, colors="k", linewidths=1.2, zorder=2))
    lo, hi = p.min(axis=0), p.max(axis=0)
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo).max()
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x [m]", fontsize=8)
    ax.set_ylabel("y [m]", fontsize=8)
    ax.set_zlabel("z [m]", fontsize=8)
    ax.tick_params(labelsize=7)


def render(pvd, png, frames="first,last", field="von_mises_faces_Pa", title="", labels=None):
    """Renders the chosen frames of a series side by side; returns the times drawn."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    series = read_pvd(pvd)
    if not series:
        raise SystemExit(f"{pvd}: no frames")
    if frames == "last":
        pick = [len(series) - 1]
    elif frames == "first,last":
        pick = sorted({0, len(series) - 1})
    elif frames.startswith("t="):
        # the frames nearest to the given times (s)
        ts = np.array([t for t, _ in series])
        pick = [int(np.argmin(abs(ts - float(t)))) for t in frames[2:].split(",")]
    else:
        pick = [int(k) for k in frames.split(",")]
    data = []
    for k in pick:
        t, files = series[k]
        surface = read_vtu(files[0])
        creases = read_vtu(files[1]) if len(files) > 1 else None
        data.append((t, surface, creases))
    def scalar(v):
        return np.linalg.norm(v, axis=1) if v.ndim > 1 else v

    values = np.concatenate([scalar(d[1]["point_data"][field]) for d in data])
    positive = values[values > 0]
    if positive.size == 0:
        positive = np.array([1.0])
    norm = LogNorm(vmin=max(np.percentile(positive, 1), positive.max() * 1e-4),
                   vmax=positive.max())
    cmap = plt.get_cmap("viridis")
    fig = plt.figure(figsize=(5.2 * len(data) + 1.2, 5.0), constrained_layout=True)
    for i, (t, surface, creases) in enumerate(data):
        ax = fig.add_subplot(1, len(data), i + 1, projection="3d")
        draw(ax, surface, creases, field, norm, cmap)
        ax.view_init(elev=28, azim=-58)
        ax.set_title(labels[i] if labels else f"t = {t:.3g} s", fontsize=10)
    sm = plt.cm.ScalarMappable(norm=norm, cmap=cmap)
    unit = " [MPa]" if field.endswith("_Pa") else ""
    bar = fig.colorbar(sm, ax=fig.axes, shrink=0.7, pad=0.02)
    if unit:
        bar.formatter = matplotlib.ticker.FuncFormatter(lambda v, _: f"{v / 1e6:g}")
        bar.update_ticks()
    name = {"von_mises_faces_Pa": "von Mises stress (larger face)",
            "von_mises_mid_Pa": "von Mises stress (mid-surface)"}.get(field, field)
    bar.set_label(name + unit + ", log scale")
    if title:
        fig.suptitle(title, fontsize=11)
    fig.savefig(png, dpi=130)
    plt.close(fig)
    return [d[0] for d in data]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("pvd")
    ap.add_argument("png")
    ap.add_argument("--frames", default="first,last")
    ap.add_argument("--field", default="von_mises_faces_Pa")
    ap.add_argument("--title", default="")
    a = ap.parse_args(argv)
    times = render(a.pvd, a.png, a.frames, a.field, a.title)
    print(f"{a.png}: frames at t = {', '.join(f'{t:g}' for t in times)} s")


if __name__ == "__main__":
    main()
