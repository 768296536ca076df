// parabench: runs a registered problem or a scene file with a chosen time integrator
// (usage: parabench --help). The work is in the para_app library (driver.hpp).
#include "driver.hpp"

int main(int argc, char** argv) {
  return para::app::main(argc, argv);
}
