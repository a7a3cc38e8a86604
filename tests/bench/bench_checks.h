// What the shadow benchmarks share: checks of what they measure (each failure on stderr, counted
// for the exit status) and a frame's light-pass time.
#pragma once

#include "offscreen.h"

#include <penumbra/standalone.h>

#include <cmath>
#include <cstdio>
#include <string>

namespace penumbra::bench {

inline int& failures() {
    static int count = 0;
    return count;
}

// Counts and prints a failed check, prefixed by the program's name.
inline void check(const char* program, bool ok, const std::string& what) {
    if (ok) return;
    std::fprintf(stderr, "%s: %s\n", program, what.c_str());
    ++failures();
}

inline bool positive(double ms) { return std::isfinite(ms) && ms > 0; }

// With validation on (PENUMBRA_VALIDATE=1: ctest's quick runs), any message of warning severity
// or above, of any type, is a failure.
inline void checkValidation(const char* program, const StandaloneDevice& dev) {
    check(program, dev.validationMessageCount() == 0,
          std::to_string(dev.validationMessageCount()) + " validation message(s) (the first: " +
              (dev.validationMessages().empty() ? std::string() : dev.validationMessages().front()) + ")");
}

// The median GPU ms of a frame's light passes: every pass named shadow* (each light's, the atlas).
inline double lightPassMs(const tools::RenderResult& r) {
    double t = 0;
    for (const auto& [pass, ms] : r.medianMs)
        if (pass.rfind("shadow", 0) == 0) t += ms;
    return t;
}

}  // namespace penumbra::bench
