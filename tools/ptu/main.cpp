// hybridloc-ptu: see ptu.h and docs/pan-tilt.md.
#include <cstdio>

#include "ptu.h"

int main(int argc, char** argv) {
  return hybridloc::tools::run_ptu(argc, argv, stdout, stderr);
}
