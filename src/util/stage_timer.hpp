// Wall-clock time per named stage of the step, for the progress line and run/bench.
#pragma once
#include <omp.h>

#include <array>
#include <string_view>

namespace isph {

enum class Stage { neighbours, operators, ppe_assembly, amg_setup, ppe_solve, io, count };

inline constexpr std::array<std::string_view, static_cast<int>(Stage::count)> stage_names = {
    "neighbours", "operators", "ppe_assembly", "amg_setup", "ppe_solve", "io"};

struct StageTimes {
  std::array<double, static_cast<int>(Stage::count)> seconds{};
  void add(Stage s, double dt) { seconds[static_cast<int>(s)] += dt; }
  double total() const {
    double t = 0;
    for (double s : seconds) t += s;
    return t;
  }
};

/// Adds the lifetime of the object to one stage.
class ScopedStage {
public:
  ScopedStage(StageTimes& times, Stage stage) : times_(times), stage_(stage), start_(omp_get_wtime()) {}
  ~ScopedStage() { times_.add(stage_, omp_get_wtime() - start_); }

private:
  StageTimes& times_;
  Stage stage_;
  double start_;
};

}  // namespace isph
