// Reading and writing the JSON form of a scenario (spec/scenarios/json) for the command-line tool.
// Checks keys and types here; numeric rules are Scenario::validate()'s.
#pragma once

#include <fstream>
#include <set>
#include <type_traits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "flexarm/fields.hpp"
#include "flexarm/parameters.hpp"

namespace flexarm::cli {

using nlohmann::json;

namespace detail {

inline bool is_number(const json& v) { return v.is_number() && !v.is_boolean(); }

/// Checks that `v` can be stored in `field` (the kind of the key) and stores it.
template <typename Field>
void store(const std::string& key, const json& v, Field&& field) {
    using T = std::decay_t<Field>;
    if constexpr (std::is_same_v<T, double>) {
        if (!is_number(v)) throw ValidationError(key, "must be a number (got " + v.dump() + ")");
        field = v.get<double>();
    } else {
        if (!v.is_array()) throw ValidationError(key, "must be a list of numbers (got " + v.dump() + ")");
        for (const auto& e : v)
            if (!is_number(e)) throw ValidationError(key, "must be a list of numbers (got " + v.dump() + ")");
        if constexpr (is_bounds<T>::value) {
            if (v.size() != 2) throw ValidationError(key, "must have 2 entries [min, max] (got " + std::to_string(v.size()) + ")");
            field.min = v[0].get<double>();
            field.max = v[1].get<double>();
        } else if constexpr (std::is_same_v<T, std::array<double, 4>>) {
            if (v.size() != 4)
                throw ValidationError(key, "must have 4 entries [q, q_dot, theta, theta_dot] (got " + std::to_string(v.size()) + ")");
            for (std::size_t i = 0; i < 4; ++i) field[i] = v[i].get<double>();
        } else {
            field = v.get<std::vector<double>>();
        }
    }
}

}  // namespace detail

/// Overlays a (partial) scenario document over `sc`: absent keys keep their value; unknown keys
/// and wrong types raise ValidationError naming the key. Numeric rules are validate()'s.
inline void apply_document(const json& doc, Scenario& sc) {
    if (!doc.is_object()) throw ValidationError("scenario", "must be a JSON object");
    std::set<std::string> sections{"name", "description"}, keys;
    visit_scenario_fields(sc, [&](const char* section, const char* key, auto&&) {
        sections.insert(section);
        keys.insert(std::string(section) + "." + key);
    });
    for (const auto& [section, value] : doc.items()) {
        if (!sections.count(section)) throw ValidationError(section, "unknown key");
        if (section == "name" || section == "description") {
            if (!value.is_string()) throw ValidationError(section, "must be a string (got " + value.dump() + ")");
            continue;
        }
        if (!value.is_object()) throw ValidationError(section, "must be a table of keys");
        for (const auto& item : value.items())
            if (!keys.count(section + "." + item.key())) throw ValidationError(section + "." + item.key(), "unknown key");
    }
    if (doc.contains("name")) sc.name = doc["name"].get<std::string>();
    visit_scenario_fields(sc, [&](const char* section, const char* key, auto&& field) {
        if (doc.contains(section) && doc[section].contains(key))
            detail::store(std::string(section) + "." + key, doc[section][key], field);
    });
}

/// Sets one dotted key (`plant.stiffness`) in a document; `text` is parsed as JSON, else kept as a string.
inline void set_key(json& doc, const std::string& key, const std::string& text) {
    json value;
    try {
        value = json::parse(text);
    } catch (const json::parse_error&) {
        value = text;
    }
    const auto dot = key.find('.');
    if (dot == std::string::npos) {
        doc[key] = value;
    } else {
        const std::string section = key.substr(0, dot);
        if (doc.contains(section) && !doc[section].is_object()) throw ValidationError(section, "must be a table of keys");
        doc[section][key.substr(dot + 1)] = value;
    }
}

inline json read_json_file(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw ValidationError("scenario", "cannot open '" + path + "'");
    try {
        return json::parse(in);
    } catch (const json::parse_error& e) {
        throw ValidationError("scenario", std::string("is not valid JSON: ") + e.what());
    }
}

/// The fully resolved JSON form of a scenario (the layout of spec/scenarios/json).
inline json to_json(const Scenario& sc, const std::string& description = "") {
    json out{{"name", sc.name}, {"description", description}};
    visit_scenario_fields(sc, [&](const char* section, const char* key, const auto& field) {
        using T = std::decay_t<decltype(field)>;
        if constexpr (is_bounds<T>::value) out[section][key] = {field.min, field.max};
        else out[section][key] = field;
    });
    return out;
}

/// summary.json's figures, in order, for a scenario's run.
inline json summary_json(const Summary& s) {
    json out = json::object();
    visit_summary_fields(s, [&](const char* name, const auto& value) { out[name] = value; });
    return out;
}

}  // namespace flexarm::cli
