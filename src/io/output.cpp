#include "io/output.hpp"

#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "io/atomic_file.hpp"
#include "version.hpp"

namespace isph {

RunOutput::RunOutput(const Parameters& params, bool writer)
    : dir_(params.output.directory), writer_(writer), budget_(params.output.momentum_budget) {
  if (!writer_) return;
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) throw std::runtime_error("cannot create output folder " + dir_ + ": " + ec.message());
  std::ostringstream nml;
  nml << "! isph " << code_version << "\n! resolved parameters of the run from '"
      << params.input_path << "' (defaults included)\n";
  write_parameters(nml, params);
  write_text_atomically(dir_ + "/parameters.nml", nml.str());
  std::remove((dir_ + "/status.txt").c_str());
  forces_.open(dir_ + "/forces.csv.part", std::ios::trunc);
  if (!forces_) throw std::runtime_error("cannot write " + dir_ + "/forces.csv.part");
  forces_ << "step,t,dt,cd,cl,cd_p,cd_v,cl_p,cl_v,body_force,bulk_velocity,max_speed,"
             "ppe_iterations,ppe_residual,wall_seconds";
  if (budget_) forces_ << ",drive_x,body_x,plates_x,budget_residual";
  forces_ << "\n" << std::setprecision(10);
  if (params.output.quality_interval > 0) {
    quality_.open(dir_ + "/quality.csv.part", std::ios::trunc);
    if (!quality_) throw std::runtime_error("cannot write " + dir_ + "/quality.csv.part");
    quality_ << "step,t,kernel_sum_min,kernel_sum_max,kernel_sum_rms,min_spacing,divergence_rms,"
                "divergence_max\n"
             << std::setprecision(8);
  }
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
  if (budget_)
    forces_ << ',' << r.drive_x << ',' << r.body_x << ',' << r.plates_x << ',' << r.budget_residual;
  forces_ << '\n';
}

void RunOutput::quality_row(std::int64_t step, double t, const std::array<double, 6>& values) {
  if (!writer_) return;
  quality_ << step << ',' << t;
  for (double v : values) quality_ << ',' << v;
  quality_ << '\n';
}

void RunOutput::snapshot(const ParticleStore& s, double time, std::int64_t index) {
  if (!writer_) return;
  char name[32];
  std::snprintf(name, sizeof name, "snap_%06lld.h5", static_cast<long long>(index));
  write_snapshot(dir_ + "/" + name, s, time);
  snapshots_.push_back({name, time, s.size()});
  write_xdmf();
}

void RunOutput::write_xdmf() {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
    << "  <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const auto& s : snapshots_) {
    auto item = [&](const std::string& field, const char* type, int precision) {
      std::ostringstream d;
      d << "<DataItem Dimensions=\"" << s.particles << "\" NumberType=\"" << type
        << "\" Precision=\"" << precision << "\" Format=\"HDF\">" << s.file << ":/" << field
        << "</DataItem>";
      return d.str();
    };
    x << "   <Grid Name=\"" << s.file << "\" GridType=\"Uniform\">\n"
      << "    <Time Value=\"" << std::setprecision(12) << s.time << "\"/>\n"
      << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << s.particles << "\"/>\n"
      << "    <Geometry GeometryType=\"X_Y\">\n     " << item("x", "Float", 8) << "\n     "
      << item("y", "Float", 8) << "\n    </Geometry>\n";
    const std::pair<const char*, std::pair<const char*, int>> fields[] = {
        {"u", {"Float", 8}}, {"v", {"Float", 8}}, {"p", {"Float", 8}},
        {"kind", {"Char", 1}}, {"id", {"Int", 8}}};
    for (const auto& [name, type] : fields)
      x << "    <Attribute Name=\"" << name << "\" AttributeType=\"Scalar\" Center=\"Node\">\n     "
        << item(name, type.first, type.second) << "\n    </Attribute>\n";
    x << "   </Grid>\n";
  }
  x << "  </Grid>\n </Domain>\n</Xdmf>\n";
  write_text_atomically(dir_ + "/snapshots.xmf", x.str());
}

void RunOutput::restart(const RestartState& state, const std::string& name) {
  if (!writer_) return;
  write_restart(dir_ + "/" + name, state);
}

void RunOutput::averaged_fields(const SamplingGrid& grid, const AveragedFields& fields) {
  if (!writer_) return;
  write_averaged_fields(dir_ + "/fields_mean.h5", grid, fields);
  // XDMF: a rectilinear grid (node coordinates x, y) with the averaged fields on its nodes.
  const std::size_t nx = grid.x.size(), ny = grid.y.size();
  std::ostringstream x;
  auto item = [&](const std::string& field, std::size_t rows, std::size_t columns, const char* type) {
    std::ostringstream d;
    d << "<DataItem Dimensions=\"" << rows;
    if (columns) d << " " << columns;
    d << "\" NumberType=\"" << type << "\" Precision=\"" << (type[0] == 'F' ? 8 : 4)
      << "\" Format=\"HDF\">fields_mean.h5:/" << field << "</DataItem>";
    return d.str();
  };
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
    << "  <Grid Name=\"time_average\" GridType=\"Uniform\">\n"
    << "   <Topology TopologyType=\"2DRectMesh\" Dimensions=\"" << ny << " " << nx << "\"/>\n"
    << "   <Geometry GeometryType=\"VXVY\">\n    " << item("x", nx, 0, "Float") << "\n    "
    << item("y", ny, 0, "Float") << "\n   </Geometry>\n";
  for (const char* name : {"u", "v", "p", "count"})
    x << "   <Attribute Name=\"" << name << "\" AttributeType=\"Scalar\" Center=\"Node\">\n    "
      << item(name, ny, nx, name[0] == 'c' ? "Int" : "Float") << "\n   </Attribute>\n";
  x << "  </Grid>\n </Domain>\n</Xdmf>\n";
  write_text_atomically(dir_ + "/fields_mean.xmf", x.str());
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
