#pragma once
/// \file io/scene_lexer.hpp
/// The lexical layer of the scene file reader (io/scene_file.hpp): lines, blanks, and the
/// values of SPEC §1 (decimal numbers, integers, "x, y, z" vectors), each failing with an
/// InputError "FILE:LINE: <what> must be ..." that names the value and shows what was found.
/// Host-only; never prints.
#include "gpurt/error.hpp"
#include "gpurt/io/read_file.hpp"
#include "gpurt/math.hpp"

#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <string_view>
#include <system_error>

namespace gpurt {
namespace detail {

inline bool scene_is_space(char c) { return c == ' ' || c == '\t'; }
inline bool scene_is_digit(char c) { return c >= '0' && c <= '9'; }

inline std::string_view scene_trim(std::string_view s) {
    std::size_t b = 0, e = s.size();
    while (b < e && scene_is_space(s[b])) ++b;
    while (e > b && scene_is_space(s[e - 1])) --e;
    return s.substr(b, e - b);
}

/// Runs of spaces/tabs inside `s` become one space ("up \t direction" -> "up direction").
inline std::string scene_squeeze(std::string_view s) {
    std::string out;
    bool gap = false;
    for (char c : scene_trim(s)) {
        if (scene_is_space(c)) {
            gap = true;
            continue;
        }
        if (gap) out += ' ';
        gap = false;
        out += c;
    }
    return out;
}

/// `s` as shown in a message: at most ~60 bytes (never cutting a UTF-8 sequence),
/// control bytes as \xNN so that a binary file cannot garble a terminal.
inline std::string scene_show(std::string_view s) { return show_text(s); }
inline std::string scene_quote(std::string_view s) { return "'" + scene_show(s) + "'"; }

inline std::string scene_plural(unsigned long long n, const char* one, const char* many) {
    return std::to_string(n) + " " + (n == 1 ? one : many);
}

/// Decimal number of SPEC §1: [+-] digits [. digits] [(e|E) [+-] digits], at least one
/// mantissa digit ("5.", ".5" accepted). No hex, no nan/inf, no thousands separators.
inline bool scene_is_decimal(std::string_view s) {
    std::size_t i = 0, digits = 0;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    while (i < s.size() && scene_is_digit(s[i])) ++i, ++digits;
    if (i < s.size() && s[i] == '.') {
        ++i;
        while (i < s.size() && scene_is_digit(s[i])) ++i, ++digits;
    }
    if (digits == 0) return false;
    if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
        ++i;
        if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
        std::size_t exp_digits = 0;
        while (i < s.size() && scene_is_digit(s[i])) ++i, ++exp_digits;
        if (exp_digits == 0) return false;
    }
    return i == s.size();
}

/// True for the spellings of NaN and infinity that strtod would take, so that they get
/// their own message.
inline bool scene_is_nan_or_inf(std::string_view s) {
    if (!s.empty() && (s[0] == '+' || s[0] == '-')) s.remove_prefix(1);
    std::string low;
    for (char c : s) low += static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
    return low == "nan" || low == "inf" || low == "infinity" || low.rfind("nan(", 0) == 0;
}

/// Where a value came from, for messages: "FILE:LINE: <what> must be ...".
struct SceneCtx {
    const std::string& file;
    int line;
    const std::string& what;  ///< "sphere radius", "camera up direction", ...

