// Reading a scenario as spec/CLI.md "Reading input" and "--set" say: the file's kind from its
// extension, a regular file of at most 1 MiB, strict JSON (no trailing content, no duplicate key,
// no integer literal above 2^53, no number beyond a double, at most 64 levels deep) or TOML, and
// --set KEY=VALUE read as a TOML value. Every error is a ValidationError naming the file or the
// key. The command line and the reader's fuzz harness (tests/fuzz_reader.cpp) share this path.
#pragma once

#include <cerrno>
#include <cmath>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "flexarm/core/describe.hpp"
#include "flexarm/core/error.hpp"
#include "flexarm/flexarm.hpp"
#include "scenario_json.hpp"
#include "scenario_toml.hpp"

namespace flexarm::cli {

/// Largest scenario file read (1 MiB).
inline constexpr std::size_t kMaxFileBytes = 1048576;

enum class FileKind { json, toml };

/// The kind the extension names, in any letter case; nullopt for any other name.
inline std::optional<FileKind> file_kind(const std::string& path) {
    const auto dot = path.rfind('.');
    if (dot == std::string::npos || path.find('/', dot) != std::string::npos) return std::nullopt;
    std::string ext = path.substr(dot + 1);
    for (char& c : ext)
        if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    if (ext == "json") return FileKind::json;
    if (ext == "toml") return FileKind::toml;
    return std::nullopt;
}

namespace input_detail {

/// Builds the document from nlohmann's SAX events, refusing what the strict reader refuses.
class StrictBuilder {
public:
    using json = nlohmann::json;
    explicit StrictBuilder(std::string file) : file_(std::move(file)) {}

    bool null() { return add(json(nullptr)); }
    bool boolean(bool v) { return add(json(v)); }
    bool number_integer(json::number_integer_t v) {
        if (v > (1LL << 53) || v < -(1LL << 53)) return fail(value_key(), "must be an integer of magnitude at most 2^53 (got " + std::to_string(v) + ")");
        return add(json(v));
    }
    bool number_unsigned(json::number_unsigned_t v) {
        if (v > (1ULL << 53)) return fail(value_key(), "must be an integer of magnitude at most 2^53 (got " + std::to_string(v) + ")");
        return add(json(v));
    }
    bool number_float(json::number_float_t v, const std::string& raw) {
        if (raw.find_first_of(".eE") == std::string::npos)  // an integer literal beyond 64 bits
            return fail(value_key(), "must be an integer of magnitude at most 2^53 (got " + raw + ")");
        if (!std::isfinite(v)) return fail(value_key(), "must be a finite number (got " + raw + ")");
        return add(json(v));
    }
    bool string(std::string& v) { return add(json(std::move(v))); }
    bool binary(json::binary_t& v) { return add(json::binary(std::move(v))); }
    bool start_object(std::size_t) { return open(json::object()); }
    bool start_array(std::size_t) { return open(json::array()); }
    bool end_object() { return close(); }
    bool end_array() { return close(); }
    bool key(std::string& k) {
        Level& top = stack_.back();
        if (top.node->contains(k)) return fail(path(&k), "duplicate key");
        top.key = std::move(k);
        return true;
    }
    bool parse_error(std::size_t, const std::string& token, const nlohmann::detail::exception& e) {
        if (e.id == 406) return fail(value_key(), "must be a finite number (got " + token + ")");  // number overflow
        std::string what = e.what();
        if (what.rfind("[json.exception.", 0) == 0) {  // drop the library's tag, keep its words
            const auto close = what.find("] ");
            if (close != std::string::npos) what.erase(0, close + 2);
        }
        return fail(file_, "is not valid JSON: " + what);
    }

    json result() { return std::move(root_); }
    const std::optional<ValidationError>& error() const { return error_; }

private:
    struct Level {
        json* node;
        std::string key;  // the pending key, for an object
    };

    bool fail(const std::string& key, const std::string& rule) {
        if (!error_) error_.emplace(key, rule);
        return false;
    }
    /// The dotted key of the open objects (array levels add nothing), and `last` if given.
    std::string path(const std::string* last = nullptr) const {
        std::string out;
        for (std::size_t i = 0; i < stack_.size(); ++i) {
            if (!stack_[i].node->is_object()) continue;
            const bool top = i + 1 == stack_.size();
            const std::string& k = (top && last) ? *last : stack_[i].key;
            if (!k.empty()) out += (out.empty() ? "" : ".") + k;
        }
        return out;
    }
    std::string value_key() const {
        const std::string p = stack_.empty() ? std::string() : path();
        return p.empty() ? file_ : p;
    }
    json* place(json v) {
        if (stack_.empty()) {
            root_ = std::move(v);
            return &root_;
        }
        Level& top = stack_.back();
        if (top.node->is_array()) {
            top.node->push_back(std::move(v));
            return &top.node->back();
        }
        json& slot = (*top.node)[top.key];
        slot = std::move(v);
        return &slot;
    }
    bool add(json v) {
        place(std::move(v));
        return true;
    }
    bool open(json v) {
        if (stack_.size() + 1 > static_cast<std::size_t>(kMaxDepth)) return fail(file_, "nested deeper than 64 levels");
        json* node = place(std::move(v));
        stack_.push_back(Level{node, {}});
        return true;
    }
    bool close() {
        stack_.pop_back();
        if (!stack_.empty()) stack_.back().key.clear();
        return true;
    }

