"""Contact forces on the robot's collision bodies (head, bike frame, wheels), peak over the substeps."""

from __future__ import annotations

import newton
import numpy as np
import warp as wp

SENSED_BODIES = ("bike", "head", "front_wheel", "rear_wheel")


@wp.kernel
def _peak_force_kernel(
    total_force: wp.array(dtype=wp.vec3), peak: wp.array(dtype=float), last: wp.array(dtype=wp.vec3)
):
    i = wp.tid()
    f = total_force[i]
    peak[i] = wp.max(peak[i], wp.length(f))
    last[i] = f


class ContactForces:
    """Per-world contact force of each sensed body against ground and obstacles.

    ``peak`` ``(num_envs, len(bodies))`` is the largest force magnitude over the substeps of the latest
    policy step (so a one-substep landing spike is not missed); ``force`` ``(num_envs, len(bodies), 3)``
    is the force vector at the last substep. Columns follow ``self.bodies``.
    """

    def __init__(self, model: newton.Model, num_envs: int, body_names: tuple[str, ...]) -> None:
        self.bodies = tuple(b for b in SENSED_BODIES if b in body_names)
        self.sensor = newton.sensors.SensorContact(
            model, sensing_bodies=[f"*/{b}" for b in self.bodies], request_contact_attributes=False
        )
        rows = np.asarray(self.sensor.sensing_indices)
        if rows.size != num_envs * len(self.bodies):
            raise RuntimeError(f"contact sensor found {rows.size} bodies, expected {num_envs * len(self.bodies)}")
        labels = [model.body_label[i].rsplit("/", 1)[-1] for i in rows[: len(self.bodies)]]
        self.bodies = tuple(labels)  # sensor row order within a world (ascending body index)
        n = rows.size
        self._peak = wp.zeros(n, dtype=float, device=model.device)
        self._last = wp.zeros(n, dtype=wp.vec3, device=model.device)
        self.peak = wp.to_torch(self._peak).view(num_envs, len(self.bodies))
        self.force = wp.to_torch(self._last).view(num_envs, len(self.bodies), 3)

    def column(self, body: str) -> int:
        """Column of ``body`` in ``peak``/``force``."""
        return self.bodies.index(body)

    def begin_step(self) -> None:
        """Clear the peak accumulator (graph-capturable)."""
        self._peak.zero_()

    def update(self, state: newton.State, contacts: newton.Contacts, observables: object) -> None:
        """Read this substep's forces and fold them into the peak (graph-capturable)."""
        self.sensor.update(state, contacts, observables=observables)
        wp.launch(
            _peak_force_kernel,
            dim=self._peak.shape[0],
            inputs=[self.sensor.total_force],
            outputs=[self._peak, self._last],
            device=self._peak.device,
        )
