"""afrlift: an intelligent bucket elevator for alternative fuels.

Stages, each importing only those before it:
``dem`` (C++ DEM core) -> ``elevator`` (scene, measurement, outcome store) -> ``vision``
(sprites, frames, segmentation) -> ``reward`` (Eq. 1) -> ``control`` (Gymnasium env, A3C).
"""

__version__ = "0.1.0"
