#include "io/hdf5_io.hpp"

#include <hdf5.h>

#include <algorithm>
#include <functional>
#include <stdexcept>
#include <type_traits>

#include "io/atomic_file.hpp"

namespace isph {

namespace {

// Closes an HDF5 handle on scope exit.
struct Handle {
  hid_t id;
  herr_t (*close)(hid_t);
  ~Handle() {
    if (id >= 0) close(id);
  }
};

template <class T>
hid_t memory_type();
template <>
hid_t memory_type<Kind>() { return H5T_NATIVE_INT8; }
template <>
hid_t memory_type<Wall>() { return H5T_NATIVE_INT8; }
template <>
hid_t memory_type<double>() { return H5T_NATIVE_DOUBLE; }
template <>
hid_t memory_type<std::int64_t>() { return H5T_NATIVE_INT64; }
template <>
[[maybe_unused]] hid_t memory_type<std::int8_t>() { return H5T_NATIVE_INT8; }
template <>
hid_t memory_type<std::int32_t>() { return H5T_NATIVE_INT32; }

// A (rows x columns) dataset from row-major data.
template <class T>
void write_matrix(hid_t file, const std::string& name, const std::vector<T>& data,
                  std::size_t rows, std::size_t columns) {
  if (data.size() != rows * columns) throw std::logic_error("HDF5: " + name + " has the wrong size");
  const hsize_t dims[2] = {static_cast<hsize_t>(rows), static_cast<hsize_t>(columns)};
  Handle space{H5Screate_simple(2, dims, nullptr), H5Sclose};
  Handle set{H5Dcreate2(file, name.c_str(), memory_type<T>(), space.id, H5P_DEFAULT, H5P_DEFAULT,
                        H5P_DEFAULT), H5Dclose};
  if (set.id < 0 || H5Dwrite(set.id, memory_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    throw std::runtime_error("HDF5: cannot write dataset " + name);
}

template <class T>
void write_array(hid_t file, const std::string& name, const T* data, std::size_t n) {
  const hsize_t dims[1] = {static_cast<hsize_t>(n)};
  Handle space{H5Screate_simple(1, dims, nullptr), H5Sclose};
  Handle set{H5Dcreate2(file, name.c_str(), memory_type<T>(), space.id, H5P_DEFAULT, H5P_DEFAULT,
                        H5P_DEFAULT), H5Dclose};
  if (set.id < 0 || H5Dwrite(set.id, memory_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    throw std::runtime_error("HDF5: cannot write dataset " + name);
}

template <class T>
void write_array(hid_t file, const std::string& name, const std::vector<T>& data) {
  write_array(file, name, data.data(), data.size());
}

template <class T>
void write_scalar(hid_t file, const std::string& name, T value) {
  write_array(file, name, &value, 1);
}

template <class T>
std::vector<T> read_array(hid_t file, const std::string& name, const std::string& path) {
  Handle set{H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose};
  if (set.id < 0) throw std::runtime_error(path + ": no dataset '" + name + "'");
  Handle space{H5Dget_space(set.id), H5Sclose};
  hsize_t dims[1] = {0};
  if (H5Sget_simple_extent_ndims(space.id) != 1) throw std::runtime_error(path + ": bad " + name);
  H5Sget_simple_extent_dims(space.id, dims, nullptr);
  std::vector<T> data(dims[0]);
  if (dims[0] > 0 &&
      H5Dread(set.id, memory_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    throw std::runtime_error(path + ": cannot read " + name);
  return data;
}

// A dataset of any rank, flattened row-major.
template <class T>
std::vector<T> read_flat(hid_t file, const std::string& name, const std::string& path) {
  Handle set{H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose};
  if (set.id < 0) throw std::runtime_error(path + ": no dataset '" + name + "'");
  Handle space{H5Dget_space(set.id), H5Sclose};
  const hssize_t n = H5Sget_simple_extent_npoints(space.id);
  std::vector<T> data(n > 0 ? static_cast<std::size_t>(n) : 0);
  if (n > 0 && H5Dread(set.id, memory_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    throw std::runtime_error(path + ": cannot read " + name);
  return data;
}

template <class T>
T read_scalar(hid_t file, const std::string& name, const std::string& path) {
  const auto v = read_array<T>(file, name, path);
  if (v.size() != 1) throw std::runtime_error(path + ": '" + name + "' is not a scalar");
  return v[0];
}

// The fields the declaration (particles/particle_fields.def) puts in a snapshot or a restart.
void write_particles(hid_t file, const ParticleStore& s, bool restart) {
  s.for_each_field([&](const FieldInfo& info, const auto& field) {
    if (restart ? info.in_restart : info.in_snapshots) write_array(file, std::string(info.name), field);
  });
}

void create_and_fill(const std::string& path, const std::function<void(hid_t)>& fill) {
  write_atomically(path, [&](const std::string& tmp) {
    Handle file{H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose};
    if (file.id < 0) throw std::runtime_error("HDF5: cannot create " + tmp);
    fill(file.id);
  });
}

}  // namespace

void write_snapshot(const std::string& path, const ParticleStore& s, double time) {
  create_and_fill(path, [&](hid_t file) {
    write_particles(file, s, false);
    write_scalar(file, "time", time);
  });
}

void write_restart(const std::string& path, const RestartState& st) {
  create_and_fill(path, [&](hid_t file) {
    write_particles(file, st.particles, true);
#define ISPH_WRITE_STEP(type, name, units, meaning) write_scalar(file, #name, st.step_state.name);
#define ISPH_WRITE_SCHEDULE(type, name, units, meaning) write_scalar(file, #name, st.schedule.name);
    ISPH_STEP_SCALARS(ISPH_WRITE_STEP)
    ISPH_SCHEDULE_SCALARS(ISPH_WRITE_SCHEDULE)
#undef ISPH_WRITE_STEP
#undef ISPH_WRITE_SCHEDULE
    std::vector<double> t, cd, cl, bulk, force;
    for (const auto& h : st.steady_history) {
      t.push_back(h.t); cd.push_back(h.cd); cl.push_back(h.cl);
      bulk.push_back(h.bulk); force.push_back(h.body_force);
    }
    write_array(file, "steady_t", t);
    write_array(file, "steady_cd", cd);
    write_array(file, "steady_cl", cl);
    write_array(file, "steady_bulk", bulk);
    write_array(file, "steady_body_force", force);
    // Averaged-field blocks, concatenated (each block one row of nodes).
    std::vector<double> t_first, t_last, su, sv, sp;
    std::vector<std::int64_t> samples;
    std::vector<std::int32_t> count;
    for (const SampleBlock& b : st.sampling_blocks) {
      t_first.push_back(b.t_first);
      t_last.push_back(b.t_last);
      samples.push_back(b.samples);
      su.insert(su.end(), b.u.begin(), b.u.end());
      sv.insert(sv.end(), b.v.begin(), b.v.end());
      sp.insert(sp.end(), b.p.begin(), b.p.end());
      count.insert(count.end(), b.count.begin(), b.count.end());
    }
    write_array(file, "sampling_t_first", t_first);
    write_array(file, "sampling_t_last", t_last);
    write_array(file, "sampling_samples", samples);
    write_array(file, "sampling_u", su);
    write_array(file, "sampling_v", sv);
    write_array(file, "sampling_p", sp);
    write_array(file, "sampling_count", count);
  });
}

void write_averaged_fields(const std::string& path, const SamplingGrid& grid,
                           const AveragedFields& f) {
  create_and_fill(path, [&](hid_t file) {
    write_array(file, "x", grid.x);
    write_array(file, "y", grid.y);
    write_matrix(file, "u", f.u, grid.y.size(), grid.x.size());
    write_matrix(file, "v", f.v, grid.y.size(), grid.x.size());
    write_matrix(file, "p", f.p, grid.y.size(), grid.x.size());
    write_matrix(file, "count", f.count, grid.y.size(), grid.x.size());
    write_scalar(file, "samples", f.samples);
    write_scalar(file, "t_first", f.t_first);
    write_scalar(file, "t_last", f.t_last);
  });
}

// HDF5's own error printing off for the life of the object (errors are reported by exceptions).
struct QuietHdf5 {
  H5E_auto2_t handler = nullptr;
  void* data = nullptr;
  QuietHdf5() {
    H5Eget_auto2(H5E_DEFAULT, &handler, &data);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, handler, data); }
};

void read_averaged_fields(const std::string& path, SamplingGrid& grid, AveragedFields& f) {
  QuietHdf5 quiet;
  Handle file{H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
  if (file.id < 0) throw std::runtime_error(path + ": not an HDF5 file");
  grid.x = read_array<double>(file.id, "x", path);
  grid.y = read_array<double>(file.id, "y", path);
  f.u = read_flat<double>(file.id, "u", path);
  f.v = read_flat<double>(file.id, "v", path);
  f.p = read_flat<double>(file.id, "p", path);
  f.count = read_flat<std::int32_t>(file.id, "count", path);
  for (std::size_t len : {f.u.size(), f.v.size(), f.p.size(), f.count.size()})
    if (len != grid.nodes()) throw std::runtime_error(path + ": fields do not match the grid");
  f.samples = read_scalar<std::int64_t>(file.id, "samples", path);
  f.t_first = read_scalar<double>(file.id, "t_first", path);
  f.t_last = read_scalar<double>(file.id, "t_last", path);
}

SnapshotHeader read_snapshot_header(const std::string& path) {
  QuietHdf5 quiet;
  Handle file{H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
  if (file.id < 0) throw std::runtime_error(path + ": not an HDF5 file");
  SnapshotHeader h;
  h.time = read_scalar<double>(file.id, "time", path);
  Handle set{H5Dopen2(file.id, "x", H5P_DEFAULT), H5Dclose};
  if (set.id < 0) throw std::runtime_error(path + ": no dataset 'x'");
  Handle space{H5Dget_space(set.id), H5Sclose};
  h.particles = static_cast<std::size_t>(std::max<hssize_t>(H5Sget_simple_extent_npoints(space.id), 0));
  return h;
}

RestartState read_restart(const std::string& path) {
  QuietHdf5 quiet;
  Handle file{H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
  if (file.id < 0) throw std::runtime_error(path + ": not an HDF5 file");
  RestartState st;
  ParticleStore& s = st.particles;
  std::size_t n = 0;
  bool first = true;
  s.for_each_field([&](const FieldInfo& info, auto& field) {
    using T = typename std::decay_t<decltype(field)>::value_type;
    if (!info.in_restart) return;
    const std::string name(info.name);
    field = read_array<T>(file.id, name, path);
    if (first) n = field.size();
    first = false;
    if (field.size() != n) throw std::runtime_error(path + ": particle arrays differ in length");
  });
  for (std::size_t i = 0; i < n; ++i) {
    const auto kind = static_cast<int>(s.kind[i]), wall = static_cast<int>(s.wall[i]);
    if (kind < 0 || kind > 2 || wall < 0 || wall > 3)
      throw std::runtime_error(path + ": bad particle kind or wall");
  }
  // Fields outside the restart (the interpolation partners are geometry, not state:
  // Simulation::restore takes them from the channel it builds, so a restart may switch
  // scheme.dummy_pressure_point) start at their initial values.
  s.for_each_field([&](const FieldInfo& info, auto& field) {
    if (!info.in_restart) field.clear();
  });
  s.resize(n);
  s.refresh_owner_indices();
#define ISPH_READ_STEP(type, name, units, meaning) st.step_state.name = read_scalar<type>(file.id, #name, path);
#define ISPH_READ_SCHEDULE(type, name, units, meaning) st.schedule.name = read_scalar<type>(file.id, #name, path);
  ISPH_STEP_SCALARS(ISPH_READ_STEP)
  ISPH_SCHEDULE_SCALARS(ISPH_READ_SCHEDULE)
#undef ISPH_READ_STEP
#undef ISPH_READ_SCHEDULE
  const auto t = read_array<double>(file.id, "steady_t", path);
  const auto cd = read_array<double>(file.id, "steady_cd", path);
  const auto cl = read_array<double>(file.id, "steady_cl", path);
  const auto bulk = read_array<double>(file.id, "steady_bulk", path);
  const auto force = read_array<double>(file.id, "steady_body_force", path);
  for (std::size_t i = 0; i < t.size() && i < cd.size() && i < cl.size() && i < bulk.size() &&
                          i < force.size(); ++i)
    st.steady_history.push_back({t[i], cd[i], cl[i], bulk[i], force[i]});
  if (H5Lexists(file.id, "sampling_t_first", H5P_DEFAULT) > 0) {
    const auto t_first = read_array<double>(file.id, "sampling_t_first", path);
    const auto t_last = read_array<double>(file.id, "sampling_t_last", path);
    const auto samples = read_array<std::int64_t>(file.id, "sampling_samples", path);
    const auto su = read_array<double>(file.id, "sampling_u", path);
    const auto sv = read_array<double>(file.id, "sampling_v", path);
    const auto sp = read_array<double>(file.id, "sampling_p", path);
    const auto count = read_array<std::int32_t>(file.id, "sampling_count", path);
    const std::size_t blocks = t_first.size();
    if (t_last.size() != blocks || samples.size() != blocks ||
        (blocks > 0 && (su.size() % blocks != 0 || sv.size() != su.size() ||
                        sp.size() != su.size() || count.size() != su.size())))
      throw std::runtime_error(path + ": inconsistent averaged-field blocks");
    const std::size_t nodes = blocks ? su.size() / blocks : 0;
    for (std::size_t k = 0; k < blocks; ++k) {
      SampleBlock b;
      b.t_first = t_first[k];
      b.t_last = t_last[k];
      b.samples = samples[k];
      const auto from = static_cast<std::ptrdiff_t>(k * nodes), to = from + static_cast<std::ptrdiff_t>(nodes);
      b.u.assign(su.begin() + from, su.begin() + to);
      b.v.assign(sv.begin() + from, sv.begin() + to);
      b.p.assign(sp.begin() + from, sp.begin() + to);
      b.count.assign(count.begin() + from, count.begin() + to);
      st.sampling_blocks.push_back(std::move(b));
    }
  }
  return st;
}

}  // namespace isph
