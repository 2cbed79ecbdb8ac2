#pragma once
// `juggler posture`, dispatched by the juggler command line.
#include "juggler/cfg/config.hpp"

namespace juggler::posture {

int posture_main(int argc, char** argv, const cfg::DeploymentRegistry& deployments);

}  // namespace juggler::posture
