#include "vtk_writer.h"

#include <cstdio>
#include <fstream>
#include <iomanip>

#include "dem_core.h"
#include "error.h"
#include "simulation.h"

namespace dem {

namespace {

// Written beside the target and renamed, so a crash never leaves a half-written file.
class AtomicFile {
 public:
  explicit AtomicFile(const std::string& path) : path_(path), tmp_(path + ".tmp") {
    out_.open(tmp_, std::ios::out | std::ios::trunc);
    if (!out_) throw Error(DEM_ERR_IO, "cannot open '" + tmp_ + "' for writing");
    out_ << std::setprecision(9);
  }
  std::ofstream& out() { return out_; }
  void commit() {
    out_.close();
    if (!out_ || std::rename(tmp_.c_str(), path_.c_str()) != 0)
      throw Error(DEM_ERR_IO, "cannot write '" + path_ + "'");
  }
  ~AtomicFile() {
    if (out_.is_open()) {
      out_.close();
      std::remove(tmp_.c_str());
    }
  }

 private:
  std::string path_, tmp_;
  std::ofstream out_;
};

}  // namespace

void write_particles_vtk(const Simulation& sim, const std::string& path) {
  const Particles& p = sim.particles();
  const size_t n = p.size();
  AtomicFile f(path);
  auto& o = f.out();
  o << "# vtk DataFile Version 3.0\nafrlift particles t=" << sim.time() << "\nASCII\nDATASET POLYDATA\n";
  o << "POINTS " << n << " double\n";
  for (size_t i = 0; i < n; ++i) o << p.x(0, i) << ' ' << p.x(1, i) << ' ' << p.x(2, i) << '\n';
  o << "VERTICES " << n << ' ' << 2 * n << '\n';
  for (size_t i = 0; i < n; ++i) o << "1 " << i << '\n';
  o << "POINT_DATA " << n << '\n';
  o << "SCALARS radius double 1\nLOOKUP_TABLE default\n";
  for (size_t i = 0; i < n; ++i) o << p.radius[i] << '\n';
  o << "SCALARS id double 1\nLOOKUP_TABLE default\n";
  for (size_t i = 0; i < n; ++i) o << p.id[i] << '\n';
  o << "SCALARS type int 1\nLOOKUP_TABLE default\n";
  for (size_t i = 0; i < n; ++i) o << p.type[i] << '\n';
  o << "SCALARS tag int 1\nLOOKUP_TABLE default\n";
  for (size_t i = 0; i < n; ++i) o << p.tag[i] << '\n';
  o << "VECTORS v double\n";
  for (size_t i = 0; i < n; ++i) o << p.v(0, i) << ' ' << p.v(1, i) << ' ' << p.v(2, i) << '\n';
  o << "VECTORS omega double\n";
  for (size_t i = 0; i < n; ++i) o << p.omega(0, i) << ' ' << p.omega(1, i) << ' ' << p.omega(2, i) << '\n';
  f.commit();
}

void write_meshes_vtk(const Simulation& sim, const std::string& path) {
  size_t nv = 0, nt = 0;
  for (int m = 0; m < sim.mesh_count(); ++m) {
    if (sim.mesh(m).is_plane) continue;
    nv += sim.mesh(m).vertices.cols();
    nt += sim.mesh(m).triangles.size();
  }
  AtomicFile f(path);
  auto& o = f.out();
  o << "# vtk DataFile Version 3.0\nafrlift meshes t=" << sim.time() << "\nASCII\nDATASET POLYDATA\n";
  o << "POINTS " << nv << " double\n";
  for (int m = 0; m < sim.mesh_count(); ++m) {
    const Mesh& mesh = sim.mesh(m);
    if (mesh.is_plane) continue;
    for (Eigen::Index k = 0; k < mesh.vertices.cols(); ++k)
      o << mesh.vertices(0, k) << ' ' << mesh.vertices(1, k) << ' ' << mesh.vertices(2, k) << '\n';
  }
  o << "POLYGONS " << nt << ' ' << 4 * nt << '\n';
  size_t base = 0;
  for (int m = 0; m < sim.mesh_count(); ++m) {
    const Mesh& mesh = sim.mesh(m);
    if (mesh.is_plane) continue;
    for (const auto& t : mesh.triangles) o << "3 " << base + t[0] << ' ' << base + t[1] << ' ' << base + t[2] << '\n';
    base += mesh.vertices.cols();
  }
  o << "CELL_DATA " << nt << "\nSCALARS mesh int 1\nLOOKUP_TABLE default\n";
  for (int m = 0; m < sim.mesh_count(); ++m) {
    const Mesh& mesh = sim.mesh(m);
    if (mesh.is_plane) continue;
    for (size_t t = 0; t < mesh.triangles.size(); ++t) o << m << '\n';
  }
  f.commit();
}

}  // namespace dem
