// libFuzzer entry for the ULog reader (clang -fsanitize=fuzzer; off by
// default: -DLIEDYN_BUILD_LIBFUZZER=ON with clang builds ulog_libfuzzer).
// Any input must parse or throw liedyn::InvalidArgument; anything else —
// a crash, a sanitizer report, another exception — is a finding.
#include <cstddef>
#include <cstdint>
#include <span>

#include "liedyn/core/error.hpp"
#include "liedyn/ident/ulog.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  for (bool allow : {false, true}) {
    liedyn::ident::ULogOptions options;
    options.allow_truncated_end = allow;
    try {
      const liedyn::ident::ULog log =
          liedyn::ident::ULog::parse(std::span<const std::uint8_t>(data, size), "fuzz", options);
      for (const liedyn::ident::ULogSubscription& s : log.subscriptions())
        for (const liedyn::ident::ULogFlatField& f : s.fields)
          if (s.size() > 0) (void)s.value(s.size() - 1, f);
    } catch (const liedyn::InvalidArgument&) {
    }
  }
  return 0;
}
