"""Trajectories for car-like cars: a path turned into what a car can drive, time-stamped poses,
speed and steering within the car's drive limits (`spaces.limits.DriveLimits`).

`driven_curve` replaces each steering jump of a path (where a Reeds-Shepp or Dubins curve's arcs
meet) by continuous-curvature clothoids where they stay clear and within the steering bound,
`profile` gives that curve the time-optimal speed profile under |v|, |a| and the steering rate,
and `Trajectory` holds the samples (CSV, JSON)."""
from .build import TrajectoryError, trajectory
from .samples import Trajectory

__all__ = ["Trajectory", "TrajectoryError", "trajectory"]
