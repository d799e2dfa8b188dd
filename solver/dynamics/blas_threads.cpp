#include "solver/dynamics/blas_threads.h"

#include <dlfcn.h>

#include <mutex>

namespace crush::detail {
namespace {

template <class F>
F lookup(const char* name) {
  return reinterpret_cast<F>(dlsym(RTLD_DEFAULT, name));
}

}  // namespace

bool use_single_threaded_blas() {
  static std::once_flag once;
  static bool found = false;
  std::call_once(once, [] {
    if (auto set = lookup<void (*)(int)>("openblas_set_num_threads")) {
      set(1);
      found = true;
    }
  });
  return found;
}

int openblas_threads() {
  auto get = lookup<int (*)()>("openblas_get_num_threads");
  return get ? get() : -1;
}

}  // namespace crush::detail
