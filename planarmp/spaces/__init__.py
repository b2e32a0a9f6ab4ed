"""Robots: configuration spaces, kinematics and body geometry (no obstacles here)."""
from .arm import Arm
from .base import Robot, wrap
from .car import Car
from .needle import Needle

__all__ = ["Robot", "Arm", "Car", "Needle", "wrap"]
