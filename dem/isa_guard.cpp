// A crosscut built for a wider instruction set than the CPU it runs on (a binary copied from
// the build machine, say) would die of an illegal instruction somewhere in its first step.
// This checks first and says what to do instead. It runs before every other static
// constructor of the program (priority 101, the earliest a program may take) and is compiled
// for plain x86-64 (dem/CMakeLists.txt), so that the check itself runs on any x86-64.
// Linked into every executable that links crosscut_kernel, as objects, not through the
// archive: an archive member nothing refers to is never linked.
#include <unistd.h>

#include <cstdio>
#include <cstring>

namespace {

__attribute__((constructor(101))) void RefuseACpuWithoutTheBuildsInstructionSet() {
  const char* isa = CROSSCUT_BUILD_ISA;
  __builtin_cpu_init();
  const bool runs = std::strcmp(isa, "x86-64-v4") == 0   ? __builtin_cpu_supports("x86-64-v4")
                    : std::strcmp(isa, "x86-64-v3") == 0 ? __builtin_cpu_supports("x86-64-v3")
                                                         : true;  // baseline; native: here
  if (runs) return;
  std::fprintf(stderr,
               "crosscut: this binary was built for instruction set %s (CROSSCUT_ISA), which "
               "this CPU does not have; build it on this machine (the default, "
               "CROSSCUT_ISA=host) or with -DCROSSCUT_ISA=baseline for any x86-64\n",
               isa);
  _exit(70);  // EX_SOFTWARE; before any static constructor, so nothing to unwind
}

}  // namespace
