#include "amrrt/path_planning/potential_params.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace amrrt {

void PotentialParams::validate() const {
  auto require = [](bool ok, const char* field, double value, const char* rule) {
    if (!ok)
      throw std::invalid_argument(std::string("PotentialParams.") + field + " = " + std::to_string(value) +
                                  ": must be " + rule);
  };
  require(std::isfinite(k_goal) && k_goal >= 0.0, "k_goal", k_goal, "finite and >= 0");
  require(std::isfinite(k_vor) && k_vor >= 0.0, "k_vor", k_vor, "finite and >= 0");
  require(std::isfinite(step_length) && step_length > 0.0, "step_length", step_length, "finite and > 0");
  require(max_steps >= 0, "max_steps", max_steps, ">= 0");
  require(attraction_probability >= 0.0 && attraction_probability < 1.0, "attraction_probability",
          attraction_probability, "in [0, 1) so that uniform samples keep asymptotic optimality");
  require(std::isfinite(clearance_margin) && clearance_margin >= 0.0, "clearance_margin", clearance_margin,
          "finite and >= 0");
  require(std::isfinite(clearance_exponent) && clearance_exponent >= 0.0, "clearance_exponent",
          clearance_exponent, "finite and >= 0");
}

}  // namespace amrrt
