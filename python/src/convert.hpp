// Conversions between Python and pkmlab for the bindings: points and matrices (NumPy), the
// configuration of a run (a file path or a dict written as TOML text for the strict reader),
// result JSON as Python objects, and the GIL released around C++ work.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <nlohmann/json.hpp>
#include <string>

#include "core/machine.hpp"
#include "core/types.hpp"
#include "experiments/config/toml.hpp"

namespace pkmlab::python {

namespace py = pybind11;

// A point or vector of three finite numbers from any sequence or array; throws pkmlab::Error
// naming `what` otherwise.
Vec3 vec3(const py::handle& v, const char* what);

// The machine's own quantities, sized by it (core/task_space.hpp), from any sequence or array of
// finite numbers; each throws pkmlab::Error naming `what`, the count expected and what the
// numbers are ("p: expected 7 numbers (a pose of this machine: x, y, z, then the unit quaternion
// w, x, y, z)"); for three numbers the message begins "expected three numbers", as before.
//   pose          m.npose(): R^n the point; R^3 x SO(3) p, then the quaternion (w, x, y, z) of
//                 R, normalised on the way in (a zero quaternion is refused)
//   task_vector   m.nv(): a velocity, acceleration, task-space force (R^3 x SO(3): the world
//                 twist (p_dot, omega), the wrench (f, n))
//   joint_vector  m.nq(): joint values, forces, one number per joint
TaskPose pose(const py::handle& v, const Machine& m, const char* what);
TaskVector task_vector(const py::handle& v, const Machine& m, const char* what);
JointVector joint_vector(const py::handle& v, const Machine& m, const char* what);
//   file_coordinates  m.nv(): the pose's coordinates as files give them (TaskSpace::to_file:
//                 R^n the point; R^3 x SO(3) x, y, z in m, then roll, pitch, yaw in deg)
TaskVector file_coordinates(const py::handle& v, const Machine& m, const char* what);
// Rows x cols of a column-major Eigen matrix; n values as a 1-D array.
py::array_t<double> array(const double* col_major, py::ssize_t rows, py::ssize_t cols);
py::array_t<double> vector_array(const double* v, py::ssize_t n);
// An Eigen vector (of the machine's dimension) as a 1-D array, a matrix as a 2-D one.
template <class Derived>
py::array_t<double> array(const Eigen::MatrixBase<Derived>& m) {
  const typename Derived::PlainObject p = m;  // column-major
  if constexpr (Derived::ColsAtCompileTime == 1) {
    return vector_array(p.data(), static_cast<py::ssize_t>(p.size()));
  } else {
    return array(p.data(), static_cast<py::ssize_t>(p.rows()), static_cast<py::ssize_t>(p.cols()));
  }
}

// Where a configuration comes from: a file (str or os.PathLike), or a dict written as TOML text
// under the name "<dict>" (its values: tables, arrays, str, bool, int, float). Read with the GIL.
struct ConfigSource {
  std::string path;  // empty for a dict
  std::string text;  // the dict's TOML text
  bool is_file() const { return !path.empty(); }
  std::string name() const { return is_file() ? path : "<dict>"; }
};
ConfigSource config_source(const py::handle& config);
// Loads and parses it (the strict reader's errors name the file, line, field and reason). Needs
// no GIL.
TomlTable load(const ConfigSource& c);

// JSON (result files' vocabulary) as Python objects: dict, list, str, int, float, bool, None.
py::object to_python(const nlohmann::json& j);

}  // namespace pkmlab::python
