#include "io/output.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <type_traits>
#include <stdexcept>

#include "io/atomic_file.hpp"
#include "version.hpp"

namespace isph {

namespace {
std::string snapshot_name(std::int64_t index) {
  char name[32];
  std::snprintf(name, sizeof name, "snap_%06lld.h5", static_cast<long long>(index));
  return name;
}
}  // namespace

RunOutput::RunOutput(const Parameters& params, bool writer, const Continuation& from)
    : dir_(params.output.directory), writer_(writer), budget_(params.output.momentum_budget),
      surface_(params.geometry.body != BodyShape::none) {
  if (!writer_) return;
  const bool in_place = continues_in_place(params);
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) throw std::runtime_error("cannot create output folder " + dir_ + ": " + ec.message());
  std::string forces_header =
      "step,t,dt,cd,cl,cd_p,cd_v,cl_p,cl_v,body_force,bulk_velocity,max_speed,"
      "ppe_iterations,ppe_residual,wall_seconds";
  if (surface_) forces_header += ",cd_surface,cl_surface,cd_surface_v,cl_surface_v";
  if (budget_) forces_header += ",drive_x,body_x,plates_x,budget_residual";
  std::string quality_header;
  if (params.output.quality_interval > 0)
    quality_header = "step,t,kernel_sum_min,kernel_sum_max,kernel_sum_rms,min_spacing,"
                     "divergence_rms,divergence_max";
  if (!quality_header.empty() && params.refinement.levels > 0) {
    std::vector<std::string> groups;
    for (int l = 0; l <= params.refinement.levels; ++l) groups.push_back("l" + std::to_string(l));
    groups.push_back("interface");
    for (const std::string& g : groups)
      for (const char* column : {"fluid", "kernel_sum_min", "kernel_sum_max", "kernel_sum_rms", "divergence_rms"})
        quality_header += std::string(",") + column + "_" + g;
    quality_header += ",waiting_merges,closest_x,closest_y,closest_id_a,closest_id_b,closest_level_a,closest_level_b";
  }
  // Both histories are read (and checked) before anything in the folder changes, so that one
  // that cannot be extended leaves the folder as it was.
  const auto forces_rows = in_place ? earlier_rows("forces.csv", forces_header, from.step)
                                    : std::vector<std::string>{};
  const auto quality_rows = in_place && !quality_header.empty()
                                ? earlier_rows("quality.csv", quality_header, from.step)
                                : std::vector<std::string>{};
  for (std::int64_t i = 0; in_place && i < from.snapshot_index; ++i) {
    const std::string name = snapshot_name(i);
    if (!std::filesystem::exists(dir_ + "/" + name)) continue;
    const SnapshotHeader h = read_snapshot_header(dir_ + "/" + name);
    snapshots_.push_back({name, h.time, h.particles});
  }
  start_history(forces_, "forces.csv", forces_header, forces_rows);
  forces_ << std::setprecision(10);
  if (!quality_header.empty()) {
    start_history(quality_, "quality.csv", quality_header, quality_rows);
    quality_ << std::setprecision(8);
  }
  std::ostringstream nml;
  nml << "! isph " << code_version << "\n! resolved parameters of the run from '"
      << params.input_path << "' (defaults included)\n";
  write_parameters(nml, params);
  about_ = {std::filesystem::path(params.input_path).stem().string(), nml.str()};
  write_text_atomically(dir_ + "/parameters.nml", about_.parameters);
  for (const char* stale : {"status.txt", "summary.txt"}) std::remove((dir_ + "/" + stale).c_str());
  if (!snapshots_.empty()) write_xdmf();
}

bool RunOutput::continues_in_place(const Parameters& params) {
  if (params.restart.file.empty()) return false;
  std::error_code ec;
  const auto folder = std::filesystem::absolute(params.restart.file).parent_path();
  return std::filesystem::equivalent(folder, params.output.directory, ec) && !ec;
}

std::vector<std::string> RunOutput::earlier_rows(const std::string& name,
                                                 const std::string& header,
                                                 std::int64_t last_step) const {
  const std::string path = dir_ + "/" + name;
  // A .part is the newer: a leg that had started from the finished file was killed.
  const std::string earlier = std::filesystem::exists(path + ".part") ? path + ".part" : path;
  std::vector<std::string> rows;
  std::ifstream in(earlier);
  std::string line;
  if (!in || !std::getline(in, line)) return rows;
  if (line != header)
    throw std::runtime_error("cannot continue " + earlier + " in place: its columns are not this "
                             "run's (" + line + ")");
  const auto columns = std::count(header.begin(), header.end(), ',');
  while (std::getline(in, line)) {
    // A row cut short by a kill, or a step after the restart, is not part of this history.
    const auto comma = line.find(',');
    if (comma == std::string::npos || std::count(line.begin(), line.end(), ',') != columns) continue;
    try {
      if (std::stoll(line.substr(0, comma)) <= last_step) rows.push_back(line);
    } catch (const std::exception&) {
    }
  }
  return rows;
}

