// The fixture of `scripts/run-fuzz.sh --self-test` (docs/testing.md, "Fuzzing"): a parser of
// lines "<index> <value>" into a table of four slots, which reports the slot's old value. Built
// twice (tests/fuzz/CMakeLists.txt, only with -DDAECTL_FUZZ_SELF_TEST=ON, never in the normal
// build): as fuzz_broken_fixture with DAECTL_FUZZ_BROKEN_FIXTURE defined, the index is not
// checked and tests/fuzz/corpus/fuzz_broken_fixture/oob_index (index 4) reads one int past the
// heap block, which only AddressSanitizer sees (no crash without it); as fuzz_fixed_fixture the
// same parser checks the index and the same corpus must pass. The self-test requires both
// outcomes, so it fails if ASan is not in the fuzz flags, if the script misses a crash, or if
// it reports one that is not there.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <sstream>
#include <string>

namespace {

constexpr long kSlots = 4;

long parse(const std::string& text) {
  const std::unique_ptr<int[]> table(new int[kSlots]());
  std::istringstream in(text);
  long sum = 0;
  for (std::string line; std::getline(in, line);) {
    std::istringstream fields(line);
    long index = 0;
    int value = 0;
    if (!(fields >> index >> value)) continue;
#ifndef DAECTL_FUZZ_BROKEN_FIXTURE
    if (index < 0 || index >= kSlots) continue;  // the check the broken fixture lacks
#else
    if (index < 0) continue;
#endif
    sum += table[static_cast<std::size_t>(index)];  // the old value: an out-of-bounds read for index >= 4
    table[static_cast<std::size_t>(index) % kSlots] = value;
  }
  return sum;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  volatile long sink = parse(std::string(reinterpret_cast<const char*>(data), size));
  (void)sink;
  return 0;
}
