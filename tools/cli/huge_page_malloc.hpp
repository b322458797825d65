// Start-up tuning of the rvs process: glibc's malloc backed by transparent huge pages.
#pragma once

namespace rvs::tools {

/// Re-executes this program once with glibc's malloc tunable `glibc.malloc.hugetlb=1` added to
/// GLIBC_TUNABLES, unless that tunable is already set (by an earlier call, or by the user: set it
/// to 0 to opt out). glibc reads its tunables before main, so a running process cannot switch them
/// on. Returns only when no re-execution happened (already set, under valgrind, or exec failed),
/// so call it first in main, before any thread exists. A debugger follows the exec; set the
/// tunable beforehand (either value) to keep one process.
///
/// Why: a camera run's start-up and frames touch tens of megabytes of fresh heap (Mesa's JIT and
/// framebuffers, OpenCV's images, assimp's 16 MB OBJ line buffer per file), and on a virtualised
/// host the first touch of each 4 KiB page costs microseconds; huge pages make a fraction of
/// those faults. The choice of pages changes no computed value.
void reexec_with_huge_page_malloc(char** argv);

}  // namespace rvs::tools
