function [omega_e, h_max] = flexarm_elastic_frequency(p)
%FLEXARM_ELASTIC_FREQUENCY  Dominant elastic frequency of the joint (lesson section 9).
%   OMEGA_E = FLEXARM_ELASTIC_FREQUENCY(PLANT) = sqrt(K (1/J_m + 1/J_l)) [rad/s], the
%   non-zero natural frequency of the undamped two-inertia system. PLANT is the plant
%   section or a whole scenario.
%   [OMEGA_E, H_MAX] = ... also returns the largest step a scenario accepts,
%   H_MAX = 2*pi/(20*OMEGA_E) [s] (20 steps per elastic period).
if isfield(p, 'plant')
    p = p.plant;
end
omega_e = sqrt(p.stiffness .* (1 ./ p.motor_inertia + 1 ./ p.link_inertia));
h_max = 2 * pi ./ (20 * omega_e);
end
