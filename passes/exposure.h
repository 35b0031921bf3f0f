#pragma once
// What passes/exposure.cpp shares with its tests: the CPU form of the adaptation step the
// shader (exposure_reduce.comp, ag_adapt_ev) mirrors.
namespace ag::nodes {

// One frame of dt_s seconds moves current_ev towards target_ev by 1 - 2^(-dt_s * speed),
// speed_up when the target is above, speed_down otherwise (halvings of the gap per second).
double exposure_adapt_ev(double current_ev, double target_ev, double dt_s, double speed_up,
                         double speed_down);

} // namespace ag::nodes
