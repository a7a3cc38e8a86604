#include "args.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace penumbra::tools {

namespace {
std::string g(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return b;
}
}  // namespace

Result<Args> Args::parse(int argc, char** argv, const std::vector<std::string>& flags,
                         const std::vector<std::string>& options) {
    Args a;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg.rfind("--", 0) != 0) {
            a.positional_.push_back(arg);
            continue;
        }
        const std::string name = arg.substr(2);
        if (std::find(flags.begin(), flags.end(), name) != flags.end()) {
            a.flags_[name] = true;
        } else if (std::find(options.begin(), options.end(), name) != options.end()) {
            if (i + 1 >= argc) return makeError(Errc::InvalidArgument, "option " + arg + " needs a value");
            a.values_[name] = argv[++i];
        } else {
            return makeError(Errc::InvalidArgument, "unknown option " + arg + " (see --help)");
        }
    }
    return a;
}

std::string Args::string(const std::string& name, const std::string& fallback) const {
    auto it = values_.find(name);
    return it == values_.end() ? fallback : it->second;
}

Result<long> Args::integer(const std::string& name, long fallback, long min, long max) const {
    auto it = values_.find(name);
    if (it == values_.end()) return fallback;
    errno = 0;
    char* end = nullptr;
    const long v = std::strtol(it->second.c_str(), &end, 10);
    if (errno || end == it->second.c_str() || *end)
        return makeError(Errc::InvalidArgument, "--" + name + " '" + it->second + "' is not an integer");
    if (v < min || v > max)
        return makeError(Errc::InvalidArgument, "--" + name + " " + it->second + " is out of range [" +
                                                    std::to_string(min) + ", " + std::to_string(max) + "]");
    return v;
}

Result<double> Args::number(const std::string& name, double fallback, double min, double max) const {
    auto it = values_.find(name);
    if (it == values_.end()) return fallback;
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(it->second.c_str(), &end);
    if (errno || end == it->second.c_str() || *end || !std::isfinite(v))
        return makeError(Errc::InvalidArgument, "--" + name + " '" + it->second + "' is not a finite number");
    if (v < min || v > max)
        return makeError(Errc::InvalidArgument, "--" + name + " " + it->second + " is out of range [" + g(min) + ", " +
                                                    g(max) + "]");
    return v;
}

Result<std::array<double, 3>> Args::triple(const std::string& name, std::array<double, 3> fallback, double min,
                                           double max) const {
    auto it = values_.find(name);
    if (it == values_.end()) return fallback;
    const std::string& text = it->second;
    std::array<double, 3> v{};
    const char* p = text.c_str();
    for (size_t i = 0; i < 3; ++i) {
        errno = 0;
        char* end = nullptr;
        v[i] = std::strtod(p, &end);
        const char expected = i < 2 ? ',' : '\0';
        if (errno || end == p || *end != expected || !std::isfinite(v[i]))
            return makeError(Errc::InvalidArgument, "--" + name + " '" + text + "' is not three numbers R,G,B");
        if (v[i] < min || v[i] > max)
            return makeError(Errc::InvalidArgument, "--" + name + " '" + text + "': each value must be in [" + g(min) +
                                                        ", " + g(max) + "]");
        p = end + 1;
    }
    return v;
}

}  // namespace penumbra::tools
