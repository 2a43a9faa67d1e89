// The elastic-joint data a URDF's <transmission> elements give, per joint (docs/arm.md "URDF
// transmissions"). Drake's tags on the actuator give the motor:
//   <transmission name="t1">
//     <joint name="joint1"/>
//     <actuator name="motor1"> <drake:rotor_inertia value="3.3e-5"/> <drake:gear_ratio value="100"/> </actuator>
//     <flexarm:stiffness value="1e4"/> <flexarm:joint_damping value="5"/> <flexarm:motor_damping value="0.5"/>
//   </transmission>
// J_m = N² × rotor_inertia (reflected to the joint), N = drake:gear_ratio, or where that is not given
// the standard transmission_interface <mechanicalReduction>N</mechanicalReduction> (in the actuator,
// or in the transmission itself as older URDFs have it). flexarm's own tags (stiffness K,
// transmission damping D, motor damping B_m) may sit in the transmission or in its actuator.
#pragma once

#include <map>
#include <optional>
#include <string>

namespace flexarm {

struct TransmissionData {
    std::string transmission;                 ///< its name attribute (for messages)
    std::optional<double> rotor_inertia;      ///< drake:rotor_inertia [kg·m²], motor side
    std::optional<double> gear_ratio;         ///< drake:gear_ratio N
    std::optional<double> mechanical_reduction;  ///< <mechanicalReduction> (nonzero; its sign only turns the motor the other way)
    std::optional<double> stiffness;          ///< flexarm:stiffness K [N·m/rad]
    std::optional<double> joint_damping;      ///< flexarm:joint_damping D [N·m·s/rad]
    std::optional<double> motor_damping;      ///< flexarm:motor_damping B_m [N·m·s/rad], joint side
    /// The gear ratio N: drake:gear_ratio, else <mechanicalReduction>.
    std::optional<double> ratio() const { return gear_ratio ? gear_ratio : mechanical_reduction; }
    /// N² J_rotor when both are given.
    std::optional<double> motor_inertia() const {
        if (const auto N = ratio(); rotor_inertia && N) return *N * *N * *rotor_inertia;
        return std::nullopt;
    }
};

/// The transmissions of a URDF file by joint name. Throws ValidationError("arm.urdf", ...) naming
/// the joint (or the transmission) for a value that is not a number, a rotor inertia, gear ratio or
/// stiffness that is not > 0, a damping < 0, a <mechanicalReduction> that is not a nonzero number, a
/// rotor inertia without a gear ratio (drake:gear_ratio or <mechanicalReduction>), a drake:gear_ratio
/// without a rotor inertia, a tag given twice, a transmission without a joint, and two transmissions
/// of one joint. A <mechanicalReduction> alone (the usual ROS transmission) is no error: it gives no
/// motor inertia.
std::map<std::string, TransmissionData> read_transmissions(const std::string& urdf_path);

}  // namespace flexarm
