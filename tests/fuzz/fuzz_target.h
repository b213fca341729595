#pragma once
// The one entry point every fuzz target defines (libFuzzer's). Built with -fsanitize=fuzzer
// libFuzzer drives it; otherwise replay_main.cpp feeds it the corpus files, for CI.
#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);
