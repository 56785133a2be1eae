#include "parallel/domain_decomposition.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <type_traits>

namespace isph {

namespace {

// A particle travels as one record of doubles, one per field the declaration marks for MPI
// (particles/particle_fields.def); ids and kinds are exact as doubles up to 2^53.
const int particle_record = ParticleStore::mpi_record_length();

void pack(const ParticleStore& s, std::size_t a, std::vector<double>& out) {
  s.for_each_field([&](const FieldInfo& info, const auto& field) {
    if (info.in_mpi_records) out.push_back(static_cast<double>(field[a]));
  });
}

void append(ParticleStore& s, const double* r) {
  int k = 0;
  s.for_each_field([&](const FieldInfo& info, auto& field) {
    using T = typename std::decay_t<decltype(field)>::value_type;
    field.push_back(info.in_mpi_records ? static_cast<T>(r[k++]) : T{});
  });
  s.owner.push_back(-1);
  s.partner.push_back(-1);
}

}  // namespace

DomainDecomposition::DomainDecomposition(MPI_Comm comm, const DomainBox& box, double halo_width,
                                         const ParticleStore& global)
    : comm_(comm), box_(box), halo_width_(halo_width) {
  MPI_Comm_rank(comm, &rank_);
  MPI_Comm_size(comm, &ranks_);
  cuts_.assign(ranks_ + 1, 0.0);
  cuts_.back() = box.length_x;
  owned_ = global.size();
  if (ranks_ == 1) return;
  // Equal particle counts per slab, each particle counted at its home x (a dummy at its edge's).
  std::vector<std::int32_t> index_of_id(global.size(), -1);
  for (std::size_t a = 0; a < global.size(); ++a) index_of_id.at(global.id[a]) = static_cast<std::int32_t>(a);
  std::vector<double> home(global.size());
  for (std::size_t a = 0; a < global.size(); ++a) {
    const std::size_t h = global.kind[a] == Kind::dummy ? index_of_id.at(global.owner_id[a]) : a;
    home[a] = box.wrap_x(global.x[h]) - box.x_min;
  }
  // The edge particles a dummy interpolates between (its owner and partner) stay on one rank:
  // a cut that would pass between them moves behind the last of them.
  double& tied_lo = tied_lo_;
  double& tied_hi = tied_hi_;
  tied_lo = box.length_x;
  for (std::size_t a = 0; a < global.size(); ++a) {
    if (global.kind[a] != Kind::dummy || global.partner_id[a] < 0) continue;
    for (std::int64_t e : {global.owner_id[a], global.partner_id[a]}) {
      const double x = home[index_of_id.at(e)];
      tied_lo = std::min(tied_lo, x);
      tied_hi = std::max(tied_hi, x);
    }
  }
  std::sort(home.begin(), home.end());
  for (int r = 1; r < ranks_; ++r) {
    const std::size_t k = global.size() * r / ranks_;
    cuts_[r] = 0.5 * (home[k - 1] + home[k]);
    if (cuts_[r] > tied_lo && cuts_[r] <= tied_hi) cuts_[r] = tied_hi + 1e-9 * box.length_x;
  }
  for (int r = 0; r < ranks_; ++r)
    if (cuts_[r + 1] - cuts_[r] < 2 * halo_width)
      throw std::invalid_argument(std::to_string(ranks_) + " MPI ranks make slabs narrower than two "
                                  "kernel supports along the channel: use fewer ranks");
  send_index_.resize(ranks_);
  send_buffer_.resize(ranks_);
  for (auto& c : counts_) c.assign(ranks_, 0);
}

std::vector<double> cost_balanced_cuts(const std::vector<double>& cost, double length, int ranks, double tied_lo,
                                       double tied_hi, double min_width) {
  const double total = std::accumulate(cost.begin(), cost.end(), 0.0);
  const double bin = length / static_cast<double>(cost.size());
  std::vector<double> cuts(ranks + 1, 0.0);
  cuts.back() = length;
  double below = 0;  // cost of the bins before k
  std::size_t k = 0;
  for (int r = 1; r < ranks; ++r) {
    const double target = total * r / ranks;
    while (k < cost.size() && below + cost[k] < target) below += cost[k++];
    const double inside = k < cost.size() && cost[k] > 0 ? (target - below) / cost[k] : 0.0;
    cuts[r] = std::min((static_cast<double>(k) + inside) * bin, length);
    if (cuts[r] > tied_lo && cuts[r] <= tied_hi) cuts[r] = tied_hi + 1e-9 * length;
  }
  for (int r = 0; r < ranks; ++r)
    if (cuts[r + 1] - cuts[r] < min_width) return {};
  return cuts;
}

double DomainDecomposition::imbalance(double local_cost) const {
  if (ranks_ == 1) return 1.0;
  return max(local_cost) / std::max(sum(local_cost) / ranks_, 1e-300);
}

bool DomainDecomposition::rebalance(ParticleStore& s, const std::vector<double>& cost) {
  if (ranks_ == 1) return false;
  if (s.size() != owned_ || cost.size() != owned_) throw std::logic_error("rebalance: ghosts present or costs missing");
  // Bins of an eighth of the halo: the cuts land within that of the balanced position.
  const std::size_t bins = std::clamp<std::size_t>(static_cast<std::size_t>(box_.length_x / (halo_width_ / 8)), 64,
                                                   std::size_t{1} << 16);
  std::vector<double> histogram(bins, 0.0);
  for (std::size_t a = 0; a < owned_; ++a) {
    const double x = box_.wrap_x(s.kind[a] == Kind::dummy ? s.x[s.owner[a]] : s.x[a]) - box_.x_min;
    histogram[std::min(bins - 1, static_cast<std::size_t>(x / box_.length_x * static_cast<double>(bins)))] += cost[a];
  }
  MPI_Allreduce(MPI_IN_PLACE, histogram.data(), static_cast<int>(bins), MPI_DOUBLE, MPI_SUM, comm_);
  std::vector<double> cuts = cost_balanced_cuts(histogram, box_.length_x, ranks_, tied_lo_, tied_hi_, 2 * halo_width_);
  if (cuts.empty()) return false;
  // Every rank holds the same histogram, hence the same cuts.
  cuts_ = std::move(cuts);
  hand_over(s, true);
  return true;
}

std::pair<double, double> DomainDecomposition::slab(int r) const {
  return {box_.x_min + cuts_[r], box_.x_min + cuts_[r + 1]};
}

int DomainDecomposition::slab_of(double x) const {
  const double s = box_.wrap_x(x) - box_.x_min;
  const int r = static_cast<int>(std::upper_bound(cuts_.begin() + 1, cuts_.end() - 1, s) - cuts_.begin()) - 1;
  return std::clamp(r, 0, ranks_ - 1);
}

int DomainDecomposition::home_rank(const ParticleStore& s, std::size_t a) const {
  if (s.kind[a] == Kind::dummy) return slab_of(s.x[s.owner[a]]);
  return slab_of(s.x[a]);
}

void DomainDecomposition::keep_owned(ParticleStore& s) {
  if (ranks_ > 1) {
    s.refresh_owner_indices();
    std::vector<char> keep(s.size());
    for (std::size_t a = 0; a < s.size(); ++a) keep[a] = home_rank(s, a) == rank_;
    s.compact(keep);
    s.refresh_owner_indices();
  }
  owned_ = s.size();
}

void DomainDecomposition::drop_ghosts(ParticleStore& s) const {
  if (s.size() != owned_) s.resize(owned_);
}

void DomainDecomposition::exchange(const std::vector<std::vector<double>>& send,
                                   std::vector<double>& received, int record) {
  std::vector<int>& send_counts = counts_[0];
  std::vector<int>& recv_counts = counts_[1];
  std::vector<int>& send_displ = counts_[2];
  std::vector<int>& recv_displ = counts_[3];
  for (int q = 0; q < ranks_; ++q) send_counts[q] = static_cast<int>(send[q].size());
  MPI_Alltoall(send_counts.data(), 1, MPI_INT, recv_counts.data(), 1, MPI_INT, comm_);
  std::vector<double>& flat = send_flat_;
  flat.clear();
  int total_send = 0, total_recv = 0;
  for (int q = 0; q < ranks_; ++q) {
    send_displ[q] = total_send;
    recv_displ[q] = total_recv;
    total_send += send_counts[q];
    total_recv += recv_counts[q];
  }
  flat.reserve(total_send);
  for (int q = 0; q < ranks_; ++q) flat.insert(flat.end(), send[q].begin(), send[q].end());
  received.resize(total_recv);
  MPI_Alltoallv(flat.data(), send_counts.data(), send_displ.data(), MPI_DOUBLE, received.data(),
                recv_counts.data(), recv_displ.data(), MPI_DOUBLE, comm_);
  if (total_recv % record != 0) throw std::logic_error("halo exchange: truncated record");
}

void DomainDecomposition::migrate(ParticleStore& s) {
  if (ranks_ == 1) return;
  if (s.size() != owned_) throw std::logic_error("migrate: ghosts present");
  hand_over(s, false);
}

void DomainDecomposition::hand_over(ParticleStore& s, bool walls_too) {
  for (auto& b : send_buffer_) b.clear();
  std::vector<char> keep(s.size(), 1);
  for (std::size_t a = 0; a < s.size(); ++a) {
    if (!walls_too && s.kind[a] != Kind::fluid) continue;
    const int q = home_rank(s, a);
    if (q == rank_) continue;
    pack(s, a, send_buffer_[q]);
    keep[a] = 0;
  }
  exchange(send_buffer_, recv_buffer_, particle_record);
  s.compact(keep);
  for (std::size_t k = 0; k < recv_buffer_.size(); k += particle_record) append(s, &recv_buffer_[k]);
  s.refresh_owner_indices();
  owned_ = s.size();
}

void DomainDecomposition::exchange_ghosts(ParticleStore& s, std::vector<std::int32_t>& column) {
  if (ranks_ == 1) return;
  drop_ghosts(s);
  column.resize(owned_);
  // Each rank's extent about its slab centre (drifted particles included).
  double extent[2] = {0, 0};
  const double centre = box_.x_min + 0.5 * (cuts_[rank_] + cuts_[rank_ + 1]);
  extent[0] = 0.5 * box_.length_x;
  extent[1] = -0.5 * box_.length_x;
  for (std::size_t a = 0; a < owned_; ++a) {
    const double d = box_.wrap_dx(s.x[a] - centre);
    extent[0] = std::min(extent[0], d);
    extent[1] = std::max(extent[1], d);
  }
  std::vector<double>& extents = extents_;
  extents.resize(2 * ranks_);
  MPI_Allgather(extent, 2, MPI_DOUBLE, extents.data(), 2, MPI_DOUBLE, comm_);
  stamp_.assign(owned_, -1);
  for (int q = 0; q < ranks_; ++q) {
    send_index_[q].clear();
    send_buffer_[q].clear();
    if (q == rank_) continue;
    const double centre_q = box_.x_min + 0.5 * (cuts_[q] + cuts_[q + 1]);
    const double lo = extents[2 * q] - halo_width_, hi = extents[2 * q + 1] + halo_width_;
    auto mark = [&](std::size_t a) {
      if (stamp_[a] == q) return;
      stamp_[a] = q;
      send_index_[q].push_back(static_cast<std::int32_t>(a));
    };
    for (std::size_t a = 0; a < owned_; ++a) {
      const double d = box_.wrap_dx(s.x[a] - centre_q);
      if (d < lo || d > hi) continue;
      if (s.kind[a] == Kind::dummy) {  // its pressure comes from the edge
        mark(s.owner[a]);
        if (s.partner[a] >= 0) mark(s.partner[a]);
      }
      mark(a);
    }
    for (std::int32_t a : send_index_[q]) {
      pack(s, a, send_buffer_[q]);
      send_buffer_[q].push_back(static_cast<double>(column[a]));
    }
  }
  exchange(send_buffer_, recv_buffer_, particle_record + 1);
  for (std::size_t k = 0; k < recv_buffer_.size(); k += particle_record + 1) {
    append(s, &recv_buffer_[k]);
    column.push_back(static_cast<std::int32_t>(recv_buffer_[k + particle_record]));
  }
  s.refresh_owner_indices();
}

void DomainDecomposition::update_ghosts(std::initializer_list<std::vector<double>*> fields) {
  if (ranks_ == 1) return;
  const int record = static_cast<int>(fields.size());
  for (int q = 0; q < ranks_; ++q) {
    send_buffer_[q].clear();
    for (std::int32_t a : send_index_[q])
      for (const std::vector<double>* f : fields) send_buffer_[q].push_back((*f)[a]);
  }
  exchange(send_buffer_, recv_buffer_, record);
  std::size_t ghost = owned_;
  for (std::size_t k = 0; k < recv_buffer_.size(); k += record, ++ghost) {
    int field = 0;
    for (std::vector<double>* f : fields) {
      if (f->size() <= ghost) throw std::logic_error("update_ghosts: field without room for ghosts");
      (*f)[ghost] = recv_buffer_[k + field++];
    }
  }
}

const ParticleStore& DomainDecomposition::gather(const ParticleStore& s) {
  if (ranks_ == 1) return s;
  std::vector<double> mine;
  mine.reserve(owned_ * particle_record);
  for (std::size_t a = 0; a < owned_; ++a) pack(s, a, mine);
  const int count = static_cast<int>(mine.size());
  std::vector<int> counts(ranks_), displ(ranks_);
  MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm_);
  int total = 0;
  for (int q = 0; q < ranks_; ++q) {
    displ[q] = total;
    total += counts[q];
  }
  std::vector<double> all(rank_ == 0 ? total : 0);
  MPI_Gatherv(mine.data(), count, MPI_DOUBLE, all.data(), counts.data(), displ.data(), MPI_DOUBLE,
              0, comm_);
  gathered_.resize(0);
  if (rank_ != 0) return gathered_;
  const std::size_t n = all.size() / particle_record;
  ParticleStore unordered;
  for (std::size_t k = 0; k < all.size(); k += particle_record) append(unordered, &all[k]);
  // Ids are unique but not 0..N-1 once particles have split and merged.
  std::vector<std::int32_t> by_id(n);
  std::iota(by_id.begin(), by_id.end(), 0);
  std::sort(by_id.begin(), by_id.end(), [&](std::int32_t a, std::int32_t b) { return unordered.id[a] < unordered.id[b]; });
  unordered.reorder(by_id);
  gathered_ = std::move(unordered);
  return gathered_;
}

