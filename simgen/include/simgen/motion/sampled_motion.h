#pragma once
// Sampled joint trajectories on a common time base, interpolated so that position, velocity and
// acceleration are continuous (the IMU signals are then exact for the interpolated motion):
// - natural cubic splines through the values alone (second derivatives zero at both ends), or
// - quintic Hermite segments through values, first and second derivatives given at every knot (the
// motion is
//   then reproduced exactly at the knots, derivatives included).
// Times outside the knots are clamped to the first or last knot.

#include <cstddef>
#include <vector>

#include "simgen/motion/motion.h"

namespace simgen {

class SampledMotion {
 public:
  // `t_s`: strictly increasing knot times, at least 2 (the caller checks and reports bad input).
  explicit SampledMotion(std::vector<double> t_s);

  // Adds a column; returns its index. Sizes must equal the number of knots.
  std::size_t AddCubic(std::vector<double> y);
  std::size_t AddQuintic(std::vector<double> y, std::vector<double> yd, std::vector<double> ydd);

  // The knot interval holding t (clamped), shared by every column's evaluation at t.
  struct Where {
    std::size_t i = 1;  // interval [t_{i-1}, t_i]
    double t = 0.0;     // clamped time
  };
  Where Locate(double t) const;
  Kin1 Eval(std::size_t column, const Where& where) const;
  Kin1 Eval(std::size_t column, double t) const { return Eval(column, Locate(t)); }

  const std::vector<double>& knots() const { return t_; }
  double duration_s() const { return t_.back() - t_.front(); }

 private:
  struct Column {
    std::vector<double> y, m;  // cubic: values and second derivatives at the knots
    std::vector<double> yd,
        ydd;  // quintic: first and second derivatives (empty for a cubic column)
  };
  std::vector<double> t_;
  std::vector<Column> columns_;
};

}  // namespace simgen
