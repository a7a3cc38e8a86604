// penumbra/result.h: how every Penumbra call reports failure. Decided once, for the whole library:
//
//  * Failures the caller cannot rule out in advance (a driver call that fails, a missing
//    feature, a file that cannot be read or written, a render graph that does not validate)
//    come back as a Result<T>: a value or an Error, shaped like C++23's std::expected but C++20
//    (a host's language level). The Error carries a code, the VkResult where a Vulkan call
//    failed, and a message that names the object and the problem. Reading value() or *r of a
//    Result that holds an Error, or error() of one that holds a value, is a caller mistake:
//    PENUMBRA_CHECK, below.
//  * Caller mistakes that break a documented precondition (a null device, a handle from another
//    graph, a pass context used outside its pass) are checked always, in every build type, by
//    PENUMBRA_CHECK: it prints the message to stderr and aborts. They never become undefined
//    behaviour and are never compiled out.
//
// Thread safety: Error and Result are plain values.
#pragma once

#include <vulkan/vulkan_core.h>

#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>

namespace penumbra {

enum class Errc {
    VulkanCall,        // a Vulkan call returned an error; Error::vk holds it
    NoDevice,          // no physical device matched
    MissingFeature,    // a device feature, extension, layer or format feature is absent
    InvalidArgument,   // an argument is out of range or malformed (sizes, NaN, indices)
    InvalidGraph,      // render graph validation failed; the message names passes and resources
    Io,                // a file could not be read or written
    ParseError,        // a file's contents are malformed
    Validation,        // the validation layer reported a message (tests and tools)
};

const char* errcName(Errc code);

struct Error {
    Errc code = Errc::InvalidArgument;
    VkResult vk = VK_SUCCESS;
    std::string message;

    // "InvalidGraph: pass 'main' reads 'shadow.depth' ..." with the VkResult when there is one.
    std::string describe() const;
};

// Aborts with `message` and the call site. Used by PENUMBRA_CHECK; never returns.
[[noreturn]] void contractViolation(const char* condition, const std::string& message,
                                    const char* file, int line);

// The error side of a Result, as std::unexpected is for std::expected:
// `return Unexpected(other.error());`.
template <class E>
class Unexpected {
public:
    explicit Unexpected(E error) : error_(std::move(error)) {}
    E& error() & { return error_; }
    const E& error() const& { return error_; }
    E&& error() && { return std::move(error_); }

private:
    E error_;
};
template <class E>
Unexpected(E) -> Unexpected<E>;

template <class T>
class [[nodiscard]] Result {
public:
    using value_type = T;
    Result() requires std::is_default_constructible_v<T> : v_(std::in_place_index<0>) {}
    template <class U = T>
        requires(std::is_constructible_v<T, U &&> && !std::is_same_v<std::remove_cvref_t<U>, Result> &&
                 !std::is_same_v<std::remove_cvref_t<U>, Unexpected<Error>>)
    Result(U&& value) : v_(std::in_place_index<0>, std::forward<U>(value)) {}
    Result(Unexpected<Error> error) : v_(std::in_place_index<1>, std::move(error).error()) {}

    bool has_value() const noexcept { return v_.index() == 0; }
    explicit operator bool() const noexcept { return has_value(); }

    T& value() & { return checked(*this); }
    const T& value() const& { return checked(*this); }
    T&& value() && { return std::move(checked(*this)); }
    T& operator*() & { return value(); }
    const T& operator*() const& { return value(); }
    T&& operator*() && { return std::move(*this).value(); }
    T* operator->() { return &value(); }
    const T* operator->() const { return &value(); }

    Error& error() & { return checkedError(*this); }
    const Error& error() const& { return checkedError(*this); }
    Error&& error() && { return std::move(checkedError(*this)); }

private:
    template <class Self>
    static auto& checked(Self& self) {
        if (!self.has_value()) contractViolation("has_value()", "value of a failed Result: " + std::get<1>(self.v_).message, __FILE__, __LINE__);
        return std::get<0>(self.v_);
    }
    template <class Self>
    static auto& checkedError(Self& self) {
        if (self.has_value()) contractViolation("!has_value()", "error() of a Result that holds a value", __FILE__, __LINE__);
        return std::get<1>(self.v_);
    }
    std::variant<T, Error> v_;
};

template <>
class [[nodiscard]] Result<void> {
public:
    using value_type = void;
    Result() = default;
    Result(Unexpected<Error> error) : error_(std::move(error).error()) {}

    bool has_value() const noexcept { return !error_; }
    explicit operator bool() const noexcept { return has_value(); }
    void value() const {
        if (error_) contractViolation("has_value()", "value of a failed Result: " + error_->message, __FILE__, __LINE__);
    }

    Error& error() & { return checkedError(); }
    const Error& error() const& { return const_cast<Result*>(this)->checkedError(); }
    Error&& error() && { return std::move(checkedError()); }

private:
    Error& checkedError() {
        if (!error_) contractViolation("!has_value()", "error() of a Result that holds a value", __FILE__, __LINE__);
        return *error_;
    }
    std::optional<Error> error_;
};

inline Unexpected<Error> makeError(Errc code, std::string message, VkResult vk = VK_SUCCESS) {
    return Unexpected<Error>(Error{code, vk, std::move(message)});
}

}  // namespace penumbra

// Always-on precondition check (not an assert: it stays in release builds).
#define PENUMBRA_CHECK(cond, message)                                                  \
    do {                                                                               \
        if (!(cond)) ::penumbra::contractViolation(#cond, (message), __FILE__, __LINE__); \
    } while (false)
