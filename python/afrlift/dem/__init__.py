"""afrlift.dem: the C++ DEM core driven from Python (cffi, ABI mode).

>>> from afrlift.dem import Simulation, Material
"""
from afrlift.dem.contact_material import Material, timestep_limits
from afrlift.dem.errors import (DemArgumentError, DemBlowUpError, DemError, DemInsertionError,
                                DemInsertionShortfall)
from afrlift.dem.insertion import InsertionReport
from afrlift.dem.motion import Arc, BeltMotion, BeltPath, Line, Rotation, Translation
from afrlift.dem.simulation import Simulation
from afrlift.dem.vtk_series import VtkSeries

__all__ = ["Simulation", "Material", "Translation", "Rotation", "BeltPath", "Line", "Arc",
           "BeltMotion", "DemError", "DemArgumentError", "DemBlowUpError", "DemInsertionError",
           "DemInsertionShortfall", "InsertionReport", "timestep_limits", "VtkSeries"]
