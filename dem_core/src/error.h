// Errors raised inside the engine; the C ABI turns each into a status code and a message.
#pragma once

#include <stdexcept>
#include <string>

#include "dem_core.h"

namespace dem {

class Error : public std::runtime_error {
 public:
  Error(int code, const std::string& what) : std::runtime_error(what), code_(code) {}
  int code() const { return code_; }

 private:
  int code_;
};

inline Error argument_error(const std::string& what) { return Error(DEM_ERR_ARGUMENT, what); }
inline Error state_error(const std::string& what) { return Error(DEM_ERR_STATE, what); }

}  // namespace dem
