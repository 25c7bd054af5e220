"""Figures of a wind field in the x-h plane (matplotlib object API, no global state).

``python -m ocp.plots.wind DIR`` writes the documentation figures ``wind_*.png`` to DIR.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ocp.model.wind import KWMicroburst, WindField
from ocp.model.wind_models import MieleWindshear, OsegueraBowles

__all__ = ["plot_wind_field", "glide_path_altitude", "write_doc_figures"]

_KINDS = ("quiver", "streamlines")


def glide_path_altitude(x: np.ndarray, glide_path: tuple[float, float, float]) -> np.ndarray:
    """Altitude (m) of the straight descending path ``(x0, h0, gamma)`` at ``x`` (m).

    ``gamma`` (rad) is the path angle; only its magnitude is used, the path always
    descends towards ``+x``: ``h = h0 - tan(|gamma|) (x - x0)``.
    """
    x0, h0, gamma = glide_path
    return h0 - math.tan(abs(gamma)) * (np.asarray(x, dtype=float) - x0)


def _check_range(name: str, rng: Sequence[float]) -> tuple[float, float]:
    if len(rng) != 2 or not all(math.isfinite(float(v)) for v in rng) or rng[1] <= rng[0]:
        raise ValueError(f"{name} must be (lo, hi) with finite lo < hi, got {tuple(rng)!r}")
    return float(rng[0]), float(rng[1])


def plot_wind_field(
    wind: WindField,
    x_range: Sequence[float],
    h_range: Sequence[float],
    path: str | Path,
    kind: str = "quiver",
    glide_path: tuple[float, float, float] | None = None,
    n_grid: int = 161,
    title: str | None = None,
) -> Path:
    """Plot ``wind`` over the x-h plane and along a glide path; write PNG or SVG.

    Top panel: wind speed ``sqrt(Wx^2 + Wh^2)`` as colour, with arrows (``kind="quiver"``)
    or streamlines (``kind="streamlines"``), and the glide path.  Bottom panel: ``Wx`` and
    ``Wh`` along the glide path against ``x``.

    Parameters
    ----------
    wind
        The wind model.
    x_range, h_range
        ``(lo, hi)`` of along-track position and altitude, m.
    path
        Output file; the suffix (``.png`` or ``.svg``) selects the format.
    kind
        ``"quiver"`` or ``"streamlines"``.
    glide_path
        ``(x0, h0, gamma_rad)``: straight line through ``(x0, h0)`` descending at
        ``|gamma|`` towards ``+x``.  Default: 3 deg path reaching ``h_range[0]`` at
        ``x_range[1]``.
    n_grid
        Grid points per axis for the colour map.
    title
        Figure title; default ``wind.describe()``.

    Returns
    -------
    pathlib.Path
        The written file.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".png", ".svg"):
        raise ValueError(f"path must end in .png or .svg, got {path.name!r}")
    if kind not in _KINDS:
        raise ValueError(f"kind must be one of {_KINDS}, got {kind!r}")
    if not 8 <= int(n_grid) <= 2000:
        raise ValueError(f"n_grid must be in [8, 2000], got {n_grid!r}")
    x_lo, x_hi = _check_range("x_range", x_range)
    h_lo, h_hi = _check_range("h_range", h_range)
    if glide_path is None:
        glide_path = (x_hi, h_lo, math.radians(3.0))

    xs = np.linspace(x_lo, x_hi, int(n_grid))
    hs = np.linspace(h_lo, h_hi, int(n_grid))
    xg, hg = np.meshgrid(xs, hs)
    wx, wh = wind.wind(xg, hg)
    speed = np.hypot(wx, wh)

    fig = Figure(figsize=(9.0, 7.0), layout="constrained")
    FigureCanvasAgg(fig)
    ax, ax2 = fig.subplots(2, 1, height_ratios=(3, 2), sharex=True)
    mesh = ax.pcolormesh(xs, hs, speed, shading="auto", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label="wind speed (m/s)")
    if kind == "quiver":
        step = max(1, int(n_grid) // 20)
        ax.quiver(
            xg[::step, ::step],
            hg[::step, ::step],
            wx[::step, ::step],
            wh[::step, ::step],
            color="white",
            angles="uv",
            pivot="middle",
            width=0.002,
        )
    else:
        lw = 0.4 + 1.6 * speed / max(float(speed.max()), 1e-12)
        ax.streamplot(xs, hs, wx, wh, color="white", density=1.2, linewidth=lw, arrowsize=0.8)
    xp = np.linspace(x_lo, x_hi, 600)
    hp = glide_path_altitude(xp, glide_path)
    inside = (hp >= h_lo) & (hp <= h_hi)
    ax.plot(xp[inside], hp[inside], "r--", lw=1.5, label="glide path")
    ax.set_xlim(x_lo, x_hi)
    ax.set_ylim(h_lo, h_hi)
    ax.set_ylabel("altitude h (m)")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(title if title is not None else wind.describe(), fontsize=9)

    wxp, whp = wind.wind(xp, hp)
    gam = math.degrees(abs(glide_path[2]))
    ax2.plot(xp, wxp, label="Wx (tailwind > 0)")
    ax2.plot(xp, whp, label="Wh (updraft > 0)")
    ax2.axhline(0.0, color="k", lw=0.6)
    ax2.set_xlabel("along-track position x (m)")
    ax2.set_ylabel("wind on glide path (m/s)")
    ax2.set_title(
        f"along the {gam:.1f} deg path through x={glide_path[0]:g} m, h={glide_path[1]:g} m",
        fontsize=9,
    )
    ax2.grid(True, alpha=0.3)
    ax2.legend(loc="best", fontsize=8)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90 if suffix == ".png" else None)
    return path


def write_doc_figures(out_dir: str | Path) -> list[Path]:
    """Write the figures of ``docs/reference/wind.md`` (default parameters of each model)."""

    out = Path(out_dir)
    g3 = math.radians(3.0)
    return [
        plot_wind_field(
            KWMicroburst(),
            (0.0, 8000.0),
            (0.0, 800.0),
            out / "wind_microburst.png",
            glide_path=(0.0, 420.0, g3),
        ),
        plot_wind_field(
            OsegueraBowles(),
            (0.0, 7000.0),
            (0.0, 600.0),
            out / "wind_oseguera_bowles.png",
            kind="streamlines",
            glide_path=(0.0, 370.0, g3),
        ),
        plot_wind_field(
            MieleWindshear(),
            (-500.0, 2500.0),
            (0.0, 400.0),
            out / "wind_miele.png",
            glide_path=(-500.0, 183.0, 0.0),
        ),
    ]


if __name__ == "__main__":  # pragma: no cover
    for p in write_doc_figures(sys.argv[1] if len(sys.argv) > 1 else "docs/figures"):
        print(p)