double DomainDecomposition::sum(double value) const {
  if (ranks_ > 1) MPI_Allreduce(MPI_IN_PLACE, &value, 1, MPI_DOUBLE, MPI_SUM, comm_);
  return value;
}

void DomainDecomposition::sum(double* values, int count) const {
  if (ranks_ > 1) MPI_Allreduce(MPI_IN_PLACE, values, count, MPI_DOUBLE, MPI_SUM, comm_);
}

std::int64_t DomainDecomposition::sum(std::int64_t value) const {
  if (ranks_ > 1) MPI_Allreduce(MPI_IN_PLACE, &value, 1, MPI_INT64_T, MPI_SUM, comm_);
  return value;
}

std::vector<std::int64_t> DomainDecomposition::all_gather(const std::vector<std::int64_t>& values) const {
  if (ranks_ == 1) return values;
  const int count = static_cast<int>(values.size());
  std::vector<int> counts(ranks_), displacements(ranks_, 0);
  MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, comm_);
  for (int q = 1; q < ranks_; ++q) displacements[q] = displacements[q - 1] + counts[q - 1];
  std::vector<std::int64_t> all(displacements.back() + counts.back());
  MPI_Allgatherv(values.data(), count, MPI_INT64_T, all.data(), counts.data(), displacements.data(), MPI_INT64_T,
                 comm_);
  return all;
}

