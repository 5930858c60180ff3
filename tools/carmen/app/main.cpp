// hybridloc-carmen: the fine-pose stage on CARMEN logs with ground-truth relations (eval_cli.h).
#include <iostream>

#include "hybridloc/carmen/eval_cli.h"

int main(int argc, char** argv) {
  return hybridloc::carmen::carmen_main(argc, argv, std::cout, std::cerr);
}
