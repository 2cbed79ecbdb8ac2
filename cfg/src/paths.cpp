#include "juggler/cfg/config.hpp"

namespace juggler::cfg {

std::string default_config_dir() { return JUGGLER_CFG_DIR; }

}  // namespace juggler::cfg
