"""Robots: configuration spaces, kinematics and body geometry (no obstacles here)."""
from .arm import Arm
from .base import Robot, wrap
from .car import Car, CarLike
from .needle import Needle

__all__ = ["Robot", "Arm", "Car", "CarLike", "Needle", "wrap"]
