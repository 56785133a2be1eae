#include "io/hdf5_io.hpp"

#include <hdf5.h>

#include <algorithm>
#include <functional>
#include <stdexcept>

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
hid_t memory_type<double>() { return H5T_NATIVE_DOUBLE; }
template <>
hid_t memory_type<std::int64_t>() { return H5T_NATIVE_INT64; }
template <>
hid_t memory_type<std::int8_t>() { return H5T_NATIVE_INT8; }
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

void write_particles(hid_t file, const ParticleStore& s, bool full) {
  write_array(file, "x", s.x);
  write_array(file, "y", s.y);
  write_array(file, "u", s.u);
  write_array(file, "v", s.v);
  write_array(file, "p", s.p);
  write_array(file, "kind", reinterpret_cast<const std::int8_t*>(s.kind.data()), s.size());
  write_array(file, "id", s.id);
  if (!full) return;
  write_array(file, "wall", reinterpret_cast<const std::int8_t*>(s.wall.data()), s.size());
  write_array(file, "owner_id", s.owner_id);
  write_array(file, "normal_x", s.normal_x);
  write_array(file, "normal_y", s.normal_y);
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
    write_scalar(file, "time", st.time);
    write_scalar(file, "step", st.step);
    write_scalar(file, "body_force", st.body_force);
    write_scalar(file, "max_acceleration", st.max_acceleration);
    write_scalar(file, "next_snapshot_time", st.next_snapshot_time);
    write_scalar(file, "snapshot_index", st.snapshot_index);
    write_scalar(file, "next_restart_time", st.next_restart_time);
    write_scalar(file, "wall_seconds", st.wall_seconds);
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
  s.x = read_array<double>(file.id, "x", path);
  s.y = read_array<double>(file.id, "y", path);
  s.u = read_array<double>(file.id, "u", path);
  s.v = read_array<double>(file.id, "v", path);
  s.p = read_array<double>(file.id, "p", path);
  const auto kind = read_array<std::int8_t>(file.id, "kind", path);
  const auto wall = read_array<std::int8_t>(file.id, "wall", path);
  s.id = read_array<std::int64_t>(file.id, "id", path);
  s.owner_id = read_array<std::int64_t>(file.id, "owner_id", path);
  s.normal_x = read_array<double>(file.id, "normal_x", path);
  s.normal_y = read_array<double>(file.id, "normal_y", path);
  const std::size_t n = s.x.size();
  for (std::size_t len : {s.y.size(), s.u.size(), s.v.size(), s.p.size(), kind.size(), wall.size(),
                          s.id.size(), s.owner_id.size(), s.normal_x.size(), s.normal_y.size()})
    if (len != n) throw std::runtime_error(path + ": particle arrays differ in length");
  s.kind.resize(n);
  s.wall.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (kind[i] < 0 || kind[i] > 2 || wall[i] < 0 || wall[i] > 3)
      throw std::runtime_error(path + ": bad particle kind or wall");
    s.kind[i] = static_cast<Kind>(kind[i]);
    s.wall[i] = static_cast<Wall>(wall[i]);
  }
  // The interpolation partners are geometry, not state: Simulation::restore takes them from
  // the channel it builds, so a restart may switch scheme.dummy_pressure_point.
  s.partner_id.assign(n, -1);
  s.owner_weight.assign(n, 1.0);
  s.owner.assign(n, -1);
  s.partner.assign(n, -1);
  s.refresh_owner_indices();
  st.time = read_scalar<double>(file.id, "time", path);
  st.step = read_scalar<std::int64_t>(file.id, "step", path);
  st.body_force = read_scalar<double>(file.id, "body_force", path);
  st.max_acceleration = read_scalar<double>(file.id, "max_acceleration", path);
  st.next_snapshot_time = read_scalar<double>(file.id, "next_snapshot_time", path);
  st.snapshot_index = read_scalar<std::int64_t>(file.id, "snapshot_index", path);
  st.next_restart_time = read_scalar<double>(file.id, "next_restart_time", path);
  // Restart files written before the run's wall time was carried: the legs before count 0 s.
  if (H5Lexists(file.id, "wall_seconds", H5P_DEFAULT) > 0)
    st.wall_seconds = read_scalar<double>(file.id, "wall_seconds", path);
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
