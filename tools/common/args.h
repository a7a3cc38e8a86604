// Tiny command-line parser shared by the tools: --name value and --flag, with range checks and
// messages that name the option. Errors are Errc::InvalidArgument.
#pragma once

#include <penumbra/result.h>

#include <array>
#include <map>
#include <string>
#include <vector>

namespace penumbra::tools {

class Args {
public:
    // `flags` take no value; `options` take one. Anything else starting with -- is an error.
    static Result<Args> parse(int argc, char** argv, const std::vector<std::string>& flags,
                              const std::vector<std::string>& options);

    bool flag(const std::string& name) const { return flags_.count(name) != 0; }
    bool has(const std::string& name) const { return values_.count(name) != 0; }
    std::string string(const std::string& name, const std::string& fallback = {}) const;
    Result<long> integer(const std::string& name, long fallback, long min, long max) const;
    Result<double> number(const std::string& name, double fallback, double min, double max) const;
    // "X,Y,Z": exactly three finite numbers, each in [min, max].
    Result<std::array<double, 3>> triple(const std::string& name, std::array<double, 3> fallback, double min,
                                         double max) const;
    const std::vector<std::string>& positional() const { return positional_; }

private:
    std::map<std::string, bool> flags_;
    std::map<std::string, std::string> values_;
    std::vector<std::string> positional_;
};

}  // namespace penumbra::tools
