// Normal deviates for the run generator (see random.hpp).
#include "engine/core/random.hpp"

namespace rvs::engine {

double Random::normal() {
  if (has_spare_normal_) {
    has_spare_normal_ = false;
    return spare_normal_;
  }
  double u, v, s;
  do {
    u = 2.0 * uniform() - 1.0;
    v = 2.0 * uniform() - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double k = std::sqrt(-2.0 * std::log(s) / s);
  spare_normal_ = v * k;
  has_spare_normal_ = true;
  return u * k;
}

}  // namespace rvs::engine
