// Writes the modelDescription.xml (FMI 2.0 or 3.0) of the unit it is linked with, and for FMI 3.0
// the sources/buildDescription.xml, from the unit's variable list: the same list the binary uses.
//   write_description 2|3 MODEL_DESCRIPTION [BUILD_DESCRIPTION] -- SOURCE_FILE...
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "unit.hpp"

using namespace flexarm::fmu;

namespace {

std::string xml(const std::string& s) {
    std::string out;
    for (char c : s) {
        switch (c) {
            case '&': out += "&amp;"; break;
            case '<': out += "&lt;"; break;
            case '>': out += "&gt;"; break;
            case '"': out += "&quot;"; break;
            default: out += c;
        }
    }
    return out;
}

/// SI exponents of a unit written as in the description table ("N·m·s/rad", "N·m·s²/rad³", "kg·m² per
/// (N·m)", "1/s"); false when a factor is not an SI unit (counts/rev, samples).
bool base_unit(std::string u, std::map<std::string, int>& exp) {
    int sign = 1;
    const std::string per = " per (";
    if (auto p = u.find(per); p != std::string::npos) {
        std::string inner = u.substr(p + per.size());
        if (inner.empty() || inner.back() != ')') return false;
        inner.pop_back();
        std::map<std::string, int> sub;
        if (!base_unit(inner, sub)) return false;
        for (auto& [k, v] : sub) exp[k] -= v;
        u = u.substr(0, p);
    }
    std::size_t i = 0;
    while (i < u.size()) {
        if (u.compare(i, 2, "\xc2\xb7") == 0) {  // middle dot
            i += 2;
            continue;
        }
        if (u[i] == '/') {
            sign = -1;
            ++i;
            continue;
        }
        std::size_t j = i;
        while (j < u.size() && ((u[j] >= 'a' && u[j] <= 'z') || (u[j] >= 'A' && u[j] <= 'Z') || u[j] == '1')) ++j;
        const std::string atom = u.substr(i, j - i);
        int power = 1;
        if (u.compare(j, 2, "\xc2\xb2") == 0) power = 2, j += 2;
        else if (u.compare(j, 2, "\xc2\xb3") == 0) power = 3, j += 2;
        if (atom == "1") {
        } else if (atom == "kg" || atom == "m" || atom == "s" || atom == "rad") {
            exp[atom] += sign * power;
        } else if (atom == "N") {
            exp["kg"] += sign * power;
            exp["m"] += sign * power;
            exp["s"] -= 2 * sign * power;
        } else {
            return false;
        }
        if (j == i) return false;
        i = j;
    }
    return true;
}

/// A unit of the description table in Modelica's unit syntax, which Dymola, OpenModelica and
/// Simulink read: "N·m·s²/rad³" -> "N.m.s2/rad3", "kg·m² per (N·m)" -> "kg.m2/(N.m)".
std::string modelica_unit(const std::string& u) {
    std::string out;
    const std::string per = " per (";
    const auto p = u.find(per);
    const std::string head = p == std::string::npos ? u : u.substr(0, p);
    for (std::size_t i = 0; i < head.size(); ++i) {
        if (head.compare(i, 2, "\xc2\xb7") == 0) out += '.', ++i;       // middle dot
        else if (head.compare(i, 2, "\xc2\xb2") == 0) out += '2', ++i;  // superscript 2
        else if (head.compare(i, 2, "\xc2\xb3") == 0) out += '3', ++i;  // superscript 3
        else out += head[i];
    }
    if (p != std::string::npos) {
        const std::string inner = modelica_unit(u.substr(p + per.size(), u.size() - p - per.size() - 1));
        const auto slash = out.find('/');
        if (slash == std::string::npos) out += "/(" + inner + ")";
        else out = out.substr(0, slash) + "/(" + out.substr(slash + 1) + "." + inner + ")";
    }
    return out;
}

std::string unit_definitions(const Unit& unit) {
    std::map<std::string, bool> names;
    for (const auto& v : unit.vars)
        if (v.type == Type::real && !v.unit.empty()) names[v.unit] = true;
    std::ostringstream os;
    os << "  <UnitDefinitions>\n";
    for (const auto& [name, _] : names) {
        std::map<std::string, int> exp;
        os << "    <Unit name=\"" << xml(modelica_unit(name)) << "\"";
        if (base_unit(name, exp)) {
            os << ">\n      <BaseUnit";
            for (const auto& [k, p] : exp)
                if (p != 0) os << " " << k << "=\"" << p << "\"";
            os << "/>\n    </Unit>\n";
        } else {
            os << "/>\n";
        }
    }
    os << "  </UnitDefinitions>\n";
    return os.str();
}

const char* causality_name(Causality c) {
    switch (c) {
        case Causality::independent: return "independent";
        case Causality::parameter: return "parameter";
        case Causality::input: return "input";
        case Causality::output: return "output";
        default: return "local";
    }
}

std::string variability(const Variable& v) {
    if (v.causality == Causality::parameter) return "fixed";
    return v.type == Type::real ? "continuous" : "discrete";
}

const char* kLogCategories2 =
    "  <LogCategories>\n"
    "    <Category name=\"logStatusError\" description=\"Errors: invalid parameters (naming the key), refused steps\"/>\n"
    "    <Category name=\"logStatusDiscard\" description=\"A run stopped by a stop rule (diverged, safety limit)\"/>\n"
    "  </LogCategories>\n";
const char* kLogCategories3 =
    "  <LogCategories>\n"
    "    <Category name=\"logStatusError\" description=\"Errors: invalid parameters (naming the key), refused steps\"/>\n"
    "    <Category name=\"logStatusWarning\" description=\"A run stopped by a stop rule (diverged, safety limit)\"/>\n"
    "  </LogCategories>\n";

#ifndef FLEXARM_FMU_VERSION
#define FLEXARM_FMU_VERSION "0"
#endif
const char* kLicense =
    "MIT (flexarm). sources/ also carries the FMI headers (BSD-2-Clause, LICENSE-FMI-headers.txt) and the Eigen headers "
    "the sources include (MPL-2.0, Eigen/COPYING.MPL2; two files under BSD-3-Clause and Apache-2.0, Eigen/README.md).";

/// version, generationTool, generationDateAndTime and license: attributes of fmiModelDescription.
std::string metadata(const std::string& date) {
    std::string out = std::string(" version=\"") + FLEXARM_FMU_VERSION + "\" generationTool=\"flexarm " + FLEXARM_FMU_VERSION + "\"";
    if (!date.empty()) out += " generationDateAndTime=\"" + xml(date) + "\"";
    return out + " license=\"" + xml(kLicense) + "\"";
}

std::string default_experiment() { return "  <DefaultExperiment startTime=\"0\" stopTime=\"12\" stepSize=\"0.0005\"/>\n"; }

bool listed_as_output(const Variable& v) { return v.causality == Causality::output; }

/// FMI 2: the 1-based indices, in ModelVariables, of the inputs (feedthrough) or none.
std::string dependencies2(const Unit& u) {
    if (!u.feedthrough()) return "";
    std::string out;
    for (std::size_t i = 0; i < u.vars.size(); ++i)
        if (u.vars[i].causality == Causality::input) out += (out.empty() ? "" : " ") + std::to_string(i + 1);
    return out;
}

std::string dependencies3(const Unit& u) {
    if (!u.feedthrough()) return "";
    std::string out;
    for (std::size_t i = 0; i < u.vars.size(); ++i)
        if (u.vars[i].causality == Causality::input) out += (out.empty() ? "" : " ") + std::to_string(i);
    return out;
}

std::string states_dependencies2(const Unit& u) {
    std::string out;
    for (std::size_t i = 0; i < u.vars.size(); ++i)
        if (u.vars[i].state) out += (out.empty() ? "" : " ") + std::to_string(i + 1);
    return out;
}

void write2(const Unit& u, std::ostream& os, const std::string& date) {
    os << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    os << "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"" << u.model_name() << "\" guid=\"" << instantiation_token(u)
       << "\" description=\"" << xml(u.description()) << "\"" << metadata(date) << " variableNamingConvention=\"structured\""
       << " numberOfEventIndicators=\"0\">\n";
    // No SourceFiles: FMI 2 lists C files for the importer's C compiler; these sources are C++17
    // (sources/CMakeLists.txt builds them).
    const char* state = " canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\"";
    if (u.model_exchange())
        os << "  <ModelExchange modelIdentifier=\"" << u.model_name() << "\" canNotUseMemoryManagementFunctions=\"true\"" << state << "/>\n";
    os << "  <CoSimulation modelIdentifier=\"" << u.model_name()
       << "\" canHandleVariableCommunicationStepSize=\"true\" canNotUseMemoryManagementFunctions=\"true\"" << state << "/>\n";
    os << unit_definitions(u) << kLogCategories2 << default_experiment();
    os << "  <ModelVariables>\n";
    for (std::size_t i = 0; i < u.vars.size(); ++i) {
        const Variable& v = u.vars[i];
        os << "    <!-- " << i + 1 << " -->\n";
        os << "    <ScalarVariable name=\"" << xml(v.name) << "\" valueReference=\"" << i << "\"";
        if (!v.description.empty()) os << " description=\"" << xml(v.description) << "\"";
        os << " causality=\"" << causality_name(v.causality) << "\" variability=\"" << variability(v) << "\"";
        if (v.causality == Causality::parameter) os << " initial=\"exact\"";
        if (v.causality == Causality::local && v.state) os << " initial=\"exact\"";
        if (v.causality == Causality::local && v.derivative_of >= 0) os << " initial=\"calculated\"";
        if (v.causality == Causality::output) os << " initial=\"calculated\"";
        os << ">\n      ";
        const char* tag = v.type == Type::real ? "Real" : v.type == Type::integer ? "Integer" : v.type == Type::boolean ? "Boolean" : "String";
        os << "<" << tag;
        if (v.derivative_of >= 0) os << " derivative=\"" << v.derivative_of + 1 << "\"";
        if (!v.start.empty() || v.type == Type::string && v.causality == Causality::parameter) os << " start=\"" << xml(v.start) << "\"";
        if (v.type == Type::real && !v.unit.empty()) os << " unit=\"" << xml(modelica_unit(v.unit)) << "\"";
        os << "/>\n    </ScalarVariable>\n";
    }
    os << "  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n";
    for (std::size_t i = 0; i < u.vars.size(); ++i)
        if (listed_as_output(u.vars[i]))
            os << "      <Unknown index=\"" << i + 1 << "\" dependencies=\"" << (u.model_exchange() ? states_dependencies2(u) : dependencies2(u))
               << "\"/>\n";
    os << "    </Outputs>\n";
    if (u.model_exchange()) {
        os << "    <Derivatives>\n";
        for (std::size_t i = 0; i < u.vars.size(); ++i)
            if (u.vars[i].derivative_of >= 0) os << "      <Unknown index=\"" << i + 1 << "\"/>\n";
        os << "    </Derivatives>\n";
    }
    os << "    <InitialUnknowns>\n";
    for (std::size_t i = 0; i < u.vars.size(); ++i)
        if (listed_as_output(u.vars[i]) || u.vars[i].derivative_of >= 0) os << "      <Unknown index=\"" << i + 1 << "\"/>\n";
    os << "    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n";
}

void write3(const Unit& u, std::ostream& os, const std::string& date) {
    os << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    os << "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"" << u.model_name() << "\" instantiationToken=\"" << instantiation_token(u)
       << "\" description=\"" << xml(u.description()) << "\"" << metadata(date) << " variableNamingConvention=\"structured\">\n";
    const char* state = " canGetAndSetFMUState=\"true\" canSerializeFMUState=\"true\"";
    if (u.model_exchange()) os << "  <ModelExchange modelIdentifier=\"" << u.model_name() << "\"" << state << "/>\n";
    os << "  <CoSimulation modelIdentifier=\"" << u.model_name() << "\" canHandleVariableCommunicationStepSize=\"true\"" << state << "/>\n";
    os << unit_definitions(u) << kLogCategories3 << default_experiment();
    os << "  <ModelVariables>\n";
    for (std::size_t i = 0; i < u.vars.size(); ++i) {
        const Variable& v = u.vars[i];
        const char* tag = v.type == Type::real ? "Float64" : v.type == Type::integer ? "Int64" : v.type == Type::boolean ? "Boolean" : "String";
        os << "    <" << tag << " name=\"" << xml(v.name) << "\" valueReference=\"" << i << "\"";
        if (!v.description.empty()) os << " description=\"" << xml(v.description) << "\"";
        os << " causality=\"" << causality_name(v.causality) << "\" variability=\"" << variability(v) << "\"";
        if (v.causality == Causality::parameter || (v.causality == Causality::local && v.state)) os << " initial=\"exact\"";
        if (v.causality == Causality::output || v.derivative_of >= 0) os << " initial=\"calculated\"";
        if (v.derivative_of >= 0) os << " derivative=\"" << v.derivative_of << "\"";
        if (v.type == Type::real && !v.unit.empty()) os << " unit=\"" << xml(modelica_unit(v.unit)) << "\"";
        if (v.type == Type::string) {
            os << ">\n      <Start value=\"" << xml(v.start) << "\"/>\n    </String>\n";
        } else {
            if (!v.start.empty()) os << " start=\"" << xml(v.start) << "\"";
            os << "/>\n";
        }
    }
    os << "  </ModelVariables>\n  <ModelStructure>\n";
    std::string state_refs;
    for (std::size_t i = 0; i < u.vars.size(); ++i)
        if (u.vars[i].state) state_refs += (state_refs.empty() ? "" : " ") + std::to_string(i);
    for (std::size_t i = 0; i < u.vars.size(); ++i)
        if (listed_as_output(u.vars[i]))
            os << "    <Output valueReference=\"" << i << "\" dependencies=\"" << (u.model_exchange() ? state_refs : dependencies3(u)) << "\"/>\n";
    for (std::size_t i = 0; i < u.vars.size(); ++i)
        if (u.vars[i].derivative_of >= 0) os << "    <ContinuousStateDerivative valueReference=\"" << i << "\"/>\n";
    for (std::size_t i = 0; i < u.vars.size(); ++i)
        if (listed_as_output(u.vars[i]) || u.vars[i].derivative_of >= 0) os << "    <InitialUnknown valueReference=\"" << i << "\"/>\n";
    os << "  </ModelStructure>\n</fmiModelDescription>\n";
}

void write_build3(const Unit& u, std::ostream& os, const std::vector<std::string>& sources) {
    os << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiBuildDescription fmiVersion=\"3.0\">\n";
    os << "  <BuildConfiguration modelIdentifier=\"" << u.model_name()
       << "\" description=\"C++17; every header is in sources/ (Eigen's under MPL-2.0); sources/CMakeLists.txt builds the binary.\">\n";
    os << "    <SourceFileSet language=\"C++17\">\n";
    for (const auto& s : sources) os << "      <SourceFile name=\"" << xml(s) << "\"/>\n";
    os << "      <IncludeDirectory name=\".\"/>\n";
    os << "    </SourceFileSet>\n  </BuildConfiguration>\n</fmiBuildDescription>\n";
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 3) {
        std::cerr << "usage: write_description 2|3 MODEL_DESCRIPTION [BUILD_DESCRIPTION] [--date=ISO8601] -- SOURCE_FILE...\n";
        return 2;
    }
    const std::string version = argv[1];
    std::vector<std::string> paths, sources;
    std::string date;
    bool after = false;
    for (int i = 2; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--") after = true;
        else if (!after && a.rfind("--date=", 0) == 0) date = a.substr(7);
        else (after ? sources : paths).push_back(a);
    }
    const auto unit = make_unit();
    for (const auto& v : unit->vars)
        if (v.description.empty()) {
            std::cerr << "write_description: " << unit->model_name() << ": variable " << v.name << " has no description\n";
            return 1;
        }
    std::ofstream md(paths.at(0));
    if (version == "2") {
        write2(*unit, md, date);
    } else {
        write3(*unit, md, date);
        if (paths.size() > 1) {
            std::ofstream bd(paths[1]);
            write_build3(*unit, bd, sources);
        }
    }
    return md ? 0 : 1;
}
