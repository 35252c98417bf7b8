// VTK XML output (binary, appended raw) of particles and wall meshes, as ParaView opens it.
//
// The file name picks the dataset: ".vtp" writes XML PolyData (particles as vertices, meshes as
// polygons), ".vtu" writes an XML UnstructuredGrid with the same arrays (VTK_VERTEX and
// VTK_TRIANGLE cells), for readers of unstructured grids only. Each file carries the simulated
// time as the field "TimeValue"; a frame with no particles is a valid empty dataset.
#pragma once

#include <string>

namespace dem {

class Simulation;

// Points = positions; point data radius, id (Int64), type, tag, v, omega.
void write_particles_vtk(const Simulation& sim, const std::string& path);
// Points = vertices of every non-plane mesh; one triangle cell each, cell data "mesh" (index).
void write_meshes_vtk(const Simulation& sim, const std::string& path);

}  // namespace dem
