function sc = flexarm_validate(sc)
%FLEXARM_VALIDATE  Check every rule of spec/schema/scenario.schema.json.
%   SC = FLEXARM_VALIDATE(SC) returns the scenario in canonical form (lists as row
%   vectors of doubles) or throws an error with identifier 'flexarm:invalid' and a
%   message that begins with the dotted key and names the rule, e.g.
%       plant.stiffness: must be > 0 (got -40)
%   Rules are checked in a fixed order and the first broken one is reported.
%   Keys that spec/schema/scenario.schema.json marks "x-profile": "core" are accepted
%   at their default and removed (this implementation runs the one-joint profile);
%   at any other value they are an error. A run whose trace would hold more than
%   10,000,001 samples is refused (sim.t_final), as spec/CLI.md asks.

if ~(isstruct(sc) && isscalar(sc))
    flexarm_invalid('scenario', 'must be a struct of sections');
end
defaults = flexarm_default_scenario();
sc = flexarm_strip_core(sc, defaults);

% Structure: no unknown keys, no missing keys.
keys = fieldnames(sc);
for i = 1:numel(keys)
    if ~isfield(defaults, keys{i})
        flexarm_unknown_key(keys{i});
    end
end
dkeys = fieldnames(defaults);
for i = 1:numel(dkeys)
    key = dkeys{i};
    if ~isfield(sc, key)
        flexarm_invalid(key, 'is missing (load scenarios with flexarm_load_scenario)');
    end
    if isstruct(defaults.(key))
        if ~(isstruct(sc.(key)) && isscalar(sc.(key)))
            flexarm_invalid(key, ['must be an object of keys (got ' flexarm_fmt(sc.(key)) ')']);
        end
        sub = fieldnames(sc.(key));
        for j = 1:numel(sub)
            if ~isfield(defaults.(key), sub{j})
                flexarm_unknown_key([key '.' sub{j}]);
            end
        end
        dsub = fieldnames(defaults.(key));
        for j = 1:numel(dsub)
            if ~isfield(sc.(key), dsub{j})
                flexarm_invalid([key '.' dsub{j}], 'is missing');
            end
        end
    end
end

% Text keys.
if ~(ischar(sc.name) && (isempty(sc.name) || size(sc.name, 1) == 1))
    flexarm_invalid('name', ['must be a string (got ' flexarm_fmt(sc.name) ')']);
end
if isempty(sc.name)
    flexarm_invalid('name', 'must be a non-empty string of letters, digits, ''_'', ''.'', ''-''');
