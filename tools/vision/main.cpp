// hybridloc-vision entry point: forwards the command line to run_vision() (vision.h).
#include <iostream>
#include <string>
#include <vector>

#include "vision.h"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  return hybridloc::vision::run_vision(args, std::cout, std::cerr);
}
