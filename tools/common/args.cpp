#include "args.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace penumbra::tools {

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
        return makeError(Errc::InvalidArgument, "--" + name + " " + it->second + " is out of range [" +
                                                    std::to_string(min) + ", " + std::to_string(max) + "]");
    return v;
}

}  // namespace penumbra::tools
