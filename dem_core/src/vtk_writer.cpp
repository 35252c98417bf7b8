#include "vtk_writer.h"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <vector>

#include "dem_core.h"
#include "error.h"
#include "simulation.h"

namespace dem {

namespace {

// Written beside the target and renamed, so a crash never leaves a half-written file.
class AtomicFile {
 public:
  explicit AtomicFile(const std::string& path) : path_(path), tmp_(path + ".tmp") {
    out_.open(tmp_, std::ios::out | std::ios::trunc | std::ios::binary);
    if (!out_) throw Error(DEM_ERR_IO, "cannot open '" + tmp_ + "' for writing");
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

enum class Kind { PolyData, UnstructuredGrid };

bool ends_with(const std::string& s, const char* suffix) {
  const size_t n = std::strlen(suffix);
  return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
}

Kind kind_of(const std::string& path) {
  if (ends_with(path, ".vtp")) return Kind::PolyData;
  if (ends_with(path, ".vtu")) return Kind::UnstructuredGrid;
  throw argument_error("VTK path '" + path +
                       "' must end in .vtp (XML PolyData) or .vtu (XML UnstructuredGrid)");
}

// One data array of the appended block: its XML attributes and its raw bytes.
struct Array {
  std::string name, type;
  int components;
  std::vector<char> bytes;
};

template <class T>
Array array(const std::string& name, const char* type, int components, const std::vector<T>& v) {
  Array a{name, type, components, std::vector<char>(v.size() * sizeof(T))};
  if (!v.empty()) std::memcpy(a.bytes.data(), v.data(), a.bytes.size());
  return a;
}

// Appended raw data: each array is a UInt64 byte count followed by its bytes, in file order.
class XmlDataset {
 public:
  XmlDataset(Kind kind, double time, size_t n_points, size_t n_cells)
      : kind_(kind), time_(time), n_points_(n_points), n_cells_(n_cells) {}

  void point_data(Array a) { point_.push_back(std::move(a)); }
  void cell_data(Array a) { cell_.push_back(std::move(a)); }
  void points(Array a) { points_ = std::move(a); }
  // Cells given as VTK's connectivity + offsets; every cell has the same VTK type.
  void cells(std::vector<int64_t> connectivity, std::vector<int64_t> offsets, uint8_t vtk_type) {
    connectivity_ = std::move(connectivity);
    offsets_ = std::move(offsets);
    cell_type_ = vtk_type;
  }

  void write(std::ostream& o) {
    std::vector<const Array*> order;
    std::ostringstream x;
    x << std::setprecision(17);
    size_t offset = 0;
    auto tag = [&](const Array& a, const std::string& indent) {
      x << indent << "<DataArray type=\"" << a.type << "\" Name=\"" << a.name << "\"";
      if (a.components > 1) x << " NumberOfComponents=\"" << a.components << "\"";
      x << " format=\"appended\" offset=\"" << offset << "\"/>\n";
      offset += sizeof(uint64_t) + a.bytes.size();
      order.push_back(&a);
    };
    const bool poly = kind_ == Kind::PolyData;
    const char* dataset = poly ? "PolyData" : "UnstructuredGrid";
    const bool vertices = cell_type_ == 1;
    uint16_t probe = 1;
    unsigned char first;
    std::memcpy(&first, &probe, 1);
    x << "<?xml version=\"1.0\"?>\n<VTKFile type=\"" << dataset
      << "\" version=\"1.0\" byte_order=\"" << (first ? "LittleEndian" : "BigEndian")
      << "\" header_type=\"UInt64\">\n  <" << dataset << ">\n";
    x << "    <FieldData>\n      <DataArray type=\"Float64\" Name=\"TimeValue\" "
         "NumberOfTuples=\"1\" format=\"ascii\">" << time_ << "</DataArray>\n    </FieldData>\n";
    x << "    <Piece NumberOfPoints=\"" << n_points_ << "\"";
    if (poly) {
      x << " NumberOfVerts=\"" << (vertices ? n_cells_ : 0) << "\" NumberOfLines=\"0\""
        << " NumberOfStrips=\"0\" NumberOfPolys=\"" << (vertices ? 0 : n_cells_) << "\">\n";
    } else {
      x << " NumberOfCells=\"" << n_cells_ << "\">\n";
    }
    x << "      <PointData>\n";
    for (const Array& a : point_) tag(a, "        ");
    x << "      </PointData>\n      <CellData>\n";
    for (const Array& a : cell_) tag(a, "        ");
    x << "      </CellData>\n      <Points>\n";
    tag(points_, "        ");
    x << "      </Points>\n";
    const Array conn = array("connectivity", "Int64", 1, connectivity_);
    const Array offs = array("offsets", "Int64", 1, offsets_);
    const Array types = array("types", "UInt8", 1, std::vector<uint8_t>(n_cells_, cell_type_));
    const char* cells = poly ? (vertices ? "Verts" : "Polys") : "Cells";
    x << "      <" << cells << ">\n";
    tag(conn, "        ");
    tag(offs, "        ");
    if (!poly) tag(types, "        ");
    x << "      </" << cells << ">\n    </Piece>\n  </" << dataset << ">\n"
      << "  <AppendedData encoding=\"raw\">\n   _";
    o << x.str();
    for (const Array* a : order) {
      const uint64_t n = a->bytes.size();
      o.write(reinterpret_cast<const char*>(&n), sizeof n);
      if (n) o.write(a->bytes.data(), static_cast<std::streamsize>(n));
    }
    o << "\n  </AppendedData>\n</VTKFile>\n";
  }

 private:
  Kind kind_;
  double time_;
  size_t n_points_, n_cells_;
  std::vector<Array> point_, cell_;
  Array points_{"Points", "Float64", 3, {}};
  std::vector<int64_t> connectivity_, offsets_;
  uint8_t cell_type_ = 1;
};

std::vector<double> columns(const Vec3Array& m, size_t n) {
  std::vector<double> out(3 * n);
  for (size_t i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) out[3 * i + d] = m(d, static_cast<Eigen::Index>(i));
  return out;
}

}  // namespace

void write_particles_vtk(const Simulation& sim, const std::string& path) {
  const Kind kind = kind_of(path);
  const Particles& p = sim.particles();
  const size_t n = p.size();
  XmlDataset ds(kind, sim.time(), n, n);
  ds.points(array("Points", "Float64", 3, columns(p.x, n)));
  ds.point_data(array("radius", "Float64", 1, std::vector<double>(p.radius.begin(), p.radius.begin() + n)));
  ds.point_data(array("id", "Int64", 1, std::vector<int64_t>(p.id.begin(), p.id.begin() + n)));
  ds.point_data(array("type", "Int32", 1, std::vector<int32_t>(p.type.begin(), p.type.begin() + n)));
  ds.point_data(array("tag", "Int32", 1, std::vector<int32_t>(p.tag.begin(), p.tag.begin() + n)));
  ds.point_data(array("v", "Float64", 3, columns(p.v, n)));
  ds.point_data(array("omega", "Float64", 3, columns(p.omega, n)));
  std::vector<int64_t> conn(n), offs(n);
  for (size_t i = 0; i < n; ++i) {
    conn[i] = static_cast<int64_t>(i);
    offs[i] = static_cast<int64_t>(i + 1);
  }
  ds.cells(std::move(conn), std::move(offs), 1);  // VTK_VERTEX
  AtomicFile f(path);
  ds.write(f.out());
  f.commit();
}

void write_meshes_vtk(const Simulation& sim, const std::string& path) {
  const Kind kind = kind_of(path);
  std::vector<double> xyz;
  std::vector<int64_t> conn, offs;
  std::vector<int32_t> mesh_index;
  int64_t base = 0;
  for (int m = 0; m < sim.mesh_count(); ++m) {
    const Mesh& mesh = sim.mesh(m);
    if (mesh.is_plane) continue;
    for (Eigen::Index k = 0; k < mesh.vertices.cols(); ++k)
      for (int d = 0; d < 3; ++d) xyz.push_back(mesh.vertices(d, k));
    for (const auto& t : mesh.triangles) {
      for (int c = 0; c < 3; ++c) conn.push_back(base + t[c]);
      offs.push_back(static_cast<int64_t>(conn.size()));
      mesh_index.push_back(m);
    }
    base += mesh.vertices.cols();
  }
  XmlDataset ds(kind, sim.time(), xyz.size() / 3, offs.size());
  ds.points(array("Points", "Float64", 3, xyz));
  ds.cell_data(array("mesh", "Int32", 1, mesh_index));
  ds.cells(std::move(conn), std::move(offs), 5);  // VTK_TRIANGLE
  AtomicFile f(path);
  ds.write(f.out());
  f.commit();
}

}  // namespace dem
