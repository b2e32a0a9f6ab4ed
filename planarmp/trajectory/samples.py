"""A trajectory as time-stamped samples, and its CSV and JSON forms."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: the CSV's columns, SI units and radians; x, y, theta: the pose point (a real car's rear axle)
COLUMNS = ("t", "x", "y", "theta", "v", "a", "steer", "steer_rate")


@dataclass
class Trajectory:
    """Samples (k, 8) in `COLUMNS` order: time [s], pose [m, m, rad], signed speed [m/s]
    (negative reversing), acceleration of the signed speed [m/s^2], steering angle [rad] and its
    rate [rad/s]; at rest at the first and last sample."""

    samples: np.ndarray
    #: [s] at which the car stops to change direction
    cusp_times: list[float] = field(default_factory=list)
    #: what building it measured: planning seconds, the driven curve's length, how many steering
    #: jumps were smoothed or left to be steered at standstill
    stats: dict = field(default_factory=dict)
    #: the path (k, 3) it drives and its sample step [s] (None: not known)
    path: np.ndarray | None = field(default=None, repr=False, compare=False)
    dt: float | None = None

    def drives(self, states, dt: float) -> bool:
        """True when this trajectory was built for the path through `states` at sample step dt."""
        Q = np.asarray(states, float)
        return self.dt == dt and self.path is not None and self.path.shape == Q.shape and np.array_equal(self.path, Q)

    def column(self, name: str) -> np.ndarray:
        return self.samples[:, COLUMNS.index(name)]

    def at(self, times, *names: str) -> np.ndarray:
        """Columns `names` at `times` [s] (k, len(names)), linear in time between samples (the
        heading unwrapped first, so it turns the short way)."""
        t = self.column("t")
        return np.stack([np.interp(times, t, np.unwrap(self.column(n)) if n == "theta" else self.column(n))
                         for n in names], axis=-1)

    @property
    def duration(self) -> float:
        """Seconds from the start to the goal."""
        return float(self.samples[-1, 0] - self.samples[0, 0])

    def to_csv(self, path: str) -> None:
        np.savetxt(path, self.samples, delimiter=",", header=",".join(COLUMNS), comments="", fmt="%.12g")

    def to_json(self) -> dict:
        return {"columns": list(COLUMNS), "samples": np.round(self.samples, 9).tolist(),
                "duration_s": self.duration, "cusp_times": self.cusp_times, "stats": self.stats}
