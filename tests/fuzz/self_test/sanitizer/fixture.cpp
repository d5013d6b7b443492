// scripts/run-sanitizers.sh --self-test (tests/fuzz/self_test/sanitizer/CMakeLists.txt): with
// DAECTL_SANITIZER_BROKEN_FIXTURE=1 an out-of-bounds heap read, =2 a signed overflow, without it
// the same code in bounds. Neither defect crashes without the sanitizers: only their reports
// make the broken tests fail, so the self-test fails if the flags do not reach the build.
#include <climits>
#include <cstdio>
#include <memory>

int main(int argc, char** argv) {
  (void)argv;
  const std::unique_ptr<int[]> table(new int[4]{1, 2, 3, INT_MAX - 10});
  // Indices from argc (1 when run without arguments), so the compiler cannot fold them away.
  const int last = argc + 2;  // 3: the last slot
#if defined(DAECTL_SANITIZER_BROKEN_FIXTURE) && DAECTL_SANITIZER_BROKEN_FIXTURE == 1
  const int index = last + 1;  // 4: one past the block
#else
  const int index = last;
#endif
  volatile int value = table[index];
#if defined(DAECTL_SANITIZER_BROKEN_FIXTURE) && DAECTL_SANITIZER_BROKEN_FIXTURE == 2
  value = value + 20 * argc;  // INT_MAX - 10 + 20: signed overflow
#else
  value = value - 20 * argc;
#endif
  std::printf("fixture: read %d and went on\n", static_cast<int>(value));
  return 0;
}
