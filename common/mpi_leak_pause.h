// A scope in which LeakSanitizer ignores what the calling thread allocates. MPI_Init and
// PetscInitialize allocate memory that OpenMPI frees nowhere, from libraries and run-time plugins
// built without frame pointers: LeakSanitizer would report it at exit with stacks that no suppression
// can name, and fail every MPI program of a sanitizer build (GOUGE_SANITIZE). Outside the scope leaks
// are still reported. In builds without AddressSanitizer the scope does nothing.
#pragma once

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#endif

namespace gouge {

class LeakCheckPause {
 public:
  LeakCheckPause() {
#if defined(__SANITIZE_ADDRESS__)
    __lsan_disable();
#endif
  }
  ~LeakCheckPause() {
#if defined(__SANITIZE_ADDRESS__)
    __lsan_enable();
#endif
  }
  LeakCheckPause(const LeakCheckPause&) = delete;
  LeakCheckPause& operator=(const LeakCheckPause&) = delete;
};

}  // namespace gouge
