// The contract of every registered controller on every registered machine, built from the
// registry (experiments/config/controller_registry.hpp) with its declared defaults, so that a new
// controller or machine is tested by being registered: it builds from a section holding only its
// type and is named after it; its forces (and its states' rates) are finite along the machine's
// trajectory; its data is per loop (interleaved loops and two threads give the serial bytes);
// every declared numeric parameter round-trips through the key access and is refused out of its
// bounds at "<section>.<key>"; and, where it declares a bandwidth rule, the rule equals the fastest
// pole of the closed loop linearised here by central differences of the right-hand side (perfect
// model at rest at the trajectory's start, the controller's states held), and its slowest decay
// rate the slowest pole's. The test-only controller (test_only_controller.hpp) is registered
// through the public call only, and runs through the same contract. Everything is in the
// interface's types and the machine's dimensions (joint forces of nq, a loop state of the pose
// and the twist, linearised in the twist's coordinates: 2 nv of them).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <ostream>
#include <string>
#include <thread>
#include <vector>

#include "core/plant.hpp"
#include "core/trajectories/hold.hpp"
#include "experiments/config/controllers.hpp"
#include "tests/controllers/test_only_controller.hpp"
#include "tests/support/controls.hpp"
#include "tests/support/machines.hpp"

namespace pkmlab {
namespace {

using testing::machine_names;
using testing::MachineStates;

// Registered before the test list is built (gtest evaluates ValuesIn at InitGoogleTest).
const bool kRegistered = [] {
  register_controller(controller_type<testing::TestPdController>("test_pd"));
  return true;
}();

struct Case {
  std::string controller, machine;
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.controller << " on " << c.machine; }

std::vector<Case> cases() {
  (void)kRegistered;
  std::vector<Case> out;
  for (const std::string& c : controller_types())
    for (const std::string& m : machine_names()) out.push_back({c, m});
  return out;
}

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  return info.param.controller + "_" + info.param.machine;
}

class ControllerContract : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    truth_ = default_machine(GetParam().machine);
    traj_ = truth_->default_trajectory();
    section_ = TomlTable::parse("[controllers.c]\ntype = \"" + GetParam().controller + "\"\n",
                                "contract.toml")
                   .sub("controllers")
                   .sub("c");
    spec_ = std::make_unique<ControllerSpec>(read_controller(section_));
  }
  ControllerContext context(const MachinePtr& model) const {
    return ControllerContext{model, truth_, traj_.get(), traj_->duration()};
  }
  std::unique_ptr<Controller> build(const ControllerSpec& spec, const MachinePtr& model) const {
    return build_controller(section_, spec, context(model));
  }
  // The controller's forces at random states along the trajectory (seeded), each on `data`,
  // its states at their initial values.
  std::vector<JointVector> forces(const Controller& c, ControllerData& data, unsigned seed,
                                  int n) const {
    MachineStates states(*truth_, seed);
    std::vector<double> z(static_cast<std::size_t>(c.state_size())), zdot(z.size());
    c.initial_state(z.data());
    std::vector<JointVector> out;
    for (int k = 0; k < n; ++k) {
      const auto st = states.next();
      ControlInput in =
          testing::input_at(st, traj_->sample(std::fmod(0.37 * k, traj_->duration())), 0.1 * k);
      in.z = z.data();
      in.zdot = zdot.data();
      out.push_back(c.joint_forces(in, data));
      for (double r : zdot) EXPECT_TRUE(std::isfinite(r)) << "a state's rate at sample " << k;
    }
    return out;
  }

  MachinePtr truth_;
  std::unique_ptr<Trajectory> traj_;
  TomlTable section_ = TomlTable::parse("", "contract.toml");
  std::unique_ptr<ControllerSpec> spec_;
};

TEST_P(ControllerContract, BuildsFromItsDeclaredDefaultsAndIsNamedAfterItsType) {
  const auto c = build(*spec_, truth_->with_masses_scaled(0.8));
  EXPECT_EQ(c->name(), GetParam().controller);
  EXPECT_EQ(spec_->type(), GetParam().controller);
  std::vector<std::string> names;
  for (const auto& [name, value] : c->parameters()) {
    EXPECT_TRUE(std::isfinite(value)) << name;
    EXPECT_EQ(std::count(names.begin(), names.end(), name), 0) << name << " reported twice";
    names.push_back(name);
  }
}

TEST_P(ControllerContract, ForcesAreFiniteAlongTheTrajectory) {
  const auto c = build(*spec_, truth_->with_masses_scaled(1.2));
  const auto data = c->create_data();
  for (const JointVector& f : forces(*c, *data, 7, 60)) {
    EXPECT_EQ(f.size(), truth_->nq());
    EXPECT_TRUE(f.allFinite()) << f.transpose();
  }
}

