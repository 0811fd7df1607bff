#include "python/src/convert.hpp"

#include <cmath>
#include <sstream>

#include "core/errors.hpp"

namespace pkmlab::python {

namespace {

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// Whether v is a 1-D array (or sequence) of n numbers, into `a` as doubles.
bool numbers(const py::handle& v, py::ssize_t n, DoubleArray& a) {
  try {
    a = DoubleArray::ensure(v);
  } catch (const py::error_already_set&) {
    return false;
  }
  return a && a.ndim() == 1 && a.shape(0) == n;
}

std::string count_text(int n) { return n == 3 ? "three" : std::to_string(n); }

// "x, y, z" from the task space's coordinates (their TaskVector names: "rx", ... for rotations).
std::string names(const TaskSpace& space, int from, int to, bool rates) {
  std::string out;
  for (int i = from; i < to; ++i) {
    const TaskCoordinate& c = space.coordinates()[static_cast<std::size_t>(i)];
    out += (out.empty() ? "" : ", ") + (rates ? c.rate_name : c.name);
  }
  return out;
}

[[noreturn]] void wrong_count(const char* what, int n, const std::string& of) {
  throw Error(std::string(what) + ": expected " + count_text(n) + " numbers (" + of + ")");
}

template <class Out>
Out read(const py::handle& v, int n, const char* what, const std::string& of,
         const char* finite_word) {
  DoubleArray a;
  if (!numbers(v, n, a)) wrong_count(what, n, of);
  Out out(n);
  for (int i = 0; i < n; ++i) out(i) = a.at(i);
  if (!out.allFinite()) throw Error(std::string(what) + ": not a finite " + finite_word);
  return out;
}

}  // namespace

Vec3 vec3(const py::handle& v, const char* what) {
  DoubleArray a;
  if (!numbers(v, 3, a)) throw Error(std::string(what) + ": expected three numbers");
  const Vec3 out(a.at(0), a.at(1), a.at(2));
  if (!out.allFinite()) throw Error(std::string(what) + ": not a finite point");
  return out;
}

TaskPose pose(const py::handle& v, const Machine& m, const char* what) {
  const TaskSpace& space = m.task_space();
  const int n = space.npose();
  if (!space.has_orientation())
    return read<TaskPose>(v, n, what, "a point of this machine: " + names(space, 0, n, false),
                          "point");
  TaskPose x = read<TaskPose>(
      v, n, what, "a pose of this machine: x, y, z, then the unit quaternion w, x, y, z", "pose");
  const double norm = x.tail<4>().norm();
  if (!(norm > 0.0))
    throw Error(std::string(what) + ": the quaternion (w, x, y, z) is zero, not a rotation");
  space.normalise(x);
  return x;
}

TaskVector task_vector(const py::handle& v, const Machine& m, const char* what) {
  const TaskSpace& space = m.task_space();
  const int n = space.nv();
  std::string of;
  if (space.has_orientation()) {
    const int r = space.rotations_from();
    of = "a twist of this machine: " + names(space, 0, r, true) + ", then " +
         names(space, r, n, true) + " about the world axes";
  } else {
    of = "a task vector of this machine: " + names(space, 0, n, true);
  }
  return read<TaskVector>(v, n, what, of, "vector");
}

JointVector joint_vector(const py::handle& v, const Machine& m, const char* what) {
  std::string joints;
  for (const JointInfo& j : m.joints()) joints += (joints.empty() ? "" : ", ") + j.name;
  return read<JointVector>(v, m.nq(), what, "one per joint: " + joints, "vector");
}

py::array_t<double> array(const double* col_major, py::ssize_t rows, py::ssize_t cols) {
  py::array_t<double> out({rows, cols});
  auto o = out.mutable_unchecked<2>();
  for (py::ssize_t r = 0; r < rows; ++r)
    for (py::ssize_t c = 0; c < cols; ++c) o(r, c) = col_major[c * rows + r];
  return out;
}

py::array_t<double> vector_array(const double* v, py::ssize_t n) {
  py::array_t<double> out(n);
  auto o = out.mutable_unchecked<1>();
  for (py::ssize_t i = 0; i < n; ++i) o(i) = v[i];
  return out;
}

namespace {

toml::table table_of(const py::dict& d, const std::string& where);

// A Python value appended to `arr` as a TOML value of its concrete type, for the strict reader
// (which then checks types and ranges). Not a template over the inserter: a recursive template
// whose lambdas differ at each level would never stop instantiating.
void append(toml::array& arr, const py::handle& v, const std::string& where) {
  if (py::isinstance<py::bool_>(v)) {
    arr.push_back(v.cast<bool>());
  } else if (py::isinstance<py::int_>(v)) {
    arr.push_back(v.cast<std::int64_t>());
  } else if (py::isinstance<py::float_>(v)) {
    arr.push_back(v.cast<double>());
  } else if (py::isinstance<py::str>(v)) {
    arr.push_back(v.cast<std::string>());
  } else if (py::isinstance<py::dict>(v)) {
    arr.push_back(table_of(v.cast<py::dict>(), where));
  } else if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
    toml::array sub;
    for (const py::handle& e : v) append(sub, e, where);
    arr.push_back(std::move(sub));
  } else if (py::hasattr(v, "__index__")) {  // NumPy integers
    arr.push_back(v.cast<std::int64_t>());
  } else if (py::hasattr(v, "__float__")) {  // NumPy floats
    arr.push_back(v.cast<double>());
  } else {
    throw Error("configuration dict: field '" + where + "' = " + py::repr(v).cast<std::string>() +
                ": not a TOML value (a dict, list, str, bool, int or float)");
  }
}

toml::table table_of(const py::dict& d, const std::string& where) {
  toml::table t;
  for (const auto& [k, v] : d) {
    if (!py::isinstance<py::str>(k))
      throw Error("configuration dict" + (where.empty() ? "" : " '" + where + "'") + ": the key " +
                  py::repr(k).cast<std::string>() + " is not a string");
    const std::string key = k.cast<std::string>();
    toml::array one;
    append(one, v, where.empty() ? key : where + "." + key);
    one.get(0)->visit([&](auto& node) { t.insert_or_assign(key, std::move(node)); });
  }
  return t;
}

}  // namespace

