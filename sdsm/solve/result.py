"""The result of a run, and the recovery of physical fields from it."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from sdsm.assembly.model import Model


@dataclass(frozen=True)
class InputSeries:
    """The values an actuator input ``id`` took in a stepped run, one per output time:
    ``values[k]`` was held over ``[time[k], time[k+1])`` (zero-order hold; the last repeats
    the last step's)."""

    id: str
    time: np.ndarray
    values: np.ndarray
    units: str
    description: str
    attrs: dict = field(default_factory=dict)

    def at(self, times: np.ndarray) -> np.ndarray:
        """The values held from each of ``times`` on (``times`` among the series' own)."""
        k = np.clip(np.searchsorted(self.time, times), 0, self.time.size - 1)
        return self.values[k]


@dataclass(frozen=True)
class Result:
    """Independent coordinates ``z``, ``z'`` at the output ``time`` [s], solver statistics
    and, for a stepped run (:class:`sdsm.Simulation`), the actuator ``inputs`` applied.

    Everything physical (every component's generalized coordinates, fields on a grid, body
    motions) is recovered on demand by the methods below through ``Q = R lam(t) + T z``.
    """

    model: Model
    time: np.ndarray
    z: np.ndarray
    zdot: np.ndarray
    stats: dict = field(default_factory=dict)
    inputs: tuple[InputSeries, ...] = ()

    def prescribed(self) -> np.ndarray:
        """``(3, nt, n_lam)``: prescribed motions and their first two rates at the times."""
        laws = self.model.prescribed
        if not laws:
            return np.zeros((3, self.time.size, 0))
        return np.stack([law.evaluate(self.time)[:3] for law in laws], axis=-1)

    def zddot(self) -> np.ndarray:
        """Accelerations of the independent coordinates at the output times (the equations of
        motion solved at each, through the model's fused kernel; in a stepped run with the
        actuator inputs applied from each time on: the right limit).

        All times at once (:meth:`sdsm.assembly.kernel.Kernel.accelerations` on the table of
        coefficient vectors, :func:`sdsm.solve.batched.coefficient_table`, the per-step
        coefficient functions called on the array of times): the per-time kernel's sums row by
        row, so the values agree with it to round-off."""
        from sdsm.solve.batched import coefficient_table

        kernel = self.model.kernel
        y = np.concatenate([self.z, self.zdot], axis=1)
        loads = self.input_loads()
        if self.time.size:
            out = kernel.accelerations(*coefficient_table(kernel, self.time), y, loads)
            if out is not None:
                return out
        # a mass matrix that is not positive definite somewhere: time by time, which stops
        # with the first such time
        out = np.empty_like(self.z)
        for k, t in enumerate(self.time.tolist()):
            kernel.fill(t)
            out[k] = kernel.solve(t, kernel.residual(t, y[k]) + loads[k])
        return out

    def input_loads(self) -> np.ndarray:
        """``(nt, n_z)``: the reduced actuator loads ``B u`` at the output times (zero
        without inputs)."""
        if not self.inputs:
            return np.zeros_like(self.z)
        control = self.model.meta.control
        by_id = {s.id: s for s in self.inputs}
        u = np.column_stack([by_id[i].at(self.time) for i in control.ids])
        return u @ control.B.T

    def coordinates(self):
        """``(Q, Q', Q'')`` of every component, shape ``(nt, n_Q)`` each."""
        red = self.model.reduction
        lam = self.prescribed()
        return (red.expand(self.z, lam[0]), red.expand(self.zdot, lam[1]),
                red.expand(self.zddot(), lam[2]))

    def fields(self, xi, coordinates=None) -> dict:
        """Per distributed component id, the fields on the grid ``xi`` (see
        :meth:`sdsm.components.distributed.Distributed.fields`), plus its coordinates ``q``.
        ``xi`` is one array for all components or a mapping ``{id: array}``."""
        q, qd, _ = coordinates if coordinates is not None else self.coordinates()
        out = {}
        for comp, sl in self.model.components:
            grid = xi[comp.id] if isinstance(xi, dict) else xi
            f = comp.fields(self.time, q[:, sl], qd[:, sl], grid)
            f["q"] = q[:, sl]
            out[comp.id] = f
        return out

    def plate_fields(self, grids: dict, coordinates=None) -> dict:
        """Per plate or membrane id, its grid fields over ``(nt, nx, ny)`` on ``grids[id] =
        (x, y)`` [m] (:func:`sdsm.components.plate.plate_fields`: displacement, velocity and
        for a plate the moments and shear forces), plus its coefficients ``q``."""
        from sdsm.components.plate import edge_fields, plate_fields

        q, qd, _ = coordinates if coordinates is not None else self.coordinates()
        out = {}
        for plate, sl in self.model.plates:
            x, y = grids[plate.id]
            f = plate_fields(plate, q[:, sl], qd[:, sl], x, y)
            f["q"] = q[:, sl]
            f["edges"] = edge_fields(plate, q[:, sl], qd[:, sl], x, y)
            out[plate.id] = f
        return out

    def end_moments(self, coordinates=None) -> dict:
        """Per beam with end-slope coordinates, ``{"start": M(0), "end": M(l)}`` [N m] at the
        output times: the reactions at the slope coordinates
        (:func:`sdsm.assembly.reactions.end_moments`), which converge much faster than the
        ``bending_moment`` field at the ends."""
        rows = self.model.meta.end_moments
        if not rows:
            return {}
        _, _, qdd = coordinates if coordinates is not None else self.coordinates()
        red, lam = self.model.reduction, self.prescribed()
        zdd = (qdd - lam[2] @ red.R.T) @ red.T
        out: dict = {}
        for row in rows:
            out.setdefault(row.beam.id, {})[row.end] = row.moment(
                self.model, self.time, self.z, self.zdot, zdd, lam)
        return out

    def rotating_fields(self, xi, coordinates=None) -> dict:
        """Per rotating Timoshenko beam id, its fields on the grid ``xi`` (slope angle, strains,
        their gradients, axial and shear force, bending moment: see
        :meth:`sdsm.components.timoshenko.TimoshenkoBeam.fields`), plus its coordinates ``q``.
        ``xi`` is one array for all beams or a mapping ``{id: array}``."""
        q = (coordinates if coordinates is not None else self.coordinates())[0]
        out = {}
        for beam, sl in self.model.rotating:
            grid = xi[beam.id] if isinstance(xi, dict) else xi
            f = beam.fields(q[:, sl], grid)
            f["q"] = q[:, sl]
            out[beam.id] = f
        return out

    def bodies(self, coordinates=None) -> dict:
        """Per point mass or rigid body and direction: ``displacement``, ``velocity``,
        ``acceleration`` of the vibration (axial: about the nominal motion, also given as
        ``nominal_*``). A rigid body's are those of its centre of mass, and its ``rotation``
        (when it has one) gives the angle [rad], rate [rad/s] and angular acceleration
        [rad/s^2], positive when it turns the lateral axis towards the axial (downward) one.
        A sheave with a prescribed rotation also has ``rotation.drive_torque`` [N m], the
        torque its drive applies (:mod:`sdsm.assembly.reactions`); a torque-driven one the
        torque given. A conveyance on guide ropes also has ``lateral.guide_force_<point>`` [N],
        the lateral force the guide rope at its point ``<point>`` exerts on it (through the
        rigid join or the shoe: :func:`sdsm.assembly.reactions.contacts`)."""
        q, qd, qdd = coordinates if coordinates is not None else self.coordinates()
        out = {}
        for name, dofs, nominal in self.model.bodies:
            per = {}
            for direction, i in dofs.items():
                d = {"displacement": q[:, i], "velocity": qd[:, i], "acceleration": qdd[:, i]}
                if direction == "axial":
                    rows = nominal.evaluate(self.time) if nominal is not None else np.zeros(
                        (4, self.time.size))
                    d.update(nominal_position=rows[0], nominal_velocity=rows[1],
                             nominal_acceleration=rows[2])
                per[direction] = d
            out[name] = per
        drives = self.model.meta.drives
        if drives:  # motion-driven sheaves: the torque their drive applies [N m]
            red, lam = self.model.reduction, self.prescribed()
            zdd = (qdd - lam[2] @ red.R.T) @ red.T
            for drive in drives:
                out[drive.sheave]["rotation"]["drive_torque"] = drive.torque(
                    self.model, self.time, self.z, self.zdot, zdd, lam)
        for sheave, law in self.model.meta.torque_drives:  # the torque given
            out[sheave]["rotation"]["drive_torque"] = law.evaluate(self.time)[0]
        contacts = self.model.meta.contacts
        if contacts:  # guide ropes: the lateral force each exerts on its conveyance [N]
            red, lam = self.model.reduction, self.prescribed()
            zdd = (qdd - lam[2] @ red.R.T) @ red.T
            for contact in contacts:
                key = "guide_force_" + contact.point.split(".", 1)[1]
                out[contact.body]["lateral"][key] = contact.force(
                    self.model, self.time, self.z, self.zdot, zdd, lam)
        return out
