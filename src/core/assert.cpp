#include "kinema/core/assert.hpp"

#include <atomic>
#include <cstdio>
#include <cstdlib>

namespace kinema::core {
namespace {

void default_handler(const AssertionSite& site, std::string_view message) {
  std::fprintf(stderr, "kinema: contract violated at %s:%d in %s: (%s) %.*s\n", site.file,
               site.line, site.function, site.condition, static_cast<int>(message.size()),
               message.data());
  std::abort();
}

std::atomic<AssertionHandler> g_handler{&default_handler};

}  // namespace

AssertionHandler set_assertion_handler(AssertionHandler handler) noexcept {
  return g_handler.exchange(handler != nullptr ? handler : &default_handler);
}

void assertion_failed(const AssertionSite& site, std::string_view message) {
  g_handler.load()(site, message);
}

}  // namespace kinema::core
