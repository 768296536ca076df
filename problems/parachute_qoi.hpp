#pragma once
/// The quantities of interest of the three parachute problems (docs/studies.md), measured at the
/// output states of a run:
///   cross    — opening_time (the canopy's area projected on the horizontal plane first reaches
///              90 % of its largest value in the run), peak_line_tension (largest suspension-line
///              force), descent_speed (−v_z of the payload at the end);
///   parafoil — inflation_time (the volume enclosed by the pressurised surfaces and the symmetry
///              plane first reaches 90 % of its largest value), glide_speed (horizontal payload
///              speed at the end), glide_ratio (horizontal over descent speed at the end),
///              peak_riser_tension;
///   ringslot — inflation_time (the canopy's width across the payload–apex axis first reaches
///              90 % of its largest value), peak_line_tension, path_angle (the payload's velocity
///              below the horizontal at the end, degrees).
/// Times are interpolated linearly between outputs; peaks are over the output states, so runs
/// compared in a study share one output interval (studies/config).
#include <memory>

#include "para/model.hpp"
#include "para/qoi.hpp"

namespace para {

std::unique_ptr<QoiTracker> make_cross_qoi(const Model& model, int payload);
std::unique_ptr<QoiTracker> make_parafoil_qoi(const Model& model, int payload);
std::unique_ptr<QoiTracker> make_ringslot_qoi(const Model& model, int payload, int apex);

}  // namespace para
