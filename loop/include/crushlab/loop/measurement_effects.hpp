#pragma once
// Candidate effects of the measurement chain (the lab's instruments, not the rock), applied to what
// the model predicts before it meets the measurements. Off (zero) by default.
//   velocity_bias  the velocity is scaled at the calibration plane, the particle flies at another depth:
//                  measured = true (1 + b), b = depth offset / working distance (pinhole scale ~ 1/depth,
//                  Hartley & Zisserman 2004, sec. 6.1)
//   fines_lost     a share of the mass below fines_below_mm is lost in collection (dust, sticking to the
//                  chamber), the PSD renormalised to what was recovered (sieve practice allows such losses
//                  to be reported, ASTM C136 sec. 8.2)
//   sizing_bias    optical sizes above the lab's 4.75 mm sieve are scaled by (1 + s) (image-sizing bias, e.g.
//                  Maerz, Palangio & Franklin 1996, WipFrag), moving mass between the coarse classes
#include <string>
#include <vector>

#include "crushlab/sim/analysis/fragments.hpp"

namespace crushlab::loop {

struct MeasurementEffects {
  double velocity_bias = 0.0;
  double fines_lost = 0.0;        // 0..1
  double fines_below_mm = 0.6;
  double sizing_bias = 0.0;
  double optical_above_mm = 4.75; // sizes above this come from photos
};

double measured_velocity(double true_mps, const MeasurementEffects& e);

// Mass-retained fractions on a sieve series (largest first, the pan 0 last) after losing fines.
std::vector<double> lose_fines(const std::vector<double>& sieve_mm, const std::vector<double>& fraction, const MeasurementEffects& e);

// Mass-retained fractions of pieces (and fines) as the lab would report them on a sieve series
// (largest first, the pan 0 last): the optical sizes (above optical_above_mm) scaled by the sizing
// bias, sieved (sim::sieve_analysis), then fines lost. `sieved` receives the analysis before the loss.
// The one implementation: the loop's model shots (observe) go through it.
std::vector<double> measured_psd(const std::vector<double>& sieve_mm, const std::vector<sim::SizedMass>& pieces,
                                 const std::vector<sim::Progeny>& fines, double feed_diameter_m, const MeasurementEffects& e,
                                 sim::SieveAnalysis* sieved = nullptr);

struct MeasurementEffectInfo {
  std::string name, parameter, unit, model, source;
};
const std::vector<MeasurementEffectInfo>& measurement_effect_library();

}  // namespace crushlab::loop