void RunOutput::start_history(std::ofstream& file, const std::string& name,
                              const std::string& header, const std::vector<std::string>& rows) {
  const std::string path = dir_ + "/" + name, part = path + ".part";
  file.open(part, std::ios::trunc);
  if (!file) throw std::runtime_error("cannot write " + part);
  file << header << '\n';
  for (const std::string& row : rows) file << row << '\n';
  file.flush();
  if (!file) throw std::runtime_error("cannot write " + part);
  std::remove(path.c_str());  // an earlier finished file: this run's history is the .part now
}

RunOutput::~RunOutput() {
  if (writer_ && !finished_) forces_.close();  // left as forces.csv.part: the run did not end cleanly
}

void RunOutput::force_row(const ForceRow& r) {
  if (!writer_) return;
  forces_ << r.step << ',' << r.t << ',' << r.dt << ',' << r.cd << ',' << r.cl << ',' << r.cd_p
          << ',' << r.cd_v << ',' << r.cl_p << ',' << r.cl_v << ',' << r.body_force << ','
          << r.bulk_velocity << ',' << r.max_speed << ',' << r.ppe_iterations << ','
          << r.ppe_residual << ',' << r.wall_seconds;
  if (surface_) forces_ << ',' << r.cd_surface << ',' << r.cl_surface << ',' << r.cd_surface_v << ',' << r.cl_surface_v;
  if (budget_)
    forces_ << ',' << r.drive_x << ',' << r.body_x << ',' << r.plates_x << ',' << r.budget_residual;
  forces_ << '\n';
}

void RunOutput::quality_row(std::int64_t step, double t, const std::vector<double>& values) {
  if (!writer_) return;
  quality_ << step << ',' << t;
  for (double v : values) quality_ << ',' << v;
  quality_ << '\n';
}

void RunOutput::snapshot(const ParticleStore& s, double time, std::int64_t index) {
  if (!writer_) return;
  const std::string name = snapshot_name(index);
  write_snapshot(dir_ + "/" + name, s, time, about_);
  snapshots_.push_back({name, time, s.size()});
  write_xdmf();
}

namespace {
// One HDF5 dataset of a snapshot or the averaged-field file, as an XDMF DataItem.
struct XdmfItem {
  const std::string& file;
  std::string dimensions;
  std::string dataset;
  const char* number_type;
  int precision;
};
std::ostream& operator<<(std::ostream& x, const XdmfItem& d) {
  return x << "<DataItem Dimensions=\"" << d.dimensions << "\" NumberType=\"" << d.number_type
           << "\" Precision=\"" << d.precision << "\" Format=\"HDF\">" << d.file << ":/" << d.dataset
           << "</DataItem>";
}
}  // namespace