TEST_P(ControllerContract, DataIsPerLoopAndThreadsShareOnlyTheController) {
  const auto c = build(*spec_, truth_->with_masses_scaled(0.8));
  const auto serial_a = forces(*c, *c->create_data(), 11, 20);
  const auto serial_b = forces(*c, *c->create_data(), 12, 20);
  // Interleaved on two data objects: each loop its own bytes.
  const auto da = c->create_data(), db = c->create_data();
  for (int round = 0; round < 2; ++round) {
    EXPECT_EQ(forces(*c, *da, 11, 20), serial_a);
    EXPECT_EQ(forces(*c, *db, 12, 20), serial_b);
  }
  // Two threads on the one controller, each with its data.
  std::vector<JointVector> ta, tb;
  std::thread t1([&] { ta = forces(*c, *c->create_data(), 11, 20); });
  std::thread t2([&] { tb = forces(*c, *c->create_data(), 12, 20); });
  t1.join();
  t2.join();
  EXPECT_EQ(ta, serial_a);
  EXPECT_EQ(tb, serial_b);
}

TEST_P(ControllerContract, DeclaredParametersRoundTripAndAreRefusedOutOfBounds) {
  const std::vector<std::string> keys = spec_->numeric_keys();
  for (const std::string& key : keys) {
    SCOPED_TRACE(key);
    EXPECT_TRUE(spec_->has_key(key));
    ControllerSpec spec = *spec_;
    const std::optional<double> v = spec.get(key);
    if (v) {
      spec.set(key, *v);
      EXPECT_EQ(spec.get(key), v);
      // A nearby value inside the bounds (one side or the other) is kept as given, and the
      // original spec is not touched (copy on write).
      // (An integer key takes only the rounded values.)
      const double base = *v == 0.0 ? 1.0 : *v;
      std::optional<double> moved;
      for (const double m :
           {base * 0.95, base * 1.05, std::floor(base * 0.95), std::ceil(base * 1.05)}) {
        try {
          spec.set(key, m);
          moved = m;
          break;
        } catch (const ParameterError&) {
        }
      }
      ASSERT_TRUE(moved.has_value()) << "no value near " << *v << " accepted";
      EXPECT_EQ(spec.get(key), moved);
      EXPECT_EQ(spec_->get(key), v);
    }
    for (const double bad : {-1e12, 1e12, static_cast<double>(NAN)}) {
      try {
        spec.set(key, bad);
        ADD_FAILURE() << "accepted " << bad;
      } catch (const ParameterError& e) {
        EXPECT_EQ(e.field(), "controllers.c." + key);
      }
    }
  }
  EXPECT_THROW((void)spec_->get("no_such_key"), Error);
  EXPECT_THROW(ControllerSpec(*spec_).set("no_such_key", 1.0), Error);
}

// The result files name a controller's parameters by its declared keys: every parameter the
// built controller reports that is a declared key carries the value it uses (its effective
// value) and its declared unit, the declared keys come in declaration order, and every declared
// number the controller holds (set, or derived by it) is reported.
TEST_P(ControllerContract, ResultParametersAreTheDeclaredKeysWithTheValuesInUse) {
  const auto c = build(*spec_, truth_->with_masses_scaled(0.8));
  const std::vector<std::pair<std::string, double>> reported = c->parameters();
  const std::vector<std::pair<std::string, std::string>> units = c->parameter_units();
  const std::vector<std::string> keys = spec_->numeric_keys();
  // An integer key refuses a value half-way between two integers.
  const auto is_integer_key = [&](const std::string& key) {
    ControllerSpec spec = *spec_;
    const std::optional<double> v = spec.get(key);
    if (!v) return false;
    try {
      spec.set(key, std::floor(*v) + 0.5);
      return false;
    } catch (const ParameterError& e) {
      return std::string(e.what()).find("integer") != std::string::npos;
    }
  };
  std::size_t next = 0;  // the declared keys' order in `reported`
  for (const std::string& key : keys) {
    SCOPED_TRACE(key);
    const auto it = std::find_if(reported.begin(), reported.end(),
                                 [&](const auto& p) { return p.first == key; });
    // What the controller uses: its effective value where it derives its own, else the spec's.
    std::optional<double> used = spec_->effective(*c, key);
    if (!used) used = spec_->get(key);
    if (it == reported.end()) {
      // Only an integer setting (how the controller is built, not one of its parameters) or an
      // optional number that the controller neither was given nor derives.
      EXPECT_TRUE(!used || is_integer_key(key)) << "declared but not reported";
      continue;
    }
    const auto at = static_cast<std::size_t>(it - reported.begin());
    EXPECT_GE(at, next) << "out of declaration order";
    next = at + 1;
    ASSERT_TRUE(used.has_value());
    EXPECT_EQ(it->second, *used);
    // Its unit, as declared, for the result files.
    EXPECT_EQ(
        std::count_if(units.begin(), units.end(), [&](const auto& u) { return u.first == key; }), 1)
        << "no unit (or two) for a reported parameter";
  }
}