end
if any(sc.name(1) == '.-')
    flexarm_invalid('name', ['must start with a letter, digit or ''_'' (got ''' sc.name ''')']);
end
if isempty(regexp(sc.name, '^[A-Za-z0-9_][A-Za-z0-9_.-]*$', 'once'))
    flexarm_invalid('name', ['must contain only letters, digits, ''_'', ''.'', ''-'' (got ''' sc.name ''')']);
end
if ~(ischar(sc.description) && (isempty(sc.description) || size(sc.description, 1) == 1))
    flexarm_invalid('description', ['must be a string (got ' flexarm_fmt(sc.description) ')']);
end
if isempty(sc.description)
    sc.description = '';
end

% Plant, controller, adaptation gains.
sc.plant.link_inertia   = flexarm_check_positive('plant.link_inertia', sc.plant.link_inertia);
sc.plant.link_damping   = flexarm_check_nonnegative('plant.link_damping', sc.plant.link_damping);
sc.plant.motor_inertia  = flexarm_check_positive('plant.motor_inertia', sc.plant.motor_inertia);
sc.plant.motor_damping  = flexarm_check_nonnegative('plant.motor_damping', sc.plant.motor_damping);
sc.plant.stiffness      = flexarm_check_positive('plant.stiffness', sc.plant.stiffness);
sc.controller.lambda    = flexarm_check_positive('controller.lambda', sc.controller.lambda);
sc.controller.k_s       = flexarm_check_positive('controller.k_s', sc.controller.k_s);
sc.controller.k_pm      = flexarm_check_positive('controller.k_pm', sc.controller.k_pm);
sc.controller.k_dm      = flexarm_check_nonnegative('controller.k_dm', sc.controller.k_dm);
sc.adaptation.gamma_J   = flexarm_check_nonnegative('adaptation.gamma_J', sc.adaptation.gamma_J);
sc.adaptation.gamma_b   = flexarm_check_nonnegative('adaptation.gamma_b', sc.adaptation.gamma_b);

% Projection intervals and the initial estimates inside them.
sc.adaptation.J_bounds = flexarm_check_interval('adaptation.J_bounds', sc.adaptation.J_bounds, true);
sc.adaptation.b_bounds = flexarm_check_interval('adaptation.b_bounds', sc.adaptation.b_bounds, false);
sc.initial.J_hat = flexarm_check_inside('initial.J_hat', sc.initial.J_hat, sc.adaptation.J_bounds, 'adaptation.J_bounds');
sc.initial.b_hat = flexarm_check_inside('initial.b_hat', sc.initial.b_hat, sc.adaptation.b_bounds, 'adaptation.b_bounds');
sc.initial.state = flexarm_check_list('initial.state', sc.initial.state, 4);

% Reference.
amp = flexarm_check_list('reference.amplitudes', sc.reference.amplitudes, -1);
n = numel(amp);
freq = flexarm_check_list('reference.frequencies', sc.reference.frequencies, -1);
if numel(freq) ~= n
    flexarm_invalid('reference.frequencies', sprintf( ...
        'must have the same length as reference.amplitudes (%d), got %d entries', n, numel(freq)));
end
bad = find(~(freq >= 0), 1);
if ~isempty(bad)
    flexarm_invalid('reference.frequencies', ['entries must be >= 0 (got ' flexarm_fmt(freq(bad)) ')']);
end
ph = flexarm_check_list('reference.phases', sc.reference.phases, -1);
if ~isempty(ph) && numel(ph) ~= n
    flexarm_invalid('reference.phases', sprintf( ...
        'must be empty or have the same length as reference.amplitudes (%d), got %d entries', n, numel(ph)));
end
sc.reference.amplitudes = amp;
sc.reference.frequencies = freq;
sc.reference.phases = ph;
sc.reference.offset = flexarm_check_number('reference.offset', sc.reference.offset);

% Time grid.
dt = flexarm_check_positive('sim.dt', sc.sim.dt);
t_final = flexarm_check_positive('sim.t_final', sc.sim.t_final);
ratio = t_final / dt;
max_steps = 50000000;
if ~(ratio <= max_steps)
    flexarm_invalid('sim.t_final', sprintf('t_final/dt must be at most %d steps (got %s)', max_steps, flexarm_fmt(ratio)));
end
n_steps = round(ratio);
if n_steps < 1 || abs(n_steps * dt - t_final) > 1e-9 * t_final
    flexarm_invalid('sim.t_final', ['t_final/dt must be an integer (got ' flexarm_fmt(ratio) ')']);
end
max_samples = 10000001;
if n_steps + 1 > max_samples
    flexarm_invalid('sim.t_final', sprintf(['the trace would hold %d samples, %.2f GB in memory ' ...
        '(13 columns of 8 bytes); at most %d samples (t_final/dt <= %d)'], ...
        n_steps + 1, (n_steps + 1) * 13 * 8 / 1e9, max_samples, max_samples - 1));
end
omega_e = flexarm_elastic_frequency(sc.plant);
h_max = 2 * pi / (20 * omega_e);
if dt > h_max
    flexarm_invalid('sim.dt', sprintf(['must resolve the elastic mode: dt <= 2*pi/(20*omega_e) = %s s ' ...
        'for omega_e = %s rad/s (got %s)'], flexarm_fmt(h_max), flexarm_fmt(omega_e), flexarm_fmt(dt)));
end
sc.sim.dt = dt;
sc.sim.t_final = t_final;

% Safety limit.
lim = flexarm_check_nonnegative('limits.max_deflection', sc.limits.max_deflection);
d0 = abs(sc.initial.state(3) - sc.initial.state(1));
if lim > 0 && d0 > lim
    flexarm_invalid('limits.max_deflection', ['is exceeded by initial.state (|theta - q| = ' ...
        flexarm_fmt(d0) ' > ' flexarm_fmt(lim) ')']);
end
sc.limits.max_deflection = lim;
end
