// Process start-up: malloc on transparent huge pages (see malloc_setup.cpp).
#pragma once

#include <string>

namespace meshprep::service {

// The GLIBC_TUNABLES value to re-execute with, or "" when the process should run as it is:
// `current` (the variable, nullptr when unset) already names glibc.malloc.hugetlb (the user's
// choice wins, =0 included), `reexecuted` (the guard variable) is set, glibc is older than 2.35
// (`glibc_version`), or the kernel's THP mode (`thp_enabled`, the sysfs line) is [never].
std::string huge_page_tunables(const char* current, bool reexecuted, const std::string& glibc_version,
                               const std::string& thp_enabled);

// Re-executes the binary once with huge_page_tunables(...) when it asks for it; returns when it
// does not (or when exec fails: the process then runs with the defaults).
void reexec_with_huge_page_malloc(char** argv);

}  // namespace meshprep::service
