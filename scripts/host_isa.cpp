// Prints the widest of crosscut's instruction sets this CPU runs: CMake's try_run reads it
// when CROSSCUT_ISA=host (the default) to choose the build's -march.
#include <cstdio>

int main() {
  __builtin_cpu_init();
  const char* isa = __builtin_cpu_supports("x86-64-v4")   ? "x86-64-v4"
                    : __builtin_cpu_supports("x86-64-v3") ? "x86-64-v3"
                                                          : "baseline";
  std::printf("%s", isa);
  return 0;
}
