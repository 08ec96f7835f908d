#pragma once
// The seed paper's published figures (Yi et al. 2021, Sensors 21:1813, Tables 1 and 2; real
// subjects), for the side-by-side comparison in reports only. Nothing is tuned to them.

#include <array>
#include <string_view>

namespace eval::paper {

// Method ids of the paper's columns, in its order.
inline constexpr std::array<std::string_view, 5> kMethods = {"static", "linear", "joint_axis",
                                                             "gravity", "yi2021"};

struct Table1Row {
  std::string_view joint, axis;
  std::array<double, 5> mean_deg, sd_deg;  // in kMethods order
};

// Table 1: RMSE in degrees, mean +- SD over 10 subjects.
inline constexpr std::array<Table1Row, 9> kTable1 = {{
    {"ankle", "flexion", {4.3, 3.8, 3.6, 3.9, 2.7}, {0.4, 0.5, 0.8, 0.8, 0.6}},
    {"ankle", "adduction", {2.7, 2.3, 2.0, 2.1, 1.4}, {0.5, 0.7, 0.4, 0.7, 0.6}},
    {"ankle", "rotation", {2.8, 2.6, 2.4, 2.4, 1.1}, {0.4, 0.7, 0.7, 0.8, 0.6}},
    {"knee", "flexion", {4.0, 4.1, 3.5, 3.9, 2.6}, {0.5, 0.4, 0.8, 0.8, 0.4}},
    {"knee", "adduction", {2.8, 2.6, 2.2, 2.5, 1.5}, {0.5, 0.4, 0.8, 0.8, 0.4}},
    {"knee", "rotation", {2.7, 2.7, 2.4, 2.8, 1.3}, {0.5, 0.4, 0.8, 0.8, 0.4}},
    {"hip", "flexion", {7.2, 7.0, 5.1, 5.5, 2.8}, {0.4, 0.6, 0.3, 0.5, 0.3}},
    {"hip", "adduction", {6.3, 6.5, 3.2, 4.1, 2.1}, {0.5, 0.6, 0.6, 0.7, 0.5}},
    {"hip", "rotation", {6.8, 6.6, 2.3, 3.9, 2.0}, {0.6, 0.5, 0.5, 0.4, 0.3}},
}};

// Table 2: dispersion of the correction quaternions [deg], in kMethods order.
inline constexpr std::array<double, 5> kTable2Deg = {2.56, 2.37, 3.74, 4.37, 2.89};

}  // namespace eval::paper
