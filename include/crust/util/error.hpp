// One error family for the whole project. `main` catches it, cleans up, exits non-zero.
#pragma once

#include <stdexcept>
#include <string>

namespace crust {

class Error : public std::runtime_error {
 public:
  // busy: a resource another run holds (its work directory).
  enum class Kind { config, input, geometry, resource, usage, busy };
  Error(Kind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

inline Error input_error(const std::string& file, const std::string& what) {
  return Error(Error::Kind::input, file + ": " + what);
}
inline Error config_error(const std::string& what) { return Error(Error::Kind::config, what); }
inline Error geometry_error(const std::string& what) { return Error(Error::Kind::geometry, what); }
inline Error resource_error(const std::string& what) { return Error(Error::Kind::resource, what); }

}  // namespace crust
