// glibc reads its malloc tunables once, when the process starts, from GLIBC_TUNABLES. With
// glibc.malloc.hugetlb=1 (glibc >= 2.35) malloc marks the memory it maps and the heap it grows
// for transparent huge pages (madvise), so OpenMesh's connectivity and property arrays and the
// stages' std::vectors fault in 2 MiB at a time instead of 4 KiB. On the virtual machines this
// project runs on a 4 KiB first touch costs ~12 µs: adding the four curvature properties to a
// 500k-vertex mesh took 88-118 ms of serial page faults. Measured on `meshprep run` of
// motorBike.obj.gz (clean, decimate to 50%, features), two runs each: 3.23 / 3.20 s → 2.86 / 2.82 s,
// peak RSS 184 → 188 MB. The binary therefore re-executes itself once with the tunable added,
// unless the user set it (either way), MESHPREP_MALLOC_REEXEC=0 is set or valgrind runs it.
#include "service/malloc_setup.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>

#if defined(__linux__) && defined(__GLIBC__)
#include <gnu/libc-version.h>
#include <unistd.h>
#define MESHPREP_CAN_REEXEC 1
#else
#define MESHPREP_CAN_REEXEC 0
#endif

namespace meshprep::service {

namespace {
constexpr const char* kGuard = "MESHPREP_MALLOC_REEXEC";  // "1" after the re-exec, "0" to opt out
constexpr const char* kTunable = "glibc.malloc.hugetlb";
}  // namespace

std::string huge_page_tunables(const char* current, bool reexecuted, const std::string& glibc_version,
                               const std::string& thp_enabled) {
  if (reexecuted) return "";
  if (current && std::strstr(current, kTunable)) return "";
  int major = 0, minor = 0;
  if (std::sscanf(glibc_version.c_str(), "%d.%d", &major, &minor) != 2 || major < 2 || (major == 2 && minor < 35))
    return "";
  if (thp_enabled.empty() || thp_enabled.find("[never]") != std::string::npos) return "";
  const std::string add = std::string(kTunable) + "=1";
  return current && *current ? std::string(current) + ":" + add : add;
}

void reexec_with_huge_page_malloc(char** argv) {
#if MESHPREP_CAN_REEXEC
  // Under valgrind the exec would leave the tool behind (it follows children only when asked).
  if (const char* preload = std::getenv("LD_PRELOAD"); preload && std::strstr(preload, "vgpreload")) return;
  const char* guard = std::getenv(kGuard);
  std::string thp;
  std::getline(std::ifstream("/sys/kernel/mm/transparent_hugepage/enabled"), thp);
  const std::string tunables = huge_page_tunables(std::getenv("GLIBC_TUNABLES"), guard != nullptr,
                                                  gnu_get_libc_version(), thp);
  if (tunables.empty()) return;
  if (setenv("GLIBC_TUNABLES", tunables.c_str(), 1) != 0 || setenv(kGuard, "1", 1) != 0) return;
  execv("/proc/self/exe", argv);
  // exec failed (no /proc, say): run as we are, with the defaults.
#else
  (void)argv;
#endif
}

}  // namespace meshprep::service
