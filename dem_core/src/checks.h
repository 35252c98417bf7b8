// Helpers for argument checks and their messages.
#pragma once

#include <cmath>
#include <sstream>
#include <string>

#include "vec.h"

namespace dem {

inline std::string vec_str(const Vec3& v) {
  std::ostringstream s;
  s << "(" << v[0] << ", " << v[1] << ", " << v[2] << ")";
  return s.str();
}

inline bool finite3(const Vec3& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

}  // namespace dem
