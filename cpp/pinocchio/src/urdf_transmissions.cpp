// URDF <transmission> elements (transmissions.hpp), read with tinyxml2, the XML parser Pinocchio's
// URDF reader already depends on.
#include "flexarm/arm/transmissions.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>

#include <tinyxml2.h>

#include "flexarm/core/error.hpp"

namespace flexarm {

namespace {

/// Whether `tag` names the element `name` with or without a namespace prefix ("drake:gear_ratio").
bool is(const tinyxml2::XMLElement* e, const char* name) {
    const char* tag = e->Name();
    const char* colon = std::strrchr(tag, ':');
    return std::strcmp(colon ? colon + 1 : tag, name) == 0;
}

struct Where {
    std::string joint, transmission;
    std::string describe() const {
        return joint.empty() ? "transmission '" + transmission + "'" : "joint '" + joint + "' (transmission '" + transmission + "')";
    }
};

double number(const tinyxml2::XMLElement* e, const Where& w) {
    const char* text = e->Attribute("value");
    if (!text) throw ValidationError("arm.urdf", w.describe() + ": <" + std::string(e->Name()) + "> needs a value attribute");
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(text, &end);
    while (end && (*end == ' ' || *end == '\t')) ++end;
    if (end == text || (end && *end != '\0') || errno == ERANGE || !std::isfinite(v))
        throw ValidationError("arm.urdf", w.describe() + ": <" + std::string(e->Name()) + " value=\"" + text + "\"> is not a finite number");
    return v;
}

/// <mechanicalReduction>N</mechanicalReduction>: the element's text, a finite nonzero number.
double reduction(const tinyxml2::XMLElement* e, const Where& w) {
    const char* raw = e->GetText();
    std::string text = raw ? raw : "";
    const auto a = text.find_first_not_of(" \t\r\n"), b = text.find_last_not_of(" \t\r\n");
    text = a == std::string::npos ? "" : text.substr(a, b - a + 1);
    if (text.empty()) throw ValidationError("arm.urdf", w.describe() + ": <mechanicalReduction> needs a number as its text");
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
        throw ValidationError("arm.urdf", w.describe() + ": <mechanicalReduction>" + text + "</mechanicalReduction> is not a finite number");
    if (v == 0.0) throw ValidationError("arm.urdf", w.describe() + ": <mechanicalReduction> must be nonzero (got " + text + ")");
    return v;
}

void read_tags(const tinyxml2::XMLElement* parent, TransmissionData& t, const Where& w) {
    for (const auto* e = parent->FirstChildElement(); e; e = e->NextSiblingElement()) {
        if (std::strcmp(e->Name(), "mechanicalReduction") == 0) {
            const double v = reduction(e, w);
            if (t.mechanical_reduction) throw ValidationError("arm.urdf", w.describe() + ": <mechanicalReduction> is given twice");
            t.mechanical_reduction = v;
            continue;
        }
        struct Tag {
            const char* name;
            std::optional<double> TransmissionData::*slot;
            bool positive;
        };
        static const Tag tags[] = {{"rotor_inertia", &TransmissionData::rotor_inertia, true},
                                   {"gear_ratio", &TransmissionData::gear_ratio, true},
                                   {"stiffness", &TransmissionData::stiffness, true},
                                   {"joint_damping", &TransmissionData::joint_damping, false},
                                   {"motor_damping", &TransmissionData::motor_damping, false}};
        for (const Tag& tag : tags) {
            if (!is(e, tag.name)) continue;
            const double v = number(e, w);
            if (tag.positive ? !(v > 0.0) : !(v >= 0.0))
                throw ValidationError("arm.urdf", w.describe() + ": <" + std::string(e->Name()) + "> must be " + (tag.positive ? "> 0" : ">= 0") +
                                                      " (got " + e->Attribute("value") + ")");
            if (t.*tag.slot)
                throw ValidationError("arm.urdf", w.describe() + ": <" + std::string(e->Name()) + "> is given twice");
            t.*tag.slot = v;
        }
    }
}

}  // namespace

std::map<std::string, TransmissionData> read_transmissions(const std::string& path) {
    tinyxml2::XMLDocument doc;
    if (doc.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS)
        throw ValidationError("arm.urdf", "is not an XML file that can be read ('" + path + "'): " + (doc.ErrorStr() ? doc.ErrorStr() : ""));
    const auto* robot = doc.FirstChildElement("robot");
    if (!robot) throw ValidationError("arm.urdf", "has no <robot> element ('" + path + "')");
    std::map<std::string, TransmissionData> out;
    int index = 0;
    for (const auto* tr = robot->FirstChildElement("transmission"); tr; tr = tr->NextSiblingElement("transmission")) {
        ++index;
        Where w;
        w.transmission = tr->Attribute("name") ? tr->Attribute("name") : "#" + std::to_string(index);
        const auto* joint = tr->FirstChildElement("joint");
        if (!joint || !joint->Attribute("name") || !*joint->Attribute("name"))
            throw ValidationError("arm.urdf", w.describe() + " names no joint (<joint name=\"...\"/>)");
        w.joint = joint->Attribute("name");
        if (joint->NextSiblingElement("joint"))
            throw ValidationError("arm.urdf", w.describe() + " has more than one <joint>; flexarm reads one joint per transmission");
        TransmissionData t;
        t.transmission = w.transmission;
        read_tags(tr, t, w);
        for (const auto* act = tr->FirstChildElement("actuator"); act; act = act->NextSiblingElement("actuator")) read_tags(act, t, w);
        if (t.rotor_inertia && !t.ratio())
            throw ValidationError("arm.urdf", w.describe() + ": drake:rotor_inertia needs a gear ratio (J_m = N² J_rotor): drake:gear_ratio "
                                                  "or <mechanicalReduction> is missing");
        if (t.gear_ratio && !t.rotor_inertia)
            throw ValidationError("arm.urdf", w.describe() + ": drake:rotor_inertia and drake:gear_ratio go together (J_m = N² J_rotor); "
                                                  "drake:rotor_inertia is missing");
        if (out.count(w.joint))
            throw ValidationError("arm.urdf", "joint '" + w.joint + "' has two transmissions ('" + out[w.joint].transmission + "' and '" +
                                                  w.transmission + "')");
        out.emplace(w.joint, t);
    }
    return out;
}

}  // namespace flexarm
