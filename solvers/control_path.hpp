// The sampled or continuous control path of a closed loop: sensing, then control, at the true
// state, on one set of per-loop data (the sensor's warm start and history, the controller's
// scratch). Internal to solvers/: the simulator (closed_loop.cpp) and the sampled-data margin
// (sampled_margin.cpp) share it.
#pragma once

#include <memory>

#include "core/control.hpp"
#include "core/plant.hpp"
#include "core/sensor.hpp"
#include "core/trajectory.hpp"

namespace pkmlab {

// Sensing then control at the true state, on one set of per-loop data. The loop has one; the
// recording observer has its own, so that recording never moves the loop's sensor warm start or
// controller data.
struct ControlPath {
  const Plant* plant = nullptr;
  const Controller* controller = nullptr;
  const Trajectory* trajectory = nullptr;
  const JointSensor* sensor = nullptr;
  std::unique_ptr<KinematicState> s_true;
  std::unique_ptr<SensorData> sensor_data;
  std::unique_ptr<ControllerData> controller_data;
  bool joint_limits = true;
  // The readings are the true joints and FK would return the true position to its tolerance
  // (exact joint readings, no noise, FK started at the true position): the controller is given
  // the true state at once. Set for the recording observer only (closed_loop.cpp), whose forces
  // then differ from the FK path's by the round-off of one Newton step.
  bool true_state_readings = false;
  int npose = 3, nv = 3;  // the pose's coordinates and the velocity's (x, x_dot lead y)
  int np = 0;             // the plant's internal states (they follow x, x_dot in y)

  ControlPath(const Plant& p, const Controller& c, const Trajectory& traj, const JointSensor& sens)
      : plant(&p),
        controller(&c),
        trajectory(&traj),
        sensor(&sens),
        s_true(p.machine().create_state()),
        sensor_data(sens.create_data()),
        controller_data(c.create_data()),
        npose(p.machine().npose()),
        nv(p.machine().nv()),
        np(p.state_size()) {}

  int mechanical_size() const { return npose + nv; }
  // The pose and the velocity of a loop state y (the pose made a pose: a rotation's quaternion
  // normalised after the integrator's step), into x and v.
  void pose_of(const double* y, TaskPose& x) const { space->pose_from(y, x); }
  TaskPose pose_of(const double* y) const {
    TaskPose x;
    pose_of(y, x);
    return x;
  }
  TaskVector velocity_of(const double* y) const {
    TaskVector v;
    assign_from(v, y + npose, nv);
    return v;
  }

  void true_kinematics(const TaskPose& x) {
    plant->kinematics(x, *s_true);
    if (joint_limits) plant->machine().check_joint_limits(*s_true);
  }

  // The controller's forces at the state y (size npose + nv + np + nc); its states' rates into zdot
  // (nullptr: not wanted).
  JointVector forces(double t, const double* y, double* zdot,
                     const TrajectoryPoint* desired = nullptr) {
    ControlInput& in = input;
    pose_of(y, x_true);
    true_kinematics(x_true);
    in.t = t;
    if (true_state_readings) {
      in.kin = s_true.get();
      assign(in.x, x_true);
      assign_from(in.xdot, y + npose, nv);
    } else if (sensor->options().exact_state) {
      in.kin = &sensor->measure(t, *s_true, velocity_of(y), *sensor_data, in.x, in.xdot);
    } else {
      plant->joint_readings(*s_true, velocity_of(y), y + mechanical_size(), q, qdot);
      if (sensor->options().fk_start == FkStart::TruePosition) assign(sensor_data->guess, x_true);
      in.kin = sensor->options().sampled.on
                   ? &sensor->measure_sampled(t, q, qdot, *sensor_data, in.x, in.xdot)
                   : &sensor->measure_joints(t, q, qdot, *sensor_data, in.x, in.xdot);
    }
    if (desired != nullptr)
      assign(in.desired, *desired);
    else
      assign(in.desired, trajectory->sample(t));
    in.z = y + mechanical_size() + np;
    in.zdot = zdot;
    return controller->joint_forces(in, *controller_data);
  }

  const TaskSpace* space = &plant->machine().task_space();
  // Scratch of forces(), kept between calls (sized once): the true pose, the joint readings and
  // the controller's input.
  TaskPose x_true;
  JointVector q, qdot;
  ControlInput input;
};

}  // namespace pkmlab
