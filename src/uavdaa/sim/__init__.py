"""Simulation: kinematics, sensing and filters, the step loop, results and metrics."""
from uavdaa.sim.engine import simulate
from uavdaa.sim.kinematics import arc_step
from uavdaa.sim.result import SimResult
from uavdaa.sim.sensing import KalmanFilter, LowPassFilter

__all__ = ["simulate", "arc_step", "SimResult", "KalmanFilter", "LowPassFilter"]
