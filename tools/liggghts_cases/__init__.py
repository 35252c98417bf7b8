"""The cases of tools/compare_liggghts.py, our DEM core and LIGGGHTS side by side: common (the
material, the result line, the LIGGGHTS scripts and runs), contacts (restitution, spin-down, wall
impact), box, heap, lift, drum.

Not a command line: the DEM tools import it from their own folder (tools/ on sys.path, as
tools/dem_cases.py), so tools/dem_profile_case.py profiles exactly the compared cases. The input
templates the cases fill in are tools/liggghts/*.in."""
