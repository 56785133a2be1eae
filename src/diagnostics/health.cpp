#include "diagnostics/health.hpp"

#include <cmath>
#include <sstream>

namespace isph {

std::optional<std::string> check_health(const ParticleStore& s, const HealthLimits& lim,
                                        std::size_t count) {
  const std::size_t n = count;
  std::size_t first_bad = n;
#pragma omp parallel for schedule(static) reduction(min : first_bad)
  for (std::size_t a = 0; a < n; ++a) {
    bool bad = !std::isfinite(s.u[a]) || !std::isfinite(s.v[a]) || !std::isfinite(s.p[a]);
    if (s.kind[a] == Kind::fluid) {
      bad = bad || !std::isfinite(s.x[a]) || !std::isfinite(s.y[a]) ||
            std::hypot(s.u[a], s.v[a]) > lim.max_speed || std::fabs(s.y[a]) > lim.half_height + lim.penetration ||
            (lim.body && lim.body->signed_distance(s.x[a], s.y[a]) < -lim.penetration);
    }
    if (bad && a < first_bad) first_bad = a;
  }
  if (first_bad == n) return std::nullopt;
  const std::size_t a = first_bad;
  std::ostringstream msg;
  msg << "particle id " << s.id[a] << " at (" << s.x[a] << ", " << s.y[a] << "): ";
  if (!std::isfinite(s.u[a]) || !std::isfinite(s.v[a]) || !std::isfinite(s.p[a]) ||
      !std::isfinite(s.x[a]) || !std::isfinite(s.y[a]))
    msg << "not a number (u = " << s.u[a] << ", v = " << s.v[a] << ", p = " << s.p[a] << ")";
  else if (std::hypot(s.u[a], s.v[a]) > lim.max_speed)
    msg << "speed " << std::hypot(s.u[a], s.v[a]) << " exceeds the limit " << lim.max_speed;
  else if (std::fabs(s.y[a]) > lim.half_height + lim.penetration)
    msg << "fluid particle has crossed a plate";
  else
    msg << "fluid particle is inside the body";
  return msg.str();
}

}  // namespace isph