    std::string file_;
    json root_;
    std::vector<Level> stack_;
    std::optional<ValidationError> error_;
};

inline std::string errno_text(int e) { return std::strerror(e); }

}  // namespace input_detail

/// Parses a JSON scenario document strictly; errors name the key where there is one, else `file`.
inline nlohmann::json parse_json(const std::string& text, const std::string& file) {
    input_detail::StrictBuilder b(file);
    const bool ok = nlohmann::json::sax_parse(text, &b, nlohmann::json::input_format_t::json, true);
    if (b.error()) throw *b.error();
    if (!ok) throw ValidationError(file, "is not valid JSON");
    return b.result();
}

/// Parses a scenario document of the given kind.
inline nlohmann::json parse_document(const std::string& text, FileKind kind, const std::string& file) {
    nlohmann::json doc = kind == FileKind::json ? parse_json(text, file) : parse_toml(text, file);
    if (!doc.is_object()) throw ValidationError(file, "must hold a table of keys (a JSON object), not " + detail::shown(doc));
    return doc;
}

/// The bytes of a scenario file: a regular file (not a directory, FIFO or device) of at most 1
/// MiB, read without reading more than that. `shown` names the file in messages.
inline std::string read_file_capped(const std::string& path, const std::string& shown) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) throw ValidationError(shown, "cannot be read: " + input_detail::errno_text(errno));
    if (!S_ISREG(st.st_mode))
        throw ValidationError(shown, S_ISDIR(st.st_mode) ? "is a folder, not a scenario file" : "is not a regular file (a FIFO, socket or device)");
    if (static_cast<unsigned long long>(st.st_size) > kMaxFileBytes)
        throw ValidationError(shown, "is larger than 1 MiB (1048576 bytes): " + std::to_string(st.st_size) + " bytes");
    const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) throw ValidationError(shown, "cannot be read: " + input_detail::errno_text(errno));
    struct Closer {
        int fd;
        ~Closer() { ::close(fd); }
    } closer{fd};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) throw ValidationError(shown, "is not a regular file");
    std::string out(kMaxFileBytes + 1, '\0');
    std::size_t got = 0;
    while (got < out.size()) {
        const ssize_t r = ::read(fd, &out[got], out.size() - got);
        if (r < 0) {
            if (errno == EINTR) continue;
            throw ValidationError(shown, "cannot be read: " + input_detail::errno_text(errno));
        }
        if (r == 0) break;
        got += static_cast<std::size_t>(r);
    }
    if (got > kMaxFileBytes) throw ValidationError(shown, "is larger than 1 MiB (1048576 bytes)");
    out.resize(got);
    return out;
}

/// Reads a scenario file (kind by extension, then the rules above) into a document.
inline nlohmann::json read_scenario_file(const std::string& path, const std::string& shown) {
    const auto kind = file_kind(path);
    const std::string text = read_file_capped(path, shown);  // a folder or device is named as such first
    if (!kind) throw ValidationError(shown, "must be a .toml or .json file (the extension decides, in any letter case)");
    return parse_document(text, *kind, shown);
}

namespace input_detail {
/// KEY or VALUE of --set without the spaces, tabs and line breaks around it (spec/CLI.md).
inline std::string trim(const std::string& s) {
    const auto b = s.find_first_not_of(" \t\r\n");
    if (b == std::string::npos) return "";
    const auto e = s.find_last_not_of(" \t\r\n");
    return s.substr(b, e - b + 1);
}
}  // namespace input_detail

/// Applies one `--set KEY=VALUE` (the text after --set) to a document, as spec/CLI.md says.
inline void apply_set(nlohmann::json& doc, const std::string& assignment) {
    using input_detail::trim;
    const auto eq = assignment.find('=');
    if (eq == std::string::npos) throw ValidationError("--set", "needs KEY=VALUE (got '" + assignment + "')");
    const std::string key = trim(assignment.substr(0, eq));
    const std::string text = trim(assignment.substr(eq + 1));
    std::vector<std::string> sections, top;
    for (const auto& s : kSections) sections.emplace_back(s.name);
    const Scenario defaults;
    describe(defaults, [&](const Field& f, const auto&) {
        if (!*f.section) top.emplace_back(f.key);
    });
    auto known = [](const std::vector<std::string>& v, const std::string& k) {
        for (const auto& s : v)
            if (s == k) return true;
        return false;
    };
    const std::string shown_key = key.empty() ? "--set" : key;
    const auto dot = key.find('.');
    if (dot == std::string::npos) {
        if (known(sections, key)) throw ValidationError(key, "set one key, such as plant.stiffness (a whole section cannot be set)");
        if (!known(top, key)) throw ValidationError(shown_key, "must be a key such as plant.stiffness or name");
    } else if (dot == 0 || dot + 1 == key.size() || key.find('.', dot + 1) != std::string::npos) {
        throw ValidationError(shown_key, "must be a key such as plant.stiffness or name");
    }
    nlohmann::json value;
    if (auto v = toml_value(key, text)) value = std::move(*v);
    else value = text;
    if (dot == std::string::npos) {
        doc[key] = std::move(value);
        return;
    }
    const std::string section = key.substr(0, dot), name = key.substr(dot + 1);
    if (!known(sections, section)) throw ValidationError(key, "unknown key");
    if (doc.contains(section) && !doc[section].is_object()) throw ValidationError(section, "must be a table of keys");
    doc[section][name] = std::move(value);
}

/// The scenario a document (after any --set) describes, validated.
inline Scenario scenario_from(const nlohmann::json& doc) {
    Scenario sc;
    apply_document(doc, sc);
    sc.validate();
    return sc;
}

}  // namespace flexarm::cli
