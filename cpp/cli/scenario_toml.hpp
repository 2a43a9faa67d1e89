// TOML scenario files for the command-line tool (spec/CLI.md "Reading input"): a nesting check
// made on the text before toml++ sees it, toml++'s tree turned into the JSON document the JSON
// reader gives (so scenario_json.hpp checks both), toml++'s errors turned into "KEY: rule", and
// the TOML text of a resolved scenario (`scenario show`).
#pragma once

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "flexarm/core/describe.hpp"
#include "flexarm/core/error.hpp"
#include "flexarm/core/parameters.hpp"

namespace flexarm::cli {

/// Deepest nesting of tables and arrays a scenario document may have (the root table is level 1).
inline constexpr int kMaxDepth = 64;

namespace toml_detail {

/// An upper bound of the nesting depth of a TOML document, from its text alone: table headers
/// (`[a.b]` is 2 levels, `[[a.b]]` 3), dotted keys (`a.b.c = ...` adds 3 levels to its table),
/// arrays and inline tables. Strings and comments are skipped. Never less than the true depth of
/// a document toml++ accepts, so a document it passes cannot nest deeper than `limit`.
inline int depth_bound(std::string_view s, int limit) {
    const std::size_t n = s.size();
    int header = 0, best = 1, run = 0;
    std::vector<char> open;  // '[' or '{' of the value being read
    bool line_start = true, in_value = false;
    auto note = [&](int d) {
        if (d > best) best = d;
        return best > limit;
    };
    auto skip_string = [&](std::size_t& i) {  // s[i] is a quote; leaves i on the closing quote
        const char q = s[i];
        const bool triple = i + 2 < n && s[i + 1] == q && s[i + 2] == q;
        i += triple ? 3 : 1;
        for (; i < n; ++i) {
            if (q == '"' && s[i] == '\\') {
                ++i;
                continue;
            }
            if (!triple && s[i] == '\n') return;  // unterminated: toml++ reports it
            if (s[i] == q) {
                if (!triple) return;
                if (i + 2 < n && s[i + 1] == q && s[i + 2] == q) {
                    while (i + 3 < n && s[i + 3] == q) ++i;  // up to two quotes may end the content
                    i += 2;
                    return;
                }
            }
        }
    };
    for (std::size_t i = 0; i < n; ++i) {
        const char c = s[i];
        if (c == '#') {
            while (i + 1 < n && s[i + 1] != '\n') ++i;
            continue;
        }
        if (c == '"' || c == '\'') {
            skip_string(i);
            line_start = false;
            continue;
        }
        if (c == '\n') {
            if (open.empty()) {
                run = 0;
                in_value = false;
                line_start = true;
            }
            continue;
        }
        if (c == ' ' || c == '\t' || c == '\r') continue;
        if (c == '[' && line_start && open.empty()) {  // a table header
            const bool array = i + 1 < n && s[i + 1] == '[';
            i += array ? 2 : 1;
            int dots = 0;
            for (; i < n && s[i] != ']' && s[i] != '\n'; ++i) {
                if (s[i] == '"' || s[i] == '\'') skip_string(i);
                else if (s[i] == '.') ++dots;
            }
            if (array && i + 1 < n && s[i + 1] == ']') ++i;
            header = dots + 1 + (array ? 1 : 0);
            if (note(header + 1)) return best;
            line_start = false;
            continue;
        }
        line_start = false;
        if (c == '[' || c == '{') {
            open.push_back(c);
            in_value = c == '[';
            run = 0;
        } else if (c == ']' || c == '}') {
            if (!open.empty()) open.pop_back();
            in_value = true;
            run = 0;
        } else if (c == '=') {
            in_value = true;
            run = 0;
        } else if (c == ',') {
            in_value = !open.empty() && open.back() == '[';
            run = 0;
        } else if (c == '.' && !in_value) {
            ++run;
        }
        if (note(header + static_cast<int>(open.size()) + run + 1)) return best;
    }
    return best;
}

/// The TOML text of a date, time or date-time (kept as a binary value so that no key of a
/// scenario, text keys included, accepts it).
inline nlohmann::json date_marker(const toml::node& node) {
    std::ostringstream os;
    if (const auto* d = node.as_date()) os << d->get();
    else if (const auto* t = node.as_time()) os << t->get();
    else if (const auto* dt = node.as_date_time()) os << dt->get();
    else os << "a date or time";
    const std::string text = os.str();
    return nlohmann::json::binary(std::vector<std::uint8_t>(text.begin(), text.end()));
}

/// Lines of the text, for naming the key an error of toml++ points at.
inline std::vector<std::string_view> lines(std::string_view s) {
    std::vector<std::string_view> out;
    std::size_t start = 0;
    for (std::size_t i = 0; i <= s.size(); ++i)
        if (i == s.size() || s[i] == '\n') {
            out.push_back(s.substr(start, i - start));
            start = i + 1;
        }
    return out;
}

/// Appends code point `cp` to `out` as UTF-8.
inline void append_utf8(std::string& out, std::uint32_t cp) {
    if (cp < 0x80) {
        out += static_cast<char>(cp);
    } else if (cp < 0x800) {
        out += static_cast<char>(0xC0 | (cp >> 6));
        out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
        out += static_cast<char>(0xE0 | (cp >> 12));
        out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
        out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
        out += static_cast<char>(0xF0 | (cp >> 18));
        out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
        out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
        out += static_cast<char>(0x80 | (cp & 0x3F));
    }
}

/// Whether `c` may appear in a bare key (A-Z, a-z, 0-9, '_', '-').
inline bool is_bare_key_char(char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
}

/// Reads the key written at l[i..] (`a`, `"a b"` with its escapes, `'a'`, dotted with blanks around
/// the dots) in dotted form, each part as TOML reads it, and leaves `i` after it and the blanks that
/// follow; nullopt when the text there is not a key. Quotes, dots and brackets inside a quoted part
/// belong to the name.
inline std::optional<std::string> read_key(std::string_view l, std::size_t& i) {
    auto blanks = [&] { while (i < l.size() && (l[i] == ' ' || l[i] == '\t')) ++i; };
    std::string out;
    for (bool first = true;; first = false) {
        blanks();
        if (i >= l.size()) return std::nullopt;
        if (!first) out += '.';
        const char c = l[i];
        if (c == '\'') {
            const auto e = l.find('\'', i + 1);
            if (e == std::string_view::npos) return std::nullopt;
            out.append(l.substr(i + 1, e - i - 1));
            i = e + 1;
        } else if (c == '"') {
            for (++i;; ++i) {
                if (i >= l.size()) return std::nullopt;
                if (l[i] == '"') break;
                if (l[i] != '\\') { out += l[i]; continue; }
                if (++i >= l.size()) return std::nullopt;
                static constexpr std::string_view from = "btnfr\"\\", to = "\b\t\n\f\r\"\\";
                if (const auto k = from.find(l[i]); k != std::string_view::npos) { out += to[k]; continue; }
                const std::size_t n = l[i] == 'u' ? 4 : l[i] == 'U' ? 8 : 0;
                if (n == 0 || i + n >= l.size()) return std::nullopt;
                std::uint32_t cp = 0;
                const auto r = std::from_chars(l.data() + i + 1, l.data() + i + 1 + n, cp, 16);
                if (r.ptr != l.data() + i + 1 + n || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return std::nullopt;
                append_utf8(out, cp);
                i += n;
            }
            ++i;
        } else {
            const std::size_t b = i;
            while (i < l.size() && is_bare_key_char(l[i])) ++i;
            if (i == b) return std::nullopt;
            out.append(l.substr(b, i - b));
        }
        blanks();
        if (i >= l.size() || l[i] != '.') return out;
        ++i;
    }
}

/// The dotted key of the key/value line or table header at `line` (1-based), with its table; "" if
/// the line is neither (a value spread over several lines, say).
inline std::string key_at(std::string_view text, std::size_t line) {
    const auto ls = lines(text);
    if (line == 0 || line > ls.size()) return "";
    auto header_of = [](std::string_view l) -> std::optional<std::string> {
        std::size_t i = l.find_first_not_of(" \t");
        if (i == std::string_view::npos || l[i] != '[') return std::nullopt;
        i += (i + 1 < l.size() && l[i + 1] == '[') ? 2 : 1;
        auto h = read_key(l, i);
        if (!h || i >= l.size() || l[i] != ']') return std::nullopt;
        return h;
    };
    const std::string_view l = ls[line - 1];
    if (auto h = header_of(l)) return *h;
    std::size_t i = 0;
    const auto key = read_key(l, i);
    if (!key || i >= l.size() || l[i] != '=') return "";
    for (std::size_t j = line - 1; j-- > 0;)
        if (auto h = header_of(ls[j])) return h->empty() ? *key : *h + "." + *key;
    return *key;
}

/// Whether `s` is a decimal number literal (digits, underscores, one sign, a point, an exponent).
/// Whether `s` is a TOML decimal integer or float literal (sign, no leading zero, '_' only between
/// digits, a fraction and/or an exponent for a float); `integer` says which.
inline bool looks_numeric(std::string_view s, bool& integer) {
    std::size_t i = 0;
    const auto digits = [&](bool leading_zero_ok) {  // [0-9] ('_'? [0-9])*
        const std::size_t start = i;
        if (i >= s.size() || s[i] < '0' || s[i] > '9') return false;
        const bool zero = s[i] == '0';
        ++i;
        while (i < s.size()) {
            if (s[i] == '_' && i + 1 < s.size() && s[i + 1] >= '0' && s[i + 1] <= '9') i += 2;
            else if (s[i] >= '0' && s[i] <= '9') ++i;
            else break;
        }
        return leading_zero_ok || !zero || i == start + 1;
    };
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    if (!digits(false)) return false;
    integer = true;
    if (i < s.size() && s[i] == '.') {
        ++i;
        if (!digits(true)) return false;
        integer = false;
    }
    if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
        ++i;
        if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
        if (!digits(true)) return false;
        integer = false;
    }
    return i == s.size();
}

/// A number literal's own rule when toml++ cannot hold it: "must be an integer of magnitude at
/// most 2^53" for an integer beyond 64 bits, "must be a finite number" for a float beyond a
/// double's range; nullopt for anything else.
inline std::optional<std::string> literal_rule(std::string_view literal) {
    bool integer = false;
    if (!looks_numeric(literal, integer)) return std::nullopt;
    if (integer) return "must be an integer of magnitude at most 2^53 (got " + std::string(literal) + ")";
    std::string plain;
    for (char c : literal)
        if (c != '_') plain += c;
    const double v = std::strtod(plain.c_str(), nullptr);
    if (!std::isfinite(v)) return "must be a finite number (got " + std::string(literal) + ")";
    return std::nullopt;
}

}  // namespace toml_detail

/// toml++'s tree as the JSON document the scenario reader takes. `depth` guards the recursion.
inline nlohmann::json toml_to_json(const toml::node& node, int depth = 1) {
    if (depth > kMaxDepth && (node.is_table() || node.is_array())) throw ValidationError("scenario", "nested deeper than 64 levels");
    if (const auto* t = node.as_table()) {
        nlohmann::json out = nlohmann::json::object();
        for (const auto& [key, value] : *t) out[std::string(key.str())] = toml_to_json(value, depth + 1);
        return out;
    }
    if (const auto* a = node.as_array()) {
        nlohmann::json out = nlohmann::json::array();
        for (const auto& value : *a) out.push_back(toml_to_json(value, depth + 1));
        return out;
    }
    if (const auto* v = node.as_integer()) return v->get();
    if (const auto* v = node.as_floating_point()) return v->get();  // nan and inf survive, validate() rejects them
    if (const auto* v = node.as_boolean()) return v->get();
    if (const auto* v = node.as_string()) return v->get();
    return toml_detail::date_marker(node);
}

/// Parses a TOML scenario document; errors name the key where one can be told, else `file`.
inline nlohmann::json parse_toml(std::string_view text, const std::string& file) {
    if (toml_detail::depth_bound(text, kMaxDepth) > kMaxDepth) throw ValidationError(file, "nested deeper than 64 levels");
    toml::table table;
    try {
        table = toml::parse(text, file);
    } catch (const toml::parse_error& e) {
        const std::string what(e.description());
        const auto line = static_cast<std::size_t>(e.source().begin.line);
        const std::string key = toml_detail::key_at(text, line);
        const std::string where = " (line " + std::to_string(line) + ", column " + std::to_string(e.source().begin.column) + ")";
        if (what.find("cannot redefine") != std::string::npos || what.find("already defined") != std::string::npos)
            throw ValidationError(key.empty() ? file : key, "duplicate key" + (key.empty() ? where : std::string()));
        const auto q1 = what.find('\''), q2 = what.rfind('\'');
        if (q1 != std::string::npos && q2 > q1 &&
            (what.find("not representable") != std::string::npos || what.find("could not be interpreted") != std::string::npos))
            if (auto rule = toml_detail::literal_rule(std::string_view(what).substr(q1 + 1, q2 - q1 - 1)))
                throw ValidationError(key.empty() ? file : key, *rule);
        throw ValidationError(file, "is not valid TOML: " + what + where);
    }
    try {
        return toml_to_json(table);
    } catch (const ValidationError& e) {
        throw ValidationError(file, e.rule());
    }
}

/// Reads a --set VALUE as a TOML value (`10`, `[0.05, 2.0]`, `"text"`, `true`); nullopt when the
/// text is not one. A number literal that no double or 64-bit integer holds raises `key`'s rule.
inline std::optional<nlohmann::json> toml_value(const std::string& key, const std::string& text) {
    if (text.empty()) return std::nullopt;  // a value may span lines (an array), or end in a comment
    const std::string doc = "v = " + text;
    if (toml_detail::depth_bound(doc, kMaxDepth) > kMaxDepth) throw ValidationError(key, "nested deeper than 64 levels");
    try {
        const toml::table t = toml::parse(doc);
        if (t.size() != 1 || !t.contains("v")) return std::nullopt;
        return toml_to_json(*t.get("v"), 2);
    } catch (const toml::parse_error&) {
        if (auto rule = toml_detail::literal_rule(text)) throw ValidationError(key, *rule);
        return std::nullopt;
    }
}

namespace toml_detail {

inline std::string number_text(double v) {
    if (std::isnan(v)) return "nan";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    std::string s(buf, r.ptr);
    if (s.find_first_of(".e") == std::string::npos) s += ".0";
    return s;
}

inline std::string string_text(const std::string& v) {
    std::string out = "\"";
    for (unsigned char c : v) {
        switch (c) {
            case '"': out += "\\\""; break;
            case '\\': out += "\\\\"; break;
            case '\n': out += "\\n"; break;
            case '\t': out += "\\t"; break;
            case '\r': out += "\\r"; break;
            default:
                if (c < 0x20 || c == 0x7f) {
                    char buf[8];
                    std::snprintf(buf, sizeof buf, "\\u%04x", c);
                    out += buf;
                } else {
                    out += static_cast<char>(c);
                }
        }
    }
    return out + "\"";
}

template <typename It>
std::string list_text(It begin, It end) {
    std::string out = "[";
    for (It i = begin; i != end; ++i) out += (i == begin ? "" : ", ") + number_text(*i);
    return out + "]";
}

}  // namespace toml_detail

/// The TOML text of a scenario, every key, in the description table's order; it reads back as the
/// same scenario.
inline std::string to_toml(const Scenario& sc) {
    using namespace toml_detail;
    std::string out, section;
    describe(sc, [&](const Field& f, const auto& field) {
        using T = std::decay_t<decltype(field)>;
        if (section != f.section) {
            section = f.section;
            out += "\n[" + section + "]\n";
        }
        std::string v;
        if constexpr (std::is_same_v<T, double>) v = number_text(field);
        else if constexpr (std::is_same_v<T, long long>) v = std::to_string(field);
        else if constexpr (std::is_same_v<T, std::string>) v = string_text(field);
        else if constexpr (std::is_same_v<T, std::optional<double>>) v = field ? number_text(*field) : "\"plant\"";
        else if constexpr (std::is_same_v<T, std::vector<double>>) v = list_text(field.begin(), field.end());
        else if constexpr (std::is_same_v<T, std::array<double, 4>>) v = list_text(field.begin(), field.end());
        else v = "[" + number_text(field.min) + ", " + number_text(field.max) + "]";
        out += std::string(f.key) + " = " + v + "\n";
    });
    return out;
}

}  // namespace flexarm::cli
