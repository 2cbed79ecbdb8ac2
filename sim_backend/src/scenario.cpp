#include "juggler/sim/scenario.hpp"
