#include "contract.h"

#include <cstdio>
#include <cstdlib>

namespace wr::detail {

void contract_failed(const char* function, const char* rule) {
  std::fprintf(stderr, "wrinkles: %s: caller error: %s\n", function, rule);
  std::fflush(stderr);
  std::abort();
}

}  // namespace wr::detail
