// See huge_page_malloc.hpp.
#include "huge_page_malloc.hpp"

#include <unistd.h>

#include <cstdlib>
#include <string>

namespace rvs::tools {

void reexec_with_huge_page_malloc(char** argv) {
  const char* current = std::getenv("GLIBC_TUNABLES");
  std::string tunables = current ? current : "";
  if (tunables.find("glibc.malloc.hugetlb") != std::string::npos) return;
  tunables += std::string(tunables.empty() ? "" : ":") + "glibc.malloc.hugetlb=1";
  if (setenv("GLIBC_TUNABLES", tunables.c_str(), 1) != 0) return;
  execv("/proc/self/exe", argv);
  // exec failed (no /proc, say): carry on with the default pages; the marker stays set, so a
  // child does not try again.
}

}  // namespace rvs::tools