// The closed loop's right-hand side d(x, x_dot)/dt on the perfect-model plant, holding p, at the
// state (x0 (+) dx, x_dot) with y = (dx, x_dot) (2 nv values): (x_dot, x_ddot), in the twist's
// coordinates (for a vector space x0 + dx, the loop's own state).
Eigen::VectorXd loop_rhs(const Plant& plant, const Controller& c, ControllerData& data,
                         const Trajectory& hold, const TaskPose& x0, const Eigen::VectorXd& y) {
  const Machine& m = plant.machine();
  const int nv = m.nv();
  const auto s = m.create_state();
  const TaskPose x = m.task_space().step(x0, y.head(nv));
  const TaskVector xdot = y.tail(nv);
  plant.kinematics(x, *s);
  std::vector<double> z(static_cast<std::size_t>(c.state_size())), zdot(z.size());
  c.initial_state(z.data());
  ControlInput in;
  in.x = x;
  in.xdot = xdot;
  in.kin = s.get();
  in.desired = hold.sample(0.0);
  in.z = z.data();
  in.zdot = zdot.data();
  const JointVector f = c.joint_forces(in, data);
  Eigen::VectorXd out(2 * nv);
  out << xdot, plant.acceleration(*s, xdot, f);
  return out;
}

TEST_P(ControllerContract, BandwidthRuleIsTheLinearisedLoopsFastestPole) {
  const MachinePtr model = truth_->with_masses_scaled(0.8);
  const TaskPose p = traj_->sample(0.0).p;
  const HoldTrajectory hold(p, truth_->task_space(), traj_->duration());
  const ControllerContext ctx{model, truth_, &hold, hold.duration()};
  const auto c = build_controller(section_, *spec_, ctx);
  const BandwidthContext bctx{&hold, hold.duration(), 3};
  const std::optional<double> rule = c->bandwidth_hz(bctx);
  if (!rule) {  // no rule (optional): then none in words and no decay rate either
    EXPECT_EQ(c->bandwidth_rule(), "none");
    EXPECT_FALSE(c->slowest_decay_rate(bctx).has_value());
    RecordProperty("bandwidth_rule", "none");
    return;
  }
  EXPECT_NE(c->bandwidth_rule(), "none");
  const SimplifiedPlant plant(model);
  const auto data = c->create_data();
  const int n = 2 * model->nv();
  const Eigen::VectorXd y0 = Eigen::VectorXd::Zero(n);  // at rest at p
  EXPECT_LT(loop_rhs(plant, *c, *data, hold, p, y0).norm(), 1e-9) << "not at rest at the point";
  Eigen::MatrixXd A(n, n);
  const double h = 1e-6;
  for (int k = 0; k < n; ++k) {
    Eigen::VectorXd dy = Eigen::VectorXd::Zero(n);
    dy(k) = h;
    A.col(k) = (loop_rhs(plant, *c, *data, hold, p, y0 + dy) -
                loop_rhs(plant, *c, *data, hold, p, y0 - dy)) /
               (2 * h);
  }
  const Eigen::VectorXcd poles = A.eigenvalues();
  double fastest = 0, slowest = INFINITY;
  for (const auto& s : poles) {
    EXPECT_LT(s.real(), 0.0) << "unstable linearised loop: pole " << s;
    fastest = std::max(fastest, std::abs(s));
    slowest = std::min(slowest, -s.real());
  }
  fastest /= 2 * kPi;
  EXPECT_NEAR(*rule / fastest, 1.0, 1e-3) << "rule " << *rule << " Hz, poles' " << fastest;
  if (const std::optional<double> decay = c->slowest_decay_rate(bctx)) {
    EXPECT_NEAR(*decay / slowest, 1.0, 1e-3) << "rule " << *decay << " 1/s, poles' " << slowest;
  }
}

INSTANTIATE_TEST_SUITE_P(Registered, ControllerContract, ::testing::ValuesIn(cases()), case_name);

TEST(ControllerRegistry, RefusesARepeatedOrMalformedName) {
  EXPECT_THROW(register_controller(controller_type<testing::TestPdController>("idc")), Error);
  EXPECT_THROW(register_controller(controller_type<testing::TestPdController>("test_pd")), Error);
  EXPECT_THROW(register_controller(controller_type<testing::TestPdController>("Bad Name")), Error);
  EXPECT_THROW(register_controller(ControllerType{"half_made"}), Error);
  const auto types = controller_types();
  EXPECT_EQ(std::count(types.begin(), types.end(), "test_pd"), 1);
}

}  // namespace
}  // namespace pkmlab