void RunOutput::write_xdmf() {
  // Polyvertex cells (one per particle; the readers number them), positions as one (N x 2) XY
  // array and the vectors as (N x 3) arrays: the layout that ParaView's XDMF, Xdmf3ReaderS and
  // Xdmf3ReaderT readers all load (tests/cli/paraview.sh opens it with each).
  std::ostringstream x;
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
    << "  <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const auto& s : snapshots_) {
    const std::string n = std::to_string(s.particles);
    x << "   <Grid Name=\"" << s.file << "\" GridType=\"Uniform\">\n"
      << "    <Time Value=\"" << std::setprecision(12) << s.time << "\"/>\n"
      << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n
      << "\" NodesPerElement=\"1\"/>\n"
      << "    <Geometry GeometryType=\"XY\">\n     " << XdmfItem{s.file, n + " 2", "position", "Float", 8}
      << "\n    </Geometry>\n";
#define ISPH_XDMF_VECTOR(dataset, first, second, components, units, meaning)                     \
  if (std::string_view(#dataset) != "position")                                                \
    x << "    <Attribute Name=\"" #dataset "\" AttributeType=\"Vector\" Center=\"Node\">\n     " \
      << XdmfItem{s.file, n + " " #components, #dataset, "Float", 8} << "\n    </Attribute>\n";
    ISPH_SNAPSHOT_VECTORS(ISPH_XDMF_VECTOR)
#undef ISPH_XDMF_VECTOR
    // The scalar snapshot fields of the declaration (particles/particle_fields.def).
    ParticleStore{}.for_each_field([&](const FieldInfo& info, const auto& field) {
      using T = typename std::decay_t<decltype(field)>::value_type;
      if (!info.in_snapshots || in_snapshot_vector(info.name)) return;
      const char* type = std::is_floating_point_v<T> ? "Float" : sizeof(T) == 1 ? "Char" : "Int";
      const std::string name(info.name);
      x << "    <Attribute Name=\"" << name << "\" AttributeType=\"Scalar\" Center=\"Node\">\n     "
        << XdmfItem{s.file, n, name, type, static_cast<int>(sizeof(T))} << "\n    </Attribute>\n";
    });
    x << "   </Grid>\n";
  }
  x << "  </Grid>\n </Domain>\n</Xdmf>\n";
  write_text_atomically(dir_ + "/snapshots.xmf", x.str());
}

void RunOutput::restart(const RestartState& state, const std::string& name) {
  if (!writer_) return;
  // The rows up to this state reach the disk before the restart that a continuation keeps
  // them by: after a kill at any moment the folder holds every row the restart covers.
  sync_history(forces_, "forces.csv.part");
  if (quality_.is_open()) sync_history(quality_, "quality.csv.part");
  write_restart(dir_ + "/" + name, state, about_);
}

void RunOutput::sync_history(std::ofstream& file, const std::string& name) {
  file.flush();
  if (!file) throw std::runtime_error("cannot write " + dir_ + "/" + name);
  sync_file(dir_ + "/" + name);
}

void RunOutput::averaged_fields(const SamplingGrid& grid, const AveragedFields& fields) {
  if (!writer_) return;
  write_averaged_fields(dir_ + "/fields_mean.h5", grid, fields, about_);
  // XDMF: the grid is uniform (nodes at whole multiples of the spacing), written as a
  // 3DCoRectMesh one node thick with origin and spacing in z, y, x order. ParaView draws a
  // 2DRectMesh with VXVY geometry as a line (every point's coordinates fall in [-2, 0]).
  const std::size_t nx = grid.x.size(), ny = grid.y.size();
  const double dx = nx > 1 ? (grid.x.back() - grid.x.front()) / static_cast<double>(nx - 1) : 1.0;
  const double dy = ny > 1 ? (grid.y.back() - grid.y.front()) / static_cast<double>(ny - 1) : 1.0;
  const std::string file = "fields_mean.h5", dims = "1 " + std::to_string(ny) + " " + std::to_string(nx);
  std::ostringstream x;
  x << std::setprecision(17) << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
    << "  <Grid Name=\"time_average\" GridType=\"Uniform\">\n"
    << "   <Time Value=\"" << fields.t_last << "\"/>\n"
    << "   <Topology TopologyType=\"3DCoRectMesh\" Dimensions=\"" << dims << "\"/>\n"
    << "   <Geometry GeometryType=\"ORIGIN_DXDYDZ\">\n"
    << "    <DataItem Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">0 "
    << (ny ? grid.y[0] : 0.0) << " " << (nx ? grid.x[0] : 0.0) << "</DataItem>\n"
    << "    <DataItem Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">1 "
    << dy << " " << dx << "</DataItem>\n   </Geometry>\n";
  for (const char* name : {"u", "v", "p", "count"}) {
    const bool count = name[0] == 'c';
    x << "   <Attribute Name=\"" << name << "\" AttributeType=\"Scalar\" Center=\"Node\">\n    "
      << XdmfItem{file, dims, name, count ? "Int" : "Float", count ? 4 : 8} << "\n   </Attribute>\n";
  }
  x << "   <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n    "
    << XdmfItem{file, dims + " 3", "velocity", "Float", 8} << "\n   </Attribute>\n";
  x << "  </Grid>\n </Domain>\n</Xdmf>\n";
  write_text_atomically(dir_ + "/fields_mean.xmf", x.str());
}

void RunOutput::record_failure(const std::string& why) noexcept {
  if (!writer_ || finished_) return;
  try {
    write_text_atomically(dir_ + "/status.txt", "failed: " + why + "\n");
  } catch (...) {
  }
}

void RunOutput::finish(const std::string& status, const std::string& summary) {
  if (!writer_) return;
  forces_.close();
  if (!forces_) throw std::runtime_error("cannot write " + dir_ + "/forces.csv.part");
  std::filesystem::rename(dir_ + "/forces.csv.part", dir_ + "/forces.csv");
  if (quality_.is_open()) {
    quality_.close();
    if (!quality_) throw std::runtime_error("cannot write " + dir_ + "/quality.csv.part");
    std::filesystem::rename(dir_ + "/quality.csv.part", dir_ + "/quality.csv");
  }
  write_text_atomically(dir_ + "/summary.txt", summary);
  write_text_atomically(dir_ + "/status.txt", status + "\n");
  finished_ = true;
}

}  // namespace isph
