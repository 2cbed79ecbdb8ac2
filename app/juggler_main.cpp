// juggler: the paddle-juggling controller. Composition root: the command line (cli.cpp) over the
// deployments this program can run (deployments.cpp).
#include "cli.hpp"
#include "deployments.hpp"

int main(int argc, char** argv) {
  return juggler::app::juggler_main(argc, argv, juggler::app::standard_deployments());
}
