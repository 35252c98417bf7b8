// Legacy VTK (POLYDATA, ASCII) output of particles and wall meshes, as ParaView opens it.
#pragma once

#include <string>

namespace dem {

class Simulation;

void write_particles_vtk(const Simulation& sim, const std::string& path);
void write_meshes_vtk(const Simulation& sim, const std::string& path);

}  // namespace dem