ConfigSource config_source(const py::handle& config) {
  ConfigSource c;
  if (py::isinstance<py::dict>(config)) {
    std::ostringstream os;
    os << toml::toml_formatter(table_of(config.cast<py::dict>(), ""));
    c.text = os.str();
    return c;
  }
  const py::object fspath = py::module_::import("os").attr("fspath");
  try {
    c.path = fspath(config).cast<std::string>();
  } catch (const py::error_already_set&) {
    throw Error("configuration: expected a file path (str, os.PathLike) or a dict, got " +
                py::repr(config).cast<std::string>());
  }
  if (c.path.empty()) throw Error("configuration: an empty file path");
  return c;
}

TomlTable load(const ConfigSource& c) {
  return c.is_file() ? TomlTable::load(c.path) : TomlTable::parse(c.text, c.name());
}

py::object to_python(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null:
      return py::none();
    case nlohmann::json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
      return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned:
      return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float:
      return py::float_(j.get<double>());
    case nlohmann::json::value_t::string:
      return py::str(j.get<std::string>());
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& e : j) l.append(to_python(e));
      return l;
    }
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (const auto& [k, v] : j.items()) d[py::str(k)] = to_python(v);
      return d;
    }
    default:
      throw Error("result JSON: a value of an unexpected type");
  }
}

TaskVector file_coordinates(const py::handle& v, const Machine& m, const char* what) {
  const TaskSpace& space = m.task_space();
  std::string of;
  for (const TaskCoordinate& c : space.coordinates())
    of += (of.empty() ? "" : ", ") + c.name + " (" + c.unit + ")";
  return read<TaskVector>(v, space.nv(), what,
                          "the pose's coordinates of this machine as files give them: " + of,
                          "vector");
}

}  // namespace pkmlab::python