    [[noreturn]] void fail(const std::string& message) const { GPURT_THROW(InputError, file, line, message); }
};

/// One finite float, or InputError naming `ctx.what`.
inline float scene_number(std::string_view token, const SceneCtx& ctx, const char* component = "") {
    const std::string what = ctx.what + component;
    if (token.empty()) ctx.fail(what + " must be a number, got nothing");
    if (scene_is_nan_or_inf(token))
        ctx.fail(what + " must be a finite number, got " + scene_quote(token) + " (NaN and infinity are refused)");
    if (!scene_is_decimal(token)) ctx.fail(what + " must be a decimal number (like -1.5e3), got " + scene_quote(token));
    std::string_view digits = token;
    if (digits[0] == '+') digits.remove_prefix(1);  // from_chars takes '-' but not '+'
    double value = 0.0;
    const auto res = std::from_chars(digits.data(), digits.data() + digits.size(), value, std::chars_format::general);
    if (res.ec == std::errc::result_out_of_range || (res.ec == std::errc() && std::fabs(value) > FLT_MAX)) {
        // from_chars also reports underflow (1e-400) as out of range; either way the text
        // does not name a float we could keep.
        ctx.fail(what + " is out of the range of a float (about 3.4e38), got " + scene_quote(token));
    }
    if (res.ec != std::errc() || res.ptr != digits.data() + digits.size())
        ctx.fail(what + " must be a decimal number, got " + scene_quote(token));
    return static_cast<float>(value);
}

/// A decimal integer with optional sign; saturates far outside any limit we check so
/// that "99999999999999999999" still gets a range message rather than wrapping.
inline long long scene_integer(std::string_view token, const SceneCtx& ctx) {
    if (token.empty()) ctx.fail(ctx.what + " must be an integer, got nothing");
    std::size_t i = 0;
    bool negative = false;
    if (token[0] == '+' || token[0] == '-') {
        negative = token[0] == '-';
        ++i;
    }
    if (i == token.size()) ctx.fail(ctx.what + " must be an integer, got " + scene_quote(token));
    long long v = 0;
    for (; i < token.size(); ++i) {
        if (!scene_is_digit(token[i])) ctx.fail(ctx.what + " must be an integer, got " + scene_quote(token));
        if (v < (1LL << 40)) v = v * 10 + (token[i] - '0');
    }
    return negative ? -v : v;
}

/// "x, y, z": exactly three numbers separated by commas.
inline Vec3 scene_vec3(std::string_view text, const SceneCtx& ctx) {
    std::string_view parts[3];
    std::size_t count = 0;
    std::size_t start = 0;
    while (true) {
        const std::size_t comma = text.find(',', start);
        const std::string_view part =
            scene_trim(text.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
        if (count < 3) parts[count] = part;
        ++count;
        if (comma == std::string_view::npos) break;
        start = comma + 1;
    }
    if (count != 3)
        ctx.fail(ctx.what + " must be 3 numbers separated by commas (x, y, z), got " + std::to_string(count) + " in " +
                 scene_quote(text));
    const char* names[3] = {" x", " y", " z"};
    return Vec3(scene_number(parts[0], ctx, names[0]), scene_number(parts[1], ctx, names[1]),
                scene_number(parts[2], ctx, names[2]));
}

/// The lines of a scene text: LF or CRLF, blank lines skipped, 1-based numbers kept. A
/// leading UTF-8 byte-order mark is skipped. A line longer than k_max_line_bytes or holding
/// a NUL byte is refused on its line (a NUL would cut a file name short); the cancel hook is
/// asked once per MiB of text.
class SceneLines {
public:
    SceneLines(const std::string& text, const std::string& name, const ReadControl& control)
        : all_(text), name_(name), control_(control) {
        if (all_.size() >= 3 && all_.compare(0, 3, "\xEF\xBB\xBF") == 0) all_.remove_prefix(3);  // UTF-8 BOM
    }
    /// The next non-blank line (without its end), or false at the end of the text.
    bool next(std::string_view& out) {
        while (pos_ < all_.size()) {
            if (pos_ - checked_ >= k_read_chunk_bytes) {
                control_.check();
                checked_ = pos_;
            }
            const std::size_t nl = all_.find('\n', pos_);
            const std::size_t end = nl == std::string_view::npos ? all_.size() : nl;
            std::string_view l = all_.substr(pos_, end - pos_);
            pos_ = nl == std::string_view::npos ? all_.size() : nl + 1;
            ++line_;
            if (l.size() > k_max_line_bytes)
                GPURT_THROW(InputError, name_, line_,
                            "line is longer than the limit of " + std::to_string(k_max_line_bytes) + " bytes");
            if (l.find('\0') != std::string_view::npos)
                GPURT_THROW(InputError, name_, line_,
                            "line holds a NUL byte (\\x00): a scene file is text, and a NUL would cut a value short: " +
                                scene_quote(scene_trim(l)));
            if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
            if (comments) {
                const std::size_t hash = l.find('#');
                if (hash != std::string_view::npos) l = l.substr(0, hash);
            }
            if (scene_trim(l).empty()) continue;
            out = l;
            return true;
        }
        return false;
    }
    int line() const { return line_; }  ///< number of the line last returned (or the last line)
    /// Version 1.2 (SPEC §8.0): a '#' starts a comment that runs to the end of its line; a
    /// line that is only a comment is skipped like a blank one. Set after the version line.
    bool comments = false;

private:
    std::string_view all_;
    const std::string& name_;
    const ReadControl& control_;
    std::size_t pos_ = 0, checked_ = 0;
    int line_ = 0;
};

}  // namespace detail
}  // namespace gpurt
