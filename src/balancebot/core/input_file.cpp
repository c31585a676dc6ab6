#include "balancebot/core/input_file.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <sys/stat.h>

namespace bb {

InputFile read_input_file(const std::string& path) {
  InputFile f;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    f.error = std::string("cannot be opened (") + std::strerror(errno) + ")";
    return f;
  }
  if (S_ISDIR(st.st_mode)) {
    f.error = "is a directory, not a file";
    return f;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    f.error = std::string("cannot be opened (") + std::strerror(errno) + ")";
    return f;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) {
    f.error = std::string("cannot be read (") + std::strerror(errno) + ")";
    return f;
  }
  f.text = std::move(ss).str();
  return f;
}

}  // namespace bb
