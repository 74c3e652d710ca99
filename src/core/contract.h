// Caller mistakes that a cheap check can see (a worker index beyond the scratch, a scratch or a span
// sized for another topology, a stride that is not a multiple of 4) stop the program with a one-line
// message naming the function and the broken rule, in every build type: never undefined behaviour,
// and never only where assert() is on. Untrusted data is another matter: it is reported as a Status.
#pragma once

namespace wr::detail {

[[noreturn]] void contract_failed(const char* function, const char* rule);

}  // namespace wr::detail

#define WR_REQUIRE(condition, rule) ((condition) ? void(0) : ::wr::detail::contract_failed(__func__, rule))
