function test_profile()
%TEST_PROFILE  Schema v2 and the one-joint profile (spec/SEMANTICS.md "Profiles"), driven by
%   spec/schema/scenario.schema.json: the profile keys are the toolbox's keys with the
%   same defaults; every core key (on its own or through its section) is accepted at its
%   default, from a file and through --set, and gives the same run; any other valid value
%   gives the profile message; a value of the wrong type or range breaks that rule; a
%   core key added to the schema is handled without a change to the toolbox.
p = fxt_paths();
msg = 'supported by the C++ and Python implementations only (this one runs the one-joint profile)';
s = flexarm_schema();
fxt_true(~isempty(s.keys), 'the schema was not found or lists no keys');
def = flexarm_default_scenario();

% The profile keys of the schema are the toolbox's, with the same defaults.
profile = s.keys(~[s.keys.core]);
for i = 1:numel(profile)
    e = profile(i);
    if isempty(e.section)
        fxt_true(isfield(def, e.name), 'profile key %s is not in flexarm_default_scenario', e.dotted);
        got = def.(e.name);
    else
        fxt_true(isfield(def, e.section) && isfield(def.(e.section), e.name), ...
            'profile key %s is not in flexarm_default_scenario', e.dotted);
        got = def.(e.section).(e.name);
    end
    want = e.default;
    if isnumeric(want)
        want = reshape(want, 1, []);
        got = reshape(got, 1, []);
    end
    if ~isequal(got, want)
        error('flexarm:test', 'default of %s: toolbox %s, schema %s', e.dotted, disp(got), disp(want));
    end
end
n_profile = 0;
top = fieldnames(def);
for i = 1:numel(top)
    if isstruct(def.(top{i}))
        n_profile = n_profile + numel(fieldnames(def.(top{i})));
    else
        n_profile = n_profile + 1;
    end
end
fxt_true(n_profile == numel(profile), 'toolbox has %d profile keys, schema %d', n_profile, numel(profile));
core = s.keys([s.keys.core]);
fxt_true(numel(core) >= 30, 'only %d core keys in the schema', numel(core));
for sec = {'actuator', 'disturbance', 'sensing'}
    fxt_true(s.core_sections(strcmp(s.sections, sec{1})), 'section %s is not marked core', sec{1});
end

% Every core key at its default: accepted from JSON text and through flexarm_set; one
% scenario with all of them runs exactly like the benchmark.
all_text = {};
by_section = struct();
for i = 1:numel(core)
    e = core(i);
    text = fxt_json_default(e.default);
    fxt_true(isfield(flexarm_load_scenario(sprintf('{"%s": {"%s": %s}}', e.section, e.name, text)), 'plant'), ...
        '%s at its default not accepted', e.dotted);
    toml = text;
    sc = flexarm_set(def, e.dotted, toml);
    fxt_true(isequal(sc, def), '%s at its default through flexarm_set changed the scenario', e.dotted);
    if ~isfield(by_section, e.section)
        by_section.(e.section) = {};
    end
    by_section.(e.section){end + 1} = sprintf('"%s": %s', e.name, text);
end
% the short horizon joins the sim section (which holds core keys too: one sim object)
if ~isfield(by_section, 'sim')
    by_section.sim = {};
end
by_section.sim = [by_section.sim, {'"t_final": 0.25', '"dt": 0.0005'}];
secs = fieldnames(by_section);
for i = 1:numel(secs)
    all_text{end + 1} = sprintf('"%s": {%s}', secs{i}, strjoin(by_section.(secs{i}), ', ')); %#ok<AGROW>
end
short = '"sim": {"t_final": 0.25, "dt": 0.0005}';
with_core = flexarm_load_scenario(['{' strjoin(all_text, ', ') '}']);
plain = flexarm_load_scenario(['{' short '}']);
fxt_true(isequal(with_core, plain), 'core keys at their defaults changed the loaded scenario');
a = flexarm_simulate(with_core);
b = flexarm_simulate(plain);
fxt_true(isequal(a.summary, b.summary) && isequal(a.trace, b.trace), 'core keys at their defaults changed the run');
for sec = {'actuator', 'disturbance', 'sensing'}
    flexarm_load_scenario(sprintf('{"%s": {}}', sec{1}));
end
sc = flexarm_validate(setfield(def, 'actuator', struct('max_torque', 0)));
fxt_true(isequal(sc, flexarm_validate(def)), 'a struct with a core section at its default is not accepted');

