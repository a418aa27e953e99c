"""Vessel models beyond the paper's unicycle: 3-DOF hulls, their actuators and autopilots."""
