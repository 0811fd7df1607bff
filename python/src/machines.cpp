// pkmlab.Machine: a machine of the registry (core/machine.hpp) with its kinematics, the
// simplified model and the rigid-body prototype, each at a platform pose p (the state is
// computed by the machine's closed-form inverse kinematics at every call). Every quantity is
// sized by the machine (convert.hpp): a pose has npose numbers (R^3: x, y, z; R^3 x SO(3): x, y,
// z, then the unit quaternion w, x, y, z), velocities, accelerations and task-space forces nv
// (the world twist (p_dot, omega)), joint vectors nq; step / difference / pose_from_file /
// pose_to_file are the task space's own operations (core/task_space.hpp).
#include <pybind11/stl.h>

#include "core/machines/registry.hpp"
#include "core/trajectory.hpp"
#include "experiments/config/machine.hpp"
#include "python/src/bindings.hpp"
#include "python/src/convert.hpp"

namespace pkmlab::python {

namespace {

struct PyMachine {
  MachinePtr m;

  // The kinematic state at p (KinematicsError where p is unreachable or singular).
  std::unique_ptr<KinematicState> at(const py::handle& p) const {
    auto s = m->create_state();
    m->kinematics(pose(p, *m, "p"), *s);
    return s;
  }
  TaskVector tv(const py::handle& v, const char* what) const { return task_vector(v, *m, what); }
  JointVector jv(const py::handle& v, const char* what) const { return joint_vector(v, *m, what); }
};

py::dict parameters_dict(const Machine& m) {
  py::dict d;
  const ParameterSet& p = m.parameters();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const ParameterSpec& s = p.specs()[i];
    if (s.kind == ParameterKind::Choice)
      d[py::str(s.name)] = p.choice(s.name);
    else
      d[py::str(s.name)] = p.at(i);
  }
  return d;
}

// `base` with the values of `values` (name -> number, or a word for a choice).
MachinePtr with_values(const Machine& base, const py::dict& values) {
  ParameterSet p = base.parameters();
  for (const auto& [k, v] : values) {
    const std::string name = py::str(k);
    const ParameterSpec& s = p.specs()[p.index(name)];
    if (s.kind == ParameterKind::Choice) {
      const std::string word = py::str(v);
      std::size_t i = 0;
      while (i < s.choices.size() && s.choices[i] != word) ++i;
      if (i == s.choices.size()) {
        std::string known;
        for (const std::string& c : s.choices) known += (known.empty() ? "" : ", ") + c;
        throw Error("parameter '" + name + "' = '" + word + "': one of " + known);
      }
      p.set(name, static_cast<double>(i));
    } else {
      p.set(name, v.cast<double>());
    }
  }
  return base.with_parameters(p);
}

// The vectors as the rows of an (N, width) array (each of `width` values).
template <class V>
py::array_t<double> rows(const std::vector<V>& v, py::ssize_t width) {
  py::array_t<double> out({static_cast<py::ssize_t>(v.size()), width});
  auto o = out.mutable_unchecked<2>();
  for (std::size_t r = 0; r < v.size(); ++r)
    for (py::ssize_t c = 0; c < width; ++c) o(static_cast<py::ssize_t>(r), c) = v[r](c);
  return out;
}
py::array_t<double> rows3(const std::vector<Vec3>& v) { return rows(v, 3); }

}  // namespace