% Any other valid value: the profile message, from a file, through --set and in a struct.
for i = 1:numel(core)
    e = core(i);
    [text, valid] = fxt_other_value(e);
    what = sprintf('%s = %s', e.dotted, text);
    json = sprintf('{"%s": {"%s": %s}}', e.section, e.name, text);
    if valid
        fxt_error([what ' (file)'], @() flexarm_load_scenario(json), 'flexarm:invalid', [e.dotted ': ' msg]);
        fxt_error([what ' (--set)'], @() flexarm_set(def, e.dotted, text), 'flexarm:invalid', [e.dotted ': ' msg]);
    else
        err = fxt_error([what ' (file)'], @() flexarm_load_scenario(json), 'flexarm:invalid', [e.dotted ': must be one of']);
        fxt_true(isempty(strfind(err.message, 'supported by')), '%s: %s', what, err.message);
    end
end
fxt_error('core key in a struct', @() flexarm_validate(setfield(def, 'sensing', struct('seed', 2))), ...
    'flexarm:invalid', ['sensing.seed: ' msg]);
fxt_error('core key in a profile section of a struct', ...
    @() flexarm_load_scenario(struct('plant', struct('joint_damping', 0.5))), 'flexarm:invalid', ['plant.joint_damping: ' msg]);

% Wrong type or range of a core key: that rule, not the profile message.
bad = {'{"plant": {"joint_damping": "x"}}', 'plant.joint_damping: must be a number'; ...
    '{"plant": {"joint_damping": [0]}}', 'plant.joint_damping: must be a number (got a list of 1)'; ...
    '{"plant": {"joint_damping": -1}}', 'plant.joint_damping: must be >= 0'; ...
    '{"plant": {"coulomb_velocity": 0}}', 'plant.coulomb_velocity: must be > 0'; ...
    '{"controller": {"stiffness": "model"}}', 'controller.stiffness: must be a number or the string "plant"'; ...
    '{"controller": {"stiffness": true}}', 'controller.stiffness: must be a number or the string "plant"'; ...
    '{"controller": {"delay_samples": 0.5}}', 'controller.delay_samples: must be a whole number'; ...
    '{"sensing": {"seed": 9007199254740993}}', 'sensing.seed: must be an integer of magnitude at most 2^53'; ...
    '{"sensing": {"seed": 1e300}}', 'sensing.seed: must be an integer of magnitude at most 2^53'; ...
    '{"adaptation": {"projection": 1}}', 'adaptation.projection: must be one of "box"'; ...
    '{"actuator": 0}', 'actuator: must be an object of keys'; ...
    '{"actuator": {"max_torq": 0}}', 'actuator.max_torq: unknown key'};
for i = 1:size(bad, 1)
    err = fxt_error(bad{i, 1}, @() flexarm_load_scenario(bad{i, 1}), 'flexarm:invalid', bad{i, 2});
    fxt_true(strncmp(err.message, bad{i, 2}, numel(bad{i, 2})), '%s: message %s', bad{i, 1}, err.message);
end
fxt_error('core key --set to 1e400', @() flexarm_set(def, 'actuator.max_torque', '1e400'), 'flexarm:invalid', ...
    'actuator.max_torque: must be a finite number');
fxt_error('core key --set to inf (text, as the ports read --set)', @() flexarm_set(def, 'actuator.max_torque', 'inf'), ...
    'flexarm:invalid', 'actuator.max_torque: must be a number');

% A core key that only the schema knows: no change to the toolbox needed.
schema = jsondecode(fileread(fullfile(p.spec, 'schema', 'scenario.schema.json')));
d = fxt_tempdir('schema');
file = fullfile(d, 'scenario.schema.json');
text = fileread(fullfile(p.spec, 'schema', 'scenario.schema.json'));
extra = '"new_option": {"type": "number", "default": 0.5, "minimum": 0, "x-profile": "core"}, ';
text = regexprep(text, '("plant"\s*:\s*\{[^{]*"properties"\s*:\s*\{)', ['$1' extra], 'once');
fid = fopen(file, 'w');
fprintf(fid, '%s', text);
fclose(fid);
fxt_true(isfield(schema.properties.plant.properties, 'stiffness'), 'schema has no plant.stiffness');
old = getenv('FLEXARM_SCHEMA');
setenv('FLEXARM_SCHEMA', file);
restore = onCleanup(@() setenv('FLEXARM_SCHEMA', old));
flexarm_load_scenario('{"plant": {"new_option": 0.5}}');
fxt_error('new core key off its default', @() flexarm_load_scenario('{"plant": {"new_option": 1}}'), ...
    'flexarm:invalid', ['plant.new_option: ' msg]);
fxt_error('new core key through --set', @() flexarm_set(def, 'plant.new_option', '2'), ...
    'flexarm:invalid', ['plant.new_option: ' msg]);
setenv('FLEXARM_SCHEMA', old);
fxt_error('without the new schema the key is unknown', @() flexarm_load_scenario('{"plant": {"new_option": 0.5}}'), ...
    'flexarm:invalid', 'plant.new_option: unknown key');
rmdir(d, 's');
end
