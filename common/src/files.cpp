#include "juggler/common/files.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace juggler::common {

std::string read_text(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read " + file);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const std::string& file, const std::string& text) {
  std::ofstream out(file);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + file);
}

}  // namespace juggler::common
