// Sinks: boxes that remove every particle whose centre enters them and add its mass to a
// counter per tag (later: the bucket the particle was loaded in).
#pragma once

#include <cstdint>
#include <map>

#include "vec.h"

namespace dem {

struct Sink {
  Vec3 lo, hi;
  std::map<int, double> mass_by_tag;
  int64_t removed = 0;
  bool contains(const Vec3& x) const {
    return (x.array() >= lo.array()).all() && (x.array() <= hi.array()).all();
  }
};

}  // namespace dem
