// See huge_page_malloc.hpp.
#include "huge_page_malloc.hpp"

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>

namespace rvs::tools {

namespace {

// Valgrind preloads its core into the client; re-executing /proc/self/exe there would start the
// bare tool binary (which refuses to run) instead of the program under valgrind.
bool under_valgrind() {
  const char* preload = std::getenv("LD_PRELOAD");
  return preload != nullptr && std::strstr(preload, "vgpreload") != nullptr;
}

}  // namespace

void reexec_with_huge_page_malloc(char** argv) {
  if (under_valgrind()) return;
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
