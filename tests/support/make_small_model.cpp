// The fixture of the reconstruction tests: trains the small model (small_model.h) into argv[1], so that
// each test process opens it instead of training its own (about 1.3 core-s each).
#include <cstdio>

#include "small_model.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_small_model OUT.model\n");
    return 2;
  }
  try {
    test::write_small_model(argv[1], test::small_materials());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_small_model: %s\n", e.what());
    return 1;
  }
  return 0;
}