void bind_machines(py::module_& mod) {
  mod.def(
      "machine_types",
      [] {
        py::list l;
        for (const MachineType& t : machine_types())
          l.append(py::dict(py::arg("name") = t.name, py::arg("description") = t.description));
        return l;
      },
      "The machines of the registry: [{'name': 'prc3', 'description': ...}, ...].");

  py::class_<PyMachine>(mod, "Machine", R"doc(
A machine of the registry with one set of parameters (immutable).

  m = pkmlab.Machine("prc3")                       # every parameter at its default
  m = pkmlab.Machine("delta", {"masses.m_platform": 3.5})
  m = pkmlab.Machine.from_config("experiments/configs/paper.toml")

Quantities are sized by the machine (SI units, rad): a pose p has m.npose numbers (prc3, delta:
the point x, y, z; the hexapod: x, y, z, then the unit quaternion w, x, y, z of R, normalised on
the way in), velocities xdot, accelerations and task-space forces m.nv (the hexapod: the twist
(p_dot, omega), omega about the world axes; the wrench (f, n)), joint values and forces m.nq.
Every method computes the kinematic state at p by the closed-form inverse kinematics first
(raising pkmlab.KinematicsError where p is unreachable or singular). Derivatives by the pose are
along the task space's group: m.step(p, dx) moves p by an nv-vector dx (p + dx; the hexapod:
(p + dp, exp(dphi) R)) and m.difference(to, from) is its inverse, so that column k of J is
(ik(step(p, h e_k)) - ik(step(p, -h e_k))) / 2h. m.pose_from_file / m.pose_to_file convert a pose
to and from the coordinates files give (the hexapod: x, y, z in m, roll, pitch, yaw in deg).)doc")
      .def(py::init([](const std::string& type, const py::object& parameters) {
             MachinePtr m = default_machine(type);
             if (!parameters.is_none()) m = with_values(*m, parameters.cast<py::dict>());
             return PyMachine{m};
           }),
           py::arg("type") = "prc3", py::arg("parameters") = py::none())
      .def_static(
          "from_config",
          [](const py::object& config) {
            const ConfigSource src = config_source(config);
            const TomlTable root = load(src);
            return PyMachine{read_machine_config(root).machine};
          },
          py::arg("config"),
          "The machine of a configuration file or dict ([machine] type and its sections; other "
          "sections are ignored).")
      .def_property_readonly("type", [](const PyMachine& s) { return s.m->type(); })
      .def_property_readonly(
          "description", [](const PyMachine& s) { return machine_type(s.m->type()).description; })
      .def_property_readonly(
          "parameters", [](const PyMachine& s) { return parameters_dict(*s.m); },
          "name -> value (a word for a choice), as in a configuration file")
      .def(
          "with_parameters",
          [](const PyMachine& s, const py::dict& values) {
            return PyMachine{with_values(*s.m, values)};
          },
          py::arg("values"))
      .def(
          "with_masses_scaled",
          [](const PyMachine& s, double f) { return PyMachine{s.m->with_masses_scaled(f)}; },
          py::arg("factor"))
      .def(
          "with_payload",
          [](const PyMachine& s, double kg, double radius_of_gyration_m) {
            return PyMachine{s.m->with_payload(kg, radius_of_gyration_m)};
          },
          py::arg("kg"), py::arg("radius_of_gyration_m") = 0.0,
          "The machine with a payload (kg) centred on the platform's centre of mass; where the "
          "platform turns (the hexapod), with the inertia kg radius_of_gyration_m^2 about each "
          "axis")
      .def_property_readonly("home", [](const PyMachine& s) { return array(s.m->home()); })
      // ---- the task space
      .def_property_readonly(
          "nv", [](const PyMachine& s) { return s.m->nv(); },
          "The task space's dimension: the numbers of a velocity, acceleration, force (3; 6)")
      .def_property_readonly(
          "npose", [](const PyMachine& s) { return s.m->npose(); },
          "The numbers of a pose (3; 7 with orientation: x, y, z, w, x, y, z)")
      .def_property_readonly(
          "nq", [](const PyMachine& s) { return s.m->nq(); }, "The actuated joints' number")
      .def_property_readonly(
          "has_orientation", [](const PyMachine& s) { return s.m->task_space().has_orientation(); },
          "Whether the pose has an orientation (R^3 x SO(3)) besides the point")
      .def_property_readonly(
          "task_coordinates",
          [](const PyMachine& s) {
            py::list l;
            for (const TaskCoordinate& c : s.m->task_space().coordinates())
              l.append(py::dict(py::arg("name") = c.name, py::arg("unit") = c.unit,
                                py::arg("rate_name") = c.rate_name,
                                py::arg("rotation") = c.rotation,
                                py::arg("error_unit") = c.error_unit));
            return l;
          },
          "The nv task coordinates: name and unit of the pose's coordinate as files give it "
          "('roll', 'deg'), the name of the velocity's coordinate ('rx'), rotation, error_unit")
      .def(
          "step",
          [](const PyMachine& s, const py::object& p, const py::object& dx) {
            return array(s.m->task_space().step(pose(p, *s.m, "p"), s.tv(dx, "dx")));
          },
          py::arg("p"), py::arg("dx"),
          "p (+) dx: the pose p moved by dx (nv numbers): p + dx; with orientation "
          "(p + dp, exp(dphi) R), dphi about the world axes.")
      .def(
          "difference",
          [](const PyMachine& s, const py::object& to, const py::object& from) {
            return array(
                s.m->task_space().difference(pose(to, *s.m, "to"), pose(from, *s.m, "from")));
          },
          py::arg("to"), py::arg("from_"),
          "to (-) from (nv numbers), the inverse of step: to - from; with orientation "
          "(p_to - p_from, log(R_to R_from^T)), the rotation vector in the world frame.")
      .def(
          "pose_from_file",
          [](const PyMachine& s, const py::object& c) {
            return array(s.m->task_space().from_file(file_coordinates(c, *s.m, "coords")));
          },
          py::arg("coords"),
          "The pose (npose numbers) of the coordinates files give (nv numbers): the point itself; "
          "with orientation x, y, z (m), roll, pitch, yaw (deg), R = Rz(yaw) Ry(pitch) Rx(roll).")
      .def(
          "pose_to_file",
          [](const PyMachine& s, const py::object& p) {
            return array(s.m->task_space().to_file(pose(p, *s.m, "p")));
          },
          py::arg("p"),
          "The inverse of pose_from_file (roll, pitch, yaw in deg, pitch in [-90, 90]).")
      .def_property_readonly("gravity", [](const PyMachine& s) { return array(s.m->gravity()); })
      .def_property_readonly(
          "joints",
          [](const PyMachine& s) {
            py::list l;
            for (const JointInfo& j : s.m->joints())
              l.append(py::dict(py::arg("name") = j.name, py::arg("unit") = j.unit,
                                py::arg("force_unit") = j.force_unit, py::arg("lower") = j.lower,
                                py::arg("upper") = j.upper));
            return l;
          })
      // ---- kinematics
      .def(
          "ik",
          [](const PyMachine& s, const py::object& p) {
            return array(s.m->inverse_kinematics(pose(p, *s.m, "p")));
          },
          py::arg("p"), "Joint values q = IK(p) (closed form).")
      .def(
          "jacobian", [](const PyMachine& s, const py::object& p) { return array(s.at(p)->J); },
          py::arg("p"), "J with q_dot = J x_dot.")
      .def(
          "kinematics",
          [](const PyMachine& s, const py::object& p) {
            const auto st = s.at(p);
            const SingularityMeasures sm = s.m->singularity_measures(*st);
            return py::dict(py::arg("p") = array(st->p), py::arg("q") = array(st->q),
                            py::arg("J") = array(st->J), py::arg("J_inv") = array(st->J_inv),
                            py::arg("min_abs_lambda") = sm.min_abs_lambda,
                            py::arg("det_jx") = sm.det_jx, py::arg("cond_j") = sm.cond_j);
          },
          py::arg("p"))
      .def(
          "fk",
          [](const PyMachine& s, const py::object& q, const py::object& guess) {
            const TaskPose g = guess.is_none() ? s.m->home() : pose(guess, *s.m, "guess");
            return array(s.m->forward_kinematics(s.jv(q, "q"), g).p);
          },
          py::arg("q"), py::arg("guess") = py::none(),
          "The platform's pose from joint values (Newton-Raphson from guess, default home).")
      .def(
          "check_joint_limits",
          [](const PyMachine& s, const py::object& p) { s.m->check_joint_limits(*s.at(p)); },
          py::arg("p"), "Raises KinematicsError naming the first joint outside its range.")
      .def(
          "jdot",
          [](const PyMachine& s, const py::object& p, const py::object& xdot) {
            return array(s.m->jdot(*s.at(p), s.tv(xdot, "xdot")));
          },
          py::arg("p"), py::arg("xdot"))
      .def(
          "jdot_times_xdot",
          [](const PyMachine& s, const py::object& p, const py::object& xdot) {
            return array(s.m->jdot_times_xdot(*s.at(p), s.tv(xdot, "xdot")));
          },
          py::arg("p"), py::arg("xdot"))
      // ---- the simplified model
      .def(
          "task_space_dynamics",
          [](const PyMachine& s, const py::object& p, const py::object& xdot) {
            TaskSpaceDynamics d;
            s.m->task_space_dynamics(*s.at(p), s.tv(xdot, "xdot"), d);
            return py::make_tuple(array(d.M), array(d.C), array(d.G));
          },
          py::arg("p"), py::arg("xdot"),
          "(M_x, C_x, G_x) of the simplified model: f_x = M_x x_ddot + C_x x_dot + G_x.")
      .def(
          "regressor",
          [](const PyMachine& s, const py::object& p, const py::object& xdot, const py::object& a,
             const py::object& v) {
            Regressor Y;
            s.m->regressor(*s.at(p), s.tv(xdot, "xdot"), s.tv(a, "a"), s.tv(v, "v"), Y);
            return array(Y);
          },
          py::arg("p"), py::arg("xdot"), py::arg("a"), py::arg("v"),
          "Y (nv x n) with Y theta = M_x a + C_x v + G_x.")
      .def_property_readonly("theta",
                             [](const PyMachine& s) {
                               const ParamVector t = s.m->theta();
                               return array(t.data(), t.size(), 1).attr("reshape")(-1);
                             })
      .def_property_readonly("theta_names", [](const PyMachine& s) { return s.m->theta_names(); })
      .def(
          "simplified_inverse_dynamics",
          [](const PyMachine& s, const py::object& p, const py::object& xdot,
             const py::object& xddot) {
            return array(s.m->simplified_inverse_dynamics(*s.at(p), s.tv(xdot, "xdot"),
                                                          s.tv(xddot, "xddot")));
          },
          py::arg("p"), py::arg("xdot"), py::arg("xddot"),
          "Joint forces f of the simplified model.")
      .def(
          "simplified_forward_dynamics",
          [](const PyMachine& s, const py::object& p, const py::object& xdot, const py::object& f) {
            return array(
                s.m->simplified_forward_dynamics(*s.at(p), s.tv(xdot, "xdot"), s.jv(f, "f")));
          },
          py::arg("p"), py::arg("xdot"), py::arg("f"))
      .def(
          "per_leg_inverse_dynamics",
          [](const PyMachine& s, const py::object& p, const py::object& xdot,
             const py::object& xddot, const py::object& w) {
            return array(s.m->per_leg_inverse_dynamics(*s.at(p), s.tv(xdot, "xdot"),
                                                       s.tv(xddot, "xddot"), s.jv(w, "w")));
          },
          py::arg("p"), py::arg("xdot"), py::arg("xddot"), py::arg("w"))
      // ---- the rigid-body prototype
      .def(
          "prototype_dynamics",
          [](const PyMachine& s, const py::object& p, const py::object& xdot) {
            RigidBodyDynamics d;
            s.m->prototype_dynamics(*s.at(p), s.tv(xdot, "xdot"), d);
            return py::make_tuple(array(d.M), array(d.h));
          },
          py::arg("p"), py::arg("xdot"), "(M, h) with M x_ddot + h = J^T f.")
      .def(
          "prototype_inverse_dynamics",
          [](const PyMachine& s, const py::object& p, const py::object& xdot,
             const py::object& xddot) {
            return array(s.m->prototype_inverse_dynamics(*s.at(p), s.tv(xdot, "xdot"),
                                                         s.tv(xddot, "xddot")));
          },
          py::arg("p"), py::arg("xdot"), py::arg("xddot"))
      .def(
          "prototype_forward_dynamics",
          [](const PyMachine& s, const py::object& p, const py::object& xdot, const py::object& f) {
            return array(
                s.m->prototype_forward_dynamics(*s.at(p), s.tv(xdot, "xdot"), s.jv(f, "f")));
          },
          py::arg("p"), py::arg("xdot"), py::arg("f"))
      .def(
          "kinetic_energy",
          [](const PyMachine& s, const py::object& p, const py::object& xdot) {
            return s.m->kinetic_energy(*s.at(p), s.tv(xdot, "xdot"));
          },
          py::arg("p"), py::arg("xdot"), "Of the prototype, body by body (J).")
      .def(
          "potential_energy",
          [](const PyMachine& s, const py::object& p) { return s.m->potential_energy(*s.at(p)); },
          py::arg("p"))
      // ---- the trajectory and the picture
      .def(
          "trajectory",
          [](const PyMachine& s, const py::object& times) {
            const auto traj = s.m->default_trajectory();
            const auto t =
                py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(times);
            if (!t || t.ndim() > 1)
              throw Error("trajectory: times must be a number or a 1-D array");
            std::vector<TaskPose> p;
            std::vector<TaskVector> v, a;
            for (py::ssize_t k = 0; k < t.size(); ++k) {
              const TrajectoryPoint pt = traj->sample(t.data()[k]);
              p.push_back(pt.p);
              v.push_back(pt.v);
              a.push_back(pt.a);
            }
            return py::dict(py::arg("name") = traj->name(), py::arg("label") = traj->label(),
                            py::arg("duration") = traj->duration(),
                            py::arg("p") = rows(p, s.m->npose()), py::arg("v") = rows(v, s.m->nv()),
                            py::arg("a") = rows(a, s.m->nv()));
          },
          py::arg("t"),
          "The machine's trajectory at the times t: p as an (N, npose) array, v and a (the twist "
          "and its rate) as (N, nv).")
      .def(
          "drawing",
          [](const PyMachine& s, const py::object& p) {
            const MechanismDrawing d = s.m->drawing(*s.at(p));
            py::dict out;
            for (int part = 0; part < kDrawingParts; ++part) {
              std::vector<Vec3> ends;
              for (const DrawingSegment& seg : d.segments) {
                if (static_cast<int>(seg.part) != part) continue;
                ends.push_back(seg.a);
                ends.push_back(seg.b);
              }
              out[py::str(d.part_names[static_cast<std::size_t>(part)])] =
                  rows3(ends).attr("reshape")(-1, 2, 3);
            }
            out["joints"] = rows3(d.joints);
            return out;
          },
          py::arg("p"),
          "The mechanism at p for a picture: part name -> (k, 2, 3) segment ends; 'joints' -> (m, "
          "3).")
      .def("__repr__", [](const PyMachine& s) {
        return "<pkmlab.Machine '" + s.m->type() + "': " + machine_type(s.m->type()).description +
               ">";
      });
}

}  // namespace pkmlab::python
