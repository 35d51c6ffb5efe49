"""Pictures: deformed-shape snapshots and the folding animation (pyvista, off-screen) and path
plots (matplotlib)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import dolfinx
import numpy as np

from hydrofold.io import atomic

_XVFB_STARTED = False

#: folding.gif: frames per second, how long its last frame stays (s), its size (pixels).
ANIMATION_FPS = 8
ANIMATION_HOLD_S = 1.5
ANIMATION_SIZE = (800, 600)


class DeformedGrid:
    """Gathers a displacement's drawing grid on rank 0, state after state: the P1/Q1 space,
    its vertices and cells (the same at every state) are made and gathered once, each
    :meth:`gather` interpolates u to the vertices and gathers only those values."""

    def __init__(self, u: dolfinx.fem.Function) -> None:
        mesh = u.function_space.mesh
        self.u = u
        self.V1 = dolfinx.fem.functionspace(mesh, ("Lagrange", 1, (3,)))
        self.u1 = dolfinx.fem.Function(self.V1)
        topology, cell_types, x = dolfinx.plot.vtk_mesh(self.V1)
        self.comm = mesh.comm
        self.n_points = len(x)
        n_owned = mesh.topology.index_map(mesh.topology.dim).size_local
        per_cell = topology[0] + 1
        parts = self.comm.gather((topology.reshape(-1, per_cell)[:n_owned],
                                  cell_types[:n_owned], x), root=0)
        self.base = None
        if self.comm.rank == 0:
            cells, types, points, offset = [], [], [], 0
            for topo, ctypes, pts in parts:
                shifted = topo.copy()
                shifted[:, 1:] += offset
                cells.append(shifted)
                types.append(ctypes)
                points.append(pts)
                offset += len(pts)
            self.base = (np.concatenate(cells).ravel(), np.concatenate(types),
                         np.concatenate(points))

    def gather(self):
        """(cells, cell types, points, displacement) of the whole mesh on rank 0, else None.
        Collective."""
        self.u1.interpolate(self.u)
        values = self.comm.gather(self.u1.x.array.reshape(-1, 3)[: self.n_points].copy(),
                                  root=0)
        if self.comm.rank != 0:
            return None
        return (*self.base, np.concatenate(values))


def gather_deformed_grid(u: dolfinx.fem.Function):
    """(cells, cell types, points, displacement) of the whole mesh on rank 0, else None
    (:class:`DeformedGrid` once; the displacement interpolated to the vertices, P1/Q1)."""
    return DeformedGrid(u).gather()


#: The socket of pyvista's Xvfb display (:99) once it accepts clients.
XVFB_SOCKET = Path("/tmp/.X11-unix/X99")


def _start_offscreen(timeout_s: float = 5.0) -> None:
    """Off-screen drawing: pyvista's Xvfb (display :99) started once per process, unless a
    display is there, and waited for until its socket exists (pyvista sleeps a fixed 3 s
    instead, in every process that draws, even when another one's Xvfb runs already)."""
    global _XVFB_STARTED
    import time

    import pyvista

    if not _XVFB_STARTED:
        pyvista.OFF_SCREEN = True
        try:
            pyvista.start_xvfb(wait=0)
        except OSError:
            pass  # a display or an off-screen VTK build is already there
        else:
            deadline = time.monotonic() + timeout_s
            while not XVFB_SOCKET.exists() and time.monotonic() < deadline:
                time.sleep(0.02)
        _XVFB_STARTED = True


def _add_deformed(plotter, grid_data, title: str, clim=None, bounds=None,
                  magnify: float = 1.0) -> None:
    """The deformed shape coloured by u_z (mm) into the plotter's current view, seen
    isometrically, the displacement drawn ``magnify`` times (the colours stay true mm); the
    camera fits ``bounds`` (xmin, xmax, ymin, ymax, zmin, zmax in mm), by default the
    shape's."""
    import pyvista

    cells, types, points, u = grid_data
    grid = pyvista.UnstructuredGrid(cells, types, points)
    grid.point_data["u_z (mm)"] = u[:, 2]
    grid.point_data["u"] = u
    plotter.add_mesh(grid.warp_by_vector("u", factor=magnify), scalars="u_z (mm)",
                     cmap="viridis", show_edges=False, clim=clim)
    plotter.add_text(title, font_size=12)
    plotter.view_isometric(bounds=bounds)
    plotter.camera.zoom(1.0)  # the bounds fill the frame; more crops a wide shape


def _deformed_points(grid_data, magnify: float = 1.0) -> np.ndarray:
    """The points of a gathered grid moved by ``magnify`` times its displacement (n × 3,
    mm)."""
    return grid_data[2] + magnify * grid_data[3]


def _uz_range(grids: list) -> tuple[float, float]:
    """The range of u_z (mm) over gathered grids: one colour scale for all of them."""
    uz = np.concatenate([g[3][:, 2] for g in grids])
    return float(uz.min()), float(uz.max())


def render_snapshot(path: Path, grid_data, title: str, magnify: float = 1.0) -> None:
    """Deformed shape coloured by the out-of-plane displacement (mm), the displacement drawn
    ``magnify`` times; rank 0 only."""
    import pyvista

    _start_offscreen()
    plotter = pyvista.Plotter(off_screen=True, window_size=(900, 700))
    _add_deformed(plotter, grid_data, title, magnify=magnify)
    atomic.write_with(path, lambda tmp: plotter.screenshot(str(tmp)))
    plotter.close()


def render_sequence(path: Path, grids: list, titles: list[str], magnify: float = 1.0) -> None:
    """FIG. 2(b): deformed shapes side by side (one colour scale for u_z), the displacements
    drawn ``magnify`` times; rank 0 only."""
    import pyvista

    _start_offscreen()
    clim = _uz_range(grids)
    plotter = pyvista.Plotter(off_screen=True, shape=(1, len(grids)),
                              window_size=(450 * len(grids), 450))
    for k, (grid_data, title) in enumerate(zip(grids, titles)):
        plotter.subplot(0, k)
        _add_deformed(plotter, grid_data, title, clim, magnify=magnify)
    atomic.write_with(path, lambda tmp: plotter.screenshot(str(tmp)))
    plotter.close()


def render_frames(grids: list, titles: list[str], size: tuple[int, int] = ANIMATION_SIZE,
                  magnify: float = 1.0) -> list[np.ndarray]:
    """The deformed shapes as images (height × width × 3), drawn as the snapshots are but
    with one camera (fitting every shape) and one colour scale for u_z (mm) for all."""
    import pyvista

    _start_offscreen()
    clim = _uz_range(grids)
    points = np.concatenate([_deformed_points(g, magnify) for g in grids])
    bounds = np.column_stack([points.min(axis=0), points.max(axis=0)]).ravel()
    plotter = pyvista.Plotter(off_screen=True, window_size=size)
    frames = []
    for grid_data, title in zip(grids, titles):
        plotter.clear()
        _add_deformed(plotter, grid_data, title, clim, bounds, magnify)
        frames.append(plotter.screenshot(return_img=True))
    plotter.close()
    return frames


def write_gif(path: Path, frames: list[np.ndarray], fps: float = ANIMATION_FPS,
              hold_s: float = ANIMATION_HOLD_S) -> None:
    """Write ``frames`` as a GIF looping forever, ``fps`` frames per second, the last one
    shown ``hold_s`` seconds (imageio's pillow plugin), atomically. Only a GIF: an MP4
    would need an ffmpeg codec (the imageio-ffmpeg package), which this environment (Debian's
    python3-imageio) does not have."""
    import imageio.v3 as iio

    durations = [1000.0 / fps] * (len(frames) - 1) + [1000.0 * hold_s]  # ms
    if len(frames) == 1:  # pillow takes a list of durations only for several frames
        durations = durations[0]
    atomic.write_with(path, lambda tmp: iio.imwrite(tmp, np.stack(frames), plugin="pillow",
                                                    extension=".gif", duration=durations,
                                                    loop=0))


def render_animation(path: Path, grids: list, titles: list[str], magnify: float = 1.0) -> None:
    """The deformed shapes as an animated GIF (:func:`render_frames`, :func:`write_gif`);
    rank 0 only."""
    write_gif(path, render_frames(grids, titles, magnify=magnify))


def plot_tracked(path: Path, mu: np.ndarray, values: dict[str, np.ndarray],
                 critical_mu: list[float], title: str, xlabel: str = "mu",
                 jumps: Sequence[int] = (),
                 ylabel: str = "out-of-plane displacement (mm)") -> None:
    """FIG. 2(c): curves (label → values per state, e.g. tracked out-of-plane displacements)
    against the load (``mu``, or the load named ``xlabel``), critical points marked;
    ``jumps``: indices of states reached by a jump, drawn from the state before them by a
    dotted line (no path between them)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    fig, ax = plt.subplots(figsize=(5.5, 4), layout="constrained")
    pieces = np.split(np.arange(len(mu)), list(jumps))
    for k, (name, uz) in enumerate(values.items()):
        for j, piece in enumerate(pieces):
            ax.plot(mu[piece], uz[piece], ".-", color=f"C{k}", label=name if j == 0 else None)
        for i in jumps:
            ax.plot(mu[i - 1: i + 1], uz[i - 1: i + 1], ":", color=f"C{k}")
        for mu_c in critical_mu:
            k = int(np.argmin(np.abs(mu - mu_c)))
            ax.plot([mu_c], [uz[k]], "o", mfc="none", mec="red", ms=12)
    for mu_c in critical_mu:
        ax.axvline(mu_c, color="red", lw=0.8, ls=":")
    labels = {"mu": "chemical potential μ / kT", "stretch": "eigenstretch λs",
              "time_s": "time in water (s)"}
    ax.xaxis.set_major_locator(MaxNLocator(5))
    ax.set_xlabel(labels.get(xlabel, xlabel))
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    if values:
        ax.legend()
    atomic.write_with(path, lambda tmp: fig.savefig(tmp, format="png", dpi=150))
    plt.close(fig)
