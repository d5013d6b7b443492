// Smoke test for an installed (or add_subdirectory'd) daectl: headers are found, C++20 is
// propagated by daectl::daectl, and daectl::sim links the four SUNDIALS libraries.
#include <daectl/core/types.hpp>
#include <daectl/version.hpp>

// Headers that other parts of the library provide; included when present so the consumer also
// exercises them without depending on their existence.
#if __has_include(<daectl/core/constrained_model.hpp>)
#include <daectl/core/constrained_model.hpp>
#endif
#if __has_include(<daectl/sim/ida_stepper.hpp>)
#include <daectl/sim/ida_stepper.hpp>
#endif

#include <ida/ida.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cstdio>
#include <string_view>

static_assert(__cplusplus >= 202002L, "daectl::daectl must propagate cxx_std_20");
static_assert(daectl::kVersion.major == DAECTL_VERSION_MAJOR);
#ifdef DAECTL_EXPECTED_VERSION_STRING
static_assert(std::string_view{DAECTL_VERSION_STRING} == DAECTL_EXPECTED_VERSION_STRING,
              "installed daectl/version.hpp does not match the CMake package version");
#endif

int main() {
  const daectl::Vector3d v(1.0, 2.0, 2.0);
  if (v.norm() != 3.0) {
    std::fprintf(stderr, "consumer: Eigen sanity check failed\n");
    return 1;
  }

  SUNContext ctx = nullptr;
  if (SUNContext_Create(nullptr, &ctx) != 0 || ctx == nullptr) {
    std::fprintf(stderr, "consumer: SUNContext_Create failed\n");
    return 1;
  }
  int rc = 0;
  N_Vector y = N_VNew_Serial(3, ctx);             // nvecserial
  SUNMatrix a = SUNDenseMatrix(3, 3, ctx);        // sunmatrixdense
  SUNLinearSolver ls = (y != nullptr && a != nullptr) ? SUNLinSol_Dense(y, a, ctx)
                                                      : nullptr;  // sunlinsoldense
  void* ida = IDACreate(ctx);                     // ida
  if (y == nullptr || a == nullptr || ls == nullptr || ida == nullptr) {
    std::fprintf(stderr, "consumer: creating SUNDIALS objects failed\n");
    rc = 1;
  }
  IDAFree(&ida);
  if (ls != nullptr) SUNLinSolFree(ls);
  if (a != nullptr) SUNMatDestroy(a);
  if (y != nullptr) N_VDestroy(y);
  SUNContext_Free(&ctx);

  if (rc == 0) std::printf("daectl %s consumer OK\n", DAECTL_VERSION_STRING);
  return rc;
}
