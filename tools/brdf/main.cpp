// brdf: learn reflectance models and inspect them (docs/cli.md).
#include "cli/run_tool.h"
#include "commands.h"

int main(int argc, char** argv) {
  namespace c = brdf::cli;
  return ::cli::run_tool(
      "brdf", "brdf - reflectance estimation toolkit (Nielsen, Jensen and Ramamoorthi 2015)",
      {{"train", "Learn the PCA model from MERL, NBRDF or built-in analytic materials", c::add_train},
       {"info", "Print a model's grid, training set, components and explained variance", c::add_info},
       {"directions", "Optimise sampling directions on a model (condition number, Sec. 4)", c::add_directions},
       {"reconstruct", "Reconstruct a full MERL BRDF from measured samples (eq. 12)", c::add_reconstruct},
       {"eval", "Accuracy of a direction set and reconstruction on test materials", c::add_eval},
       {"render", "Render a material on a sphere with the paper's two lights (PNG)", c::add_render},
       {"stress", "Numerical stress test of the reconstruction on a model", c::add_stress},
       {"crossval", "k-fold cross-validation of directions and reconstruction over a material set", c::add_crossval},
       {"report", "The whole accuracy report: every method, plots, renderings, accuracy.md (slow)", c::add_report}},
      argc, argv);
}
