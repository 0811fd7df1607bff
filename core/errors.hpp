// Errors a caller can act on: what failed, where, and why.
#pragma once

#include <stdexcept>
#include <string>

namespace pkmlab {

// Base of every error pkmlab reports.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A parameter that does not describe a machine: names the field, the value and the reason.
class ParameterError : public Error {
 public:
  ParameterError(std::string field, double value, const std::string& reason)
      : Error("invalid parameter '" + field + "' = " + format_value(value) + ": " + reason),
        field_(std::move(field)),
        value_(value) {}
  // A rule between two parameters (a ratio of masses): `related` is the other one, which a
  // configuration names instead when the user wrote it and not `field`.
  ParameterError(std::string field, double value, const std::string& reason, std::string related,
                 double related_value)
      : ParameterError(std::move(field), value, reason) {
    related_ = std::move(related);
    related_value_ = related_value;
  }
  const std::string& field() const { return field_; }
  double value() const { return value_; }
  const std::string& related_field() const { return related_; }
  double related_value() const { return related_value_; }

  static std::string format_value(double v);

 private:
  std::string field_;
  double value_;
  std::string related_;
  double related_value_ = 0.0;
};

// Kinematic failures: an unreachable point, a non-converged forward kinematics, a singularity, a
// joint outside its range.
class KinematicsError : public Error {
 public:
  enum class Kind { Unreachable, NotConverged, Singular, JointLimit };
  KinematicsError(Kind kind, const std::string& what) : Error(what), kind_(kind) {}
  Kind kind() const { return kind_; }
  static const char* kind_name(Kind k) {
    switch (k) {
      case Kind::Unreachable:
        return "unreachable";
      case Kind::NotConverged:
        return "fk_not_converged";
      case Kind::Singular:
        return "singular";
      case Kind::JointLimit:
        return "joint_limit";
    }
    return "unknown";
  }

 private:
  Kind kind_;
};

}  // namespace pkmlab
