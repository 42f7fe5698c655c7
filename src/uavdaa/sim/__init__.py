"""Simulation: sensing and filters, the step loop, the compiled fleet stepper, results and metrics."""
from uavdaa.kinematics import arc_step
from uavdaa.sim.engine import Simulation, simulate
from uavdaa.sim.result import SimResult
from uavdaa.sim.sensing import KalmanFilter, LowPassFilter
from uavdaa.sim.vertical import Simulation3D  # registers the 3-D step loop with simulate

__all__ = ["simulate", "Simulation", "Simulation3D", "arc_step", "SimResult", "KalmanFilter", "LowPassFilter"]
