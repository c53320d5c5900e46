#pragma once
// Reference samples: analytic materials written by hand to stand for samples a lab starts with. None
// is drawn from the built-in database's generator (generator.h), so an error measured on them is an
// honest estimate for a material the model has not seen. Names are stable (`sample:NAME` in gantryd).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "brdf/analytic/material.h"

namespace brdf::analytic {

// nullopt for an unknown name.
std::optional<AnalyticMaterial> reference_sample(std::string_view name);
std::vector<std::string> reference_sample_names();

}  // namespace brdf::analytic
