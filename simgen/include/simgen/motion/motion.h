#pragma once
// Prescribed joint motion with analytic position, velocity and acceleration, so MuJoCo's kinematics
// and sensor stages give exact IMU signals (every centripetal and tangential term) at any time.

#include <cstdint>
#include <vector>

namespace simgen {

// Value and first two time derivatives of a scalar trajectory.
struct Kin1 {
  double q = 0.0;    // [rad]
  double qd = 0.0;   // [rad/s]
  double qdd = 0.0;  // [rad/s^2]
};

// A smooth 0/1 activity envelope: holds, with quintic smootherstep transitions of `ramp_s`, so that
// its value, first and second derivatives are continuous (hence qacc of the motion is continuous).
class ActivityEnvelope {
 public:
  struct Knot {
    double t_s;   // start of the transition
    double from;  // level before
    double to;    // level after
  };
  ActivityEnvelope(std::vector<Knot> knots, double ramp_s);
  Kin1 Eval(double t_s) const;
  const std::vector<Knot>& knots() const { return knots_; }
  double ramp_s() const { return ramp_s_; }

 private:
  Kin1 EvalFrom(std::size_t first, double level, double t_s) const;
  std::vector<Knot> knots_;
  double ramp_s_;
  // Knots in time order, each transition over before the next begins (ManualMotion's): Eval finds
  // the knot by binary search instead of walking every earlier one, with the same result.
  bool ordered_ = false;
};

// "Manually activated" motion of one hinge (Yi et al. 2021, Section 3.2): a band-limited random
// signal (sum of sinusoids with random frequencies in [f_min, f_max] and random phases, RMS
// amplitude/sqrt(2) like a sinusoid of that amplitude) multiplied by an activity envelope with
// random pauses.
struct ManualMotionParams {
  double amplitude_deg = 45.0;  // amplitude of an equivalent sinusoid during activity [deg]
  double f_min_hz = 0.05;       // band of the random signal [Hz]
  double f_max_hz = 0.5;
  int components = 6;         // number of sinusoids
  double rest_start_s = 5.0;  // still at the start (the filters initialise here) [s]
  double active_min_s = 8.0;  // durations of active and paused spans, drawn uniformly [s]
  double active_max_s = 20.0;
  double pause_min_s = 1.0;
  double pause_max_s = 6.0;
  double ramp_s = 1.5;  // envelope transition time [s]
  void Validate(
      const char* where) const;  // throws std::invalid_argument naming the field and value
};

class ManualMotion {
 public:
  // Draws the profile for a trial of `duration_s` from `seed`.
  ManualMotion(const ManualMotionParams& params, double duration_s, std::uint64_t seed);
  Kin1 Eval(double t_s) const;
  // Eval(t_s).q alone (the same value), for the encoders.
  double Position(double t_s) const;
  const ActivityEnvelope& envelope() const { return envelope_; }

 private:
  struct Component {
    double amplitude_rad, omega_rad_s, phase_rad;
  };
  std::vector<Component> components_;
  ActivityEnvelope envelope_;
};

}  // namespace simgen