std::int64_t DomainDecomposition::exclusive_sum(std::int64_t value) const {
  std::int64_t below = 0;
  if (ranks_ > 1) MPI_Exscan(&value, &below, 1, MPI_INT64_T, MPI_SUM, comm_);
  return rank_ == 0 ? 0 : below;
}

double DomainDecomposition::max(double value) const {
  if (ranks_ > 1) MPI_Allreduce(MPI_IN_PLACE, &value, 1, MPI_DOUBLE, MPI_MAX, comm_);
  return value;
}

double DomainDecomposition::min(double value) const {
  if (ranks_ > 1) MPI_Allreduce(MPI_IN_PLACE, &value, 1, MPI_DOUBLE, MPI_MIN, comm_);
  return value;
}

bool DomainDecomposition::any(bool value) const {
  int v = value;
  if (ranks_ > 1) MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_INT, MPI_LOR, comm_);
  return v != 0;
}

std::optional<std::string> DomainDecomposition::first_message(
    const std::optional<std::string>& message) const {
  if (ranks_ == 1) return message;
  int first = message ? rank_ : ranks_;
  MPI_Allreduce(MPI_IN_PLACE, &first, 1, MPI_INT, MPI_MIN, comm_);
  if (first == ranks_) return std::nullopt;
  std::string text = rank_ == first ? *message : std::string();
  int length = static_cast<int>(text.size());
  MPI_Bcast(&length, 1, MPI_INT, first, comm_);
  text.resize(length);
  MPI_Bcast(text.data(), length, MPI_CHAR, first, comm_);
  return text;
}

}  // namespace isph
