// Reading and writing the JSON form of a scenario (spec/scenarios/json) for the command-line tool.
// Checks keys and types here; numeric rules are Scenario::validate()'s.
#pragma once

#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "flexarm/parameters.hpp"

namespace flexarm::cli {

using nlohmann::json;

namespace detail {

inline const json& field_spec() {
    // section -> field -> kind ("number", "string", "vector", "pair", "state4")
    static const json spec = json::parse(R"({
      "plant": {"link_inertia": "number", "link_damping": "number", "motor_inertia": "number",
                "motor_damping": "number", "stiffness": "number"},
      "controller": {"lambda": "number", "k_s": "number", "k_pm": "number", "k_dm": "number"},
      "adaptation": {"gamma_J": "number", "gamma_b": "number", "J_bounds": "pair", "b_bounds": "pair"},
      "initial": {"J_hat": "number", "b_hat": "number", "state": "state4"},
      "reference": {"amplitudes": "vector", "frequencies": "vector", "phases": "vector", "offset": "number"},
      "sim": {"dt": "number", "t_final": "number"},
      "limits": {"max_deflection": "number"}
    })");
    return spec;
}

inline bool is_number(const json& v) { return v.is_number() && !v.is_boolean(); }

inline void check_kind(const std::string& key, const std::string& kind, const json& v) {
    if (kind == "number") {
        if (!is_number(v)) throw ValidationError(key, "must be a number (got " + v.dump() + ")");
        return;
    }
    if (!v.is_array()) throw ValidationError(key, "must be a list of numbers (got " + v.dump() + ")");
    for (const auto& e : v)
        if (!is_number(e)) throw ValidationError(key, "must be a list of numbers (got " + v.dump() + ")");
    if (kind == "pair" && v.size() != 2) throw ValidationError(key, "must have 2 entries [min, max] (got " + std::to_string(v.size()) + ")");
    if (kind == "state4" && v.size() != 4)
        throw ValidationError(key, "must have 4 entries [q, q_dot, theta, theta_dot] (got " + std::to_string(v.size()) + ")");
}

}  // namespace detail

/// Checks keys and types of a (partial) scenario document.
inline void check_document(const json& doc) {
    if (!doc.is_object()) throw ValidationError("scenario", "must be a JSON object");
    const json& spec = detail::field_spec();
    for (const auto& [section, value] : doc.items()) {
        if (section == "name" || section == "description") {
            if (!value.is_string()) throw ValidationError(section, "must be a string (got " + value.dump() + ")");
            continue;
        }
        if (!spec.contains(section)) throw ValidationError(section, "unknown key");
        if (!value.is_object()) throw ValidationError(section, "must be a table of keys");
        for (const auto& [field, v] : value.items()) {
            const std::string key = section + "." + field;
            if (!spec[section].contains(field)) throw ValidationError(key, "unknown key");
            detail::check_kind(key, spec[section][field].get<std::string>(), v);
        }
    }
}

/// Overlays a checked document over `sc` (absent keys keep their value).
inline void apply_document(const json& doc, Scenario& sc) {
    check_document(doc);
    auto num = [&](const char* s, const char* f, double& out) {
        if (doc.contains(s) && doc[s].contains(f)) out = doc[s][f].get<double>();
    };
    auto vec = [&](const char* s, const char* f) -> const json* {
        return (doc.contains(s) && doc[s].contains(f)) ? &doc[s][f] : nullptr;
    };
    if (doc.contains("name")) sc.name = doc["name"].get<std::string>();
    num("plant", "link_inertia", sc.plant.link_inertia);
    num("plant", "link_damping", sc.plant.link_damping);
    num("plant", "motor_inertia", sc.plant.motor_inertia);
    num("plant", "motor_damping", sc.plant.motor_damping);
    num("plant", "stiffness", sc.plant.stiffness);
    num("controller", "lambda", sc.controller.lambda);
    num("controller", "k_s", sc.controller.k_s);
    num("controller", "k_pm", sc.controller.k_pm);
    num("controller", "k_dm", sc.controller.k_dm);
    num("adaptation", "gamma_J", sc.adaptation.gamma_J);
    num("adaptation", "gamma_b", sc.adaptation.gamma_b);
    if (auto* v = vec("adaptation", "J_bounds")) sc.adaptation.J_min = (*v)[0], sc.adaptation.J_max = (*v)[1];
    if (auto* v = vec("adaptation", "b_bounds")) sc.adaptation.b_min = (*v)[0], sc.adaptation.b_max = (*v)[1];
    num("initial", "J_hat", sc.initial.J_hat);
    num("initial", "b_hat", sc.initial.b_hat);
    if (auto* v = vec("initial", "state"))
        for (std::size_t i = 0; i < 4; ++i) sc.initial.state[i] = (*v)[i].get<double>();
    if (auto* v = vec("reference", "amplitudes")) sc.reference.amplitudes = v->get<std::vector<double>>();
    if (auto* v = vec("reference", "frequencies")) sc.reference.frequencies = v->get<std::vector<double>>();
    if (auto* v = vec("reference", "phases")) sc.reference.phases = v->get<std::vector<double>>();
    num("reference", "offset", sc.reference.offset);
    num("sim", "dt", sc.sim.dt);
    num("sim", "t_final", sc.sim.t_final);
    num("limits", "max_deflection", sc.sim.max_deflection);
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
    return json{{"name", sc.name},
                {"description", description},
                {"plant", {{"link_inertia", sc.plant.link_inertia}, {"link_damping", sc.plant.link_damping},
                           {"motor_inertia", sc.plant.motor_inertia}, {"motor_damping", sc.plant.motor_damping},
                           {"stiffness", sc.plant.stiffness}}},
                {"controller", {{"lambda", sc.controller.lambda}, {"k_s", sc.controller.k_s}, {"k_pm", sc.controller.k_pm},
                                {"k_dm", sc.controller.k_dm}}},
                {"adaptation", {{"gamma_J", sc.adaptation.gamma_J}, {"gamma_b", sc.adaptation.gamma_b},
                                {"J_bounds", {sc.adaptation.J_min, sc.adaptation.J_max}},
                                {"b_bounds", {sc.adaptation.b_min, sc.adaptation.b_max}}}},
                {"initial", {{"J_hat", sc.initial.J_hat}, {"b_hat", sc.initial.b_hat}, {"state", sc.initial.state}}},
                {"reference", {{"amplitudes", sc.reference.amplitudes}, {"frequencies", sc.reference.frequencies},
                               {"phases", sc.reference.phases}, {"offset", sc.reference.offset}}},
                {"sim", {{"dt", sc.sim.dt}, {"t_final", sc.sim.t_final}}},
                {"limits", {{"max_deflection", sc.sim.max_deflection}}}};
}

}  // namespace flexarm::cli
