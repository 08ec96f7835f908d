#pragma once
// Five-point central finite differences for the closed-form motion tests: with h = 1e-3 s the
// truncation error is ~h^4 (1e-12) and the round-off ~eps |x| / h^2 (1e-10), far below the
// tolerances of the tests that use them. They return the value type, not an Eigen expression of
// temporaries.

namespace rfutest {

constexpr double kFiniteDifferenceStep_s = 1e-3;

template <class F>
auto D1(const F& f, double t) -> decltype(f(t)) {
  constexpr double h = kFiniteDifferenceStep_s;
  return (f(t - 2 * h) - 8.0 * f(t - h) + 8.0 * f(t + h) - f(t + 2 * h)) / (12.0 * h);
}

template <class F>
auto D2(const F& f, double t) -> decltype(f(t)) {
  constexpr double h = kFiniteDifferenceStep_s;
  return (-f(t - 2 * h) + 16.0 * f(t - h) - 30.0 * f(t) + 16.0 * f(t + h) - f(t + 2 * h)) /
         (12.0 * h * h);
}

}  // namespace rfutest
