"""A run's VTK frames (``vtk/frame_*.vtu``, a ``.pvtu`` and a piece per rank in parallel)
and its damage snapshots."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from perifrac.kernels.fields import strain_field, stress_field, von_mises
from perifrac.output import overlay, plots, style, writers
from perifrac.run.observables import COMPONENTS, whole_body
from perifrac.solvers.forcing import particle_stress

if TYPE_CHECKING:
    from perifrac.model import Model
    from perifrac.output.rundir import RunDir
    from perifrac.solvers.state import State

#: what a VTK frame is called, by its number and suffix (``vtu``, ``pvtu``)
FRAME = "vtk/frame_{:05d}.{}"


class FrameWriter:
    """Writes the frames of a run into its directory (none without one, or with
    ``output.vtk`` off), and keeps their list for ``series.pvd``: (time, file) pairs."""

    def __init__(self, model: Model, run_dir: RunDir | None):
        self.model = model
        self.run_dir = run_dir
        self.frames: list[tuple[float, str]] = []
        if run_dir is not None and model.settings.output.vtk:
            run_dir.subdir("vtk")
            # the frames the case asks for, the first and a last one named in the manifest at
            # once, not one rewrite of it per frame (more, as snapshots, are named as they come)
            planned = model.settings.output.vtk_frames + 2
            run_dir.register(*(f for k in range(planned) for f in self._frame_files(k)))

    def fields(self, state: State, dmg: np.ndarray) -> dict[str, np.ndarray]:
        """Point data of a frame for the owned particles, each shape (n_owned, ...)."""
        m = self.model
        eps = strain_field(
            m.lattice.points,
            state.u,
            m.bonds.indptr,
            m.bonds.indices,
            m.bond_weights,
            state.bond_state,
        )
        mat = m.material
        # the stress the bonds carry (issue 32): its column sums balance the reactions, where
        # Hooke's law on the fitted strain was 14 % off on a 3D plate; written symmetric. A
        # material that keeps no bond terms (a registered one may sum its own) gets Hooke's
        sig = particle_stress(m, state)
        if sig is None:
            sig = stress_field(eps, mat.youngs_modulus, mat.poisson, mat.dimension)
        sig = 0.5 * (sig + sig.transpose(0, 2, 1))
        data = {"displacement": state.u, "damage": dmg}
        if m.blocks is not None:
            data["block"] = m.blocks.ids
        for a in range(m.dim):
            for b in range(a, m.dim):
                key = COMPONENTS[a] + COMPONENTS[b]
                data[f"strain_{key}"] = eps[:, a, b]
                data[f"stress_{key}"] = sig[:, a, b]
        data["stress_von_mises"] = von_mises(sig, mat.poisson, mat.dimension)
        data["volume"] = m.particle_volumes()
        data["fictitious"] = (~m.lattice.physical_mask()).astype(np.int8)
        if not m.distributed:
            return data
        own = m.n_owned
        data = {k: v[:own] for k, v in data.items()}
        data["global_id"] = m.global_ids[:own]
        return data

    def _frame_files(self, k: int) -> list[str]:
        """The files of frame ``k``: its ``.vtu``, or its ``.pvtu`` and every rank's piece."""
        stem = f"vtk/frame_{k:05d}"
        if not self.model.distributed:
            return [f"{stem}.vtu"]
        size = self.model.comm.size
        return [f"{stem}.pvtu"] + [f"{stem}_{r:04d}.vtu" for r in range(size)]

    def write(self, state: State, dmg: np.ndarray) -> bool:
        """The next frame, of ``state`` with damage ``dmg``; whether one was written."""
        if self.run_dir is None or not self.model.settings.output.vtk:
            return False
        m = self.model
        data = self.fields(state, dmg)
        run = self.run_dir
        files = self._frame_files(len(self.frames))
        if not m.distributed:
            name = files[0]
            writers.write_vtu(run.path(name), m.lattice.points, data)
        else:  # a piece per rank, tied together by a .pvtu from rank 0
            comm = m.comm
            name, pieces = files[0], [Path(f).name for f in files[1:]]
            # rank 0 keeps the manifest: it names every rank's piece before any is written
            run.register(*files)
            comm.barrier()
            piece = run.path(files[1 + comm.rank])
            writers.write_vtu(piece, m.lattice.points[: m.n_owned], data)
            if comm.rank == 0:
                writers.write_pvtu(run.path(name), pieces, data)
        self.frames.append((state.time, name))
        return True

    def plot_damage(self, dmg: np.ndarray, since: float) -> None:
        """A damage map at ``since`` seconds after the failing load, where the case asks for
        plots (gathered on rank 0)."""
        settings = self.model.settings
        if self.run_dir is None or not settings.output.plots:
            return
        name = f"damage_after_{since * 1e3:.3f}ms.png"
        pts, dmg, roles = whole_body(
            self.model, self.model.lattice.points, dmg, overlay.roles(self.model.conditions)
        )
        if pts is not None:
            plots.plot_damage(
                self.run_dir.path(name),
                pts,
                dmg,
                overlay.model_scene(self.model, roles),
                f"{style.si(since, 's')} after the failing load",
            )
