function sc = flexarm_default_scenario()
%FLEXARM_DEFAULT_SCENARIO  The fully resolved default scenario (the lesson's benchmark).
%   SC = FLEXARM_DEFAULT_SCENARIO() returns a struct with the sections of
%   spec/schema/scenario.schema.json, every key at its default. Lists are row vectors.
%   Units are SI; see the schema for each key's unit and range.

sc = struct();
sc.name = 'benchmark';
sc.description = '';

sc.plant = struct( ...
    'link_inertia', 0.35, ...   % J_l [kg m^2]
    'link_damping', 0.08, ...   % b_l [N m s/rad]
    'motor_inertia', 0.05, ...  % J_m [kg m^2]
    'motor_damping', 0.03, ...  % b_m [N m s/rad]
    'stiffness', 40.0);         % K [N m/rad]

sc.controller = struct( ...
    'lambda', 3.0, ...          % [1/s]
    'k_s', 5.0, ...             % [N m s/rad]
    'k_pm', 120.0, ...          % [N m/rad]
    'k_dm', 4.0);               % [N m s/rad]

sc.adaptation = struct( ...
    'gamma_J', 0.40, ...
    'gamma_b', 0.15, ...
    'J_bounds', [0.05, 2.0], ...
    'b_bounds', [0.0, 2.0]);

sc.initial = struct( ...
    'J_hat', 0.18, ...
    'b_hat', 0.02, ...
    'state', [0.0, 0.0, 0.0, 0.0]);

% struct() with a cell value would build a struct array: assign the lists one by one.
sc.reference = struct();
sc.reference.amplitudes = [0.5, 0.2];
sc.reference.frequencies = [1.2, 0.4];
sc.reference.phases = zeros(1, 0);
sc.reference.offset = 0.0;

sc.sim = struct( ...
    'dt', 5.0e-4, ...           % [s]
    't_final', 12.0);           % [s]

sc.limits = struct( ...
    'max_deflection', 0.0);     % [rad], 0 disables the limit
end
