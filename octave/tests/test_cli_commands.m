function test_cli_commands()
%TEST_CLI_COMMANDS  The commands and options of spec/CLI.md: --help, usage errors (exit 2),
%   scenario list / show / validate, built-in names, file kinds by extension in any letter
%   case, regular files only, the 1 MiB cap, --set rules, the step and trace limits, the
%   13 trace columns, and nan/inf spelling in the CSV.
p = fxt_paths();
d = fxt_tempdir('commands');
old = pwd();
back = onCleanup(@() cd(old));
cd(d);
short = {'--set', 'sim.t_final=0.05'};

[rc, text] = fxt_cli_inprocess({'--help'});
fxt_true(rc == 0 && ~isempty(strfind(text, 'usage: flexarm run')), '--help: rc %d, stdout %s', rc, text);
[rc, text] = fxt_cli_inprocess({'-h'});
fxt_true(rc == 0 && ~isempty(strfind(text, 'scenario list')), '-h: rc %d', rc);
[rc, text] = fxt_cli_inprocess({'run', '--help'});
fxt_true(rc == 0 && ~isempty(strfind(text, 'usage:')), 'run --help: rc %d', rc);

usage = {{}, {'frobnicate'}, {'--bogus'}, {'run', '--set'}, {'run', '--out'}, {'run', '--out='}, ...
    {'run', '--bogus'}, {'run', 'benchmark', 'soft_joint'}, {'run', '--set', 'plant.stiffness'}, ...
    {'run', '--set', '=3'}, {'run', '--backend', 'gpu'}, {'scenario'}, {'scenario', 'frobnicate'}, ...
    {'scenario', 'validate'}, {'scenario', 'validate', 'a', 'b'}, {'scenario', 'list', 'x'}, ...
    {'scenario', 'show', 'a', 'b'}, {'scenario', 'show', '--set', 'x=1'}};
for i = 1:numel(usage)
    [rc, text] = fxt_cli_inprocess(usage{i});
    fxt_true(rc == 2, 'usage error {%s}: rc %d, expected 2 (%s)', strjoin(usage{i}, ' '), rc, text);
end
fxt_true(isempty(dir(d)) || numel(dir(d)) == 2, 'a usage error wrote into the working folder');
[rc, text] = fxt_wrapper_text(d, 'run --bogus');
lines = strsplit(strtrim(text), sprintf('\n'));
fxt_true(rc == 2 && numel(lines) == 1 && ~isempty(strfind(text, '--bogus')), ...
    'usage error through the wrapper: rc %d, not one line naming the option:\n%s', rc, text);

% scenario list / show / validate.
[rc, text] = fxt_cli_inprocess({'scenario', 'list'});
files = dir(fullfile(p.scenarios, '*.json'));
want = sort(cellfun(@(f) f(1:end - 5), {files.name}, 'UniformOutput', false));
fxt_true(rc == 0 && isequal(strsplit(strtrim(text), sprintf('\n')), want), 'scenario list: rc %d, %s', rc, text);
for i = 1:numel(want)
    [rc, text] = fxt_cli_inprocess({'scenario', 'show', want{i}});
    fxt_true(rc == 0 && strcmp(text, fileread(fullfile(p.scenarios, [want{i} '.json']))), ...
        'scenario show %s: rc %d, text differs from spec/scenarios/json/%s.json', want{i}, rc, want{i});
end
[rc, text] = fxt_cli_inprocess({'scenario', 'show'});
fxt_true(rc == 0 && ~isempty(strfind(text, '"name": "benchmark"')), 'scenario show without SCENARIO: rc %d', rc);
[rc, text] = fxt_cli_inprocess({'scenario', 'validate', 'soft_joint'});
fxt_true(rc == 0 && strcmp(text, sprintf('soft_joint: valid\n')), 'scenario validate: rc %d, %s', rc, text);
fxt_write('bad.json', '{"plant": {"stiffness": -1}}');
[rc, text] = fxt_wrapper_text(d, 'scenario validate bad.json');
fxt_true(rc == 2 && ~isempty(strfind(text, 'plant.stiffness: must be > 0')), 'validate bad.json: rc %d, %s', rc, text);

% Built-in names; a file of that name wins.
[rc, text] = fxt_cli_inprocess([{'run', 'soft_joint', '--out', 'o1'}, short]);
fxt_true(rc == 0 && ~isempty(strfind(text, 'soft_joint: ok')), 'run soft_joint: rc %d, %s', rc, text);
fxt_write('soft_joint', '{}');
fxt_error('a file named soft_joint wins over the built-in', @() flexarm_load_scenario('soft_joint'), ...
    'flexarm:invalid', 'soft_joint: unknown scenario file kind');
delete('soft_joint');
fxt_error('unknown name', @() flexarm_load_scenario('no_such_scenario'), 'flexarm:invalid', ...
    'no_such_scenario: no such file or built-in scenario');

% File kinds: the extension decides, in any letter case. These errors through the command line
% (exit 2, one line, nothing written): spec/invalid/cli_cases.json in the contract suite.
bench = fileread(fullfile(p.scenarios, 'benchmark.json'));
for ext = {'.json', '.JSON', '.Json'}
    fxt_write(['s' ext{1}], bench);
    [rc, text] = fxt_cli_inprocess({'scenario', 'validate', ['s' ext{1}]});
    fxt_true(rc == 0, 'extension %s: rc %d (%s)', ext{1}, rc, text);
end
fxt_write('s.txt', bench);
fxt_write('s.TOML', 'name = "x"');
checks = {
    's.txt', 's.txt: unknown scenario file kind ''.txt'''
    's.TOML', 's.TOML: TOML is not read'
    fullfile(p.spec, 'scenarios', 'soft_joint.toml'), fullfile('spec', 'scenarios', 'json', 'soft_joint.json')
    d, 'must be a regular file (got a folder)'
    '/dev/zero', '/dev/zero: must be a regular file (got a device)'
    };
[st, ~] = system(sprintf('mkfifo ''%s''', fullfile(d, 'fifo.json')));
if st == 0
    checks(end + 1, :) = {'fifo.json', 'fifo.json: must be a regular file (got a FIFO)'};
end
for i = 1:size(checks, 1)
    fxt_error(checks{i, 1}, @() flexarm_load_scenario(checks{i, 1}), 'flexarm:invalid', checks{i, 2});
end

% Size: 1 MiB is read, one byte more is refused.
body = '{"name": "big"}';
fxt_write('mib.json', [body repmat(' ', 1, 1048576 - numel(body))]);
[rc, text] = fxt_cli_inprocess({'scenario', 'validate', 'mib.json'});
fxt_true(rc == 0, 'a file of exactly 1 MiB is refused (%s)', text);
fxt_write('big.json', [body repmat(' ', 1, 1048577 - numel(body))]);
fxt_error('a file over 1 MiB', @() flexarm_load_scenario('big.json'), 'flexarm:invalid', 'big.json: is larger than 1 MiB');

% --set values (the ports' rule of spec/CLI.md) and the rules they meet, in process; through
% the command line (exit 2, one line, nothing written) in the contract suite.
def = flexarm_default_scenario();
port = 'a --set value here is a number, true, false, a "string", a ''string'' or a flat list of them';
sets = {
    'plant.stiffness', '10 abc', 'plant.stiffness: must be a number (got ''10 abc'')'
    'plant.stiffness', '10 # a comment', 'plant.stiffness: must be a number (got ''10 # a comment'')'
    'plant', '{stiffness=10}', 'plant: set one key, such as plant.stiffness'
    'plant.stiffness.x', '1', 'plant.stiffness.x: must be a key such as plant.stiffness or name'
    '.stiffness', '1', '.stiffness: must be a key such as plant.stiffness or name'
    'foo', '1', 'foo: must be a key such as plant.stiffness or name'
    'plnt.stiffness', '1', 'plnt.stiffness: unknown key'
    'plant.stiffness', '[40]', 'plant.stiffness: must be a number (got a list of 1)'
    'plant.stiffness', 'inf', 'plant.stiffness: must be a number (got ''inf'')'
    'plant.stiffness', '1e400', 'plant.stiffness: must be a finite number (got 1e400)'
    'reference.offset', '9007199254740993', 'reference.offset: must be an integer of magnitude at most 2^53'
    'plant.stiffness', 'true', 'plant.stiffness: must be a number (got true)'
    'name', '123', 'name: must be a string (got 123)'
    'reference.amplitudes', '[0.5, [0.2]]', ['reference.amplitudes: ' port]
    'reference.amplitudes', sprintf('[0.5, # x\n 0.2]'), ['reference.amplitudes: ' port]
    'reference.amplitudes', '[0.5, NaN]', ['reference.amplitudes: ' port]
    'description', '"""text"""', ['description: ' port]
    'description', '{a=1}', ['description: ' port]
    'name', '"\ud800"', ['name: ' port]
    'name', '''''''x''''''', ['name: ' port]
    'actuator.max_torque', '5', 'actuator.max_torque: supported by the C++ and Python implementations only'
    'plant.stifness', '10', 'plant.stifness: unknown key (did you mean plant.stiffness?)'
    'plnt.stiffness', '10', 'plnt.stiffness: unknown key (did you mean plant.stiffness?)'
    'solver.dt', '1', 'solver.dt: unknown key'
    'sim.t_final', '5001', 'sim.t_final: the trace would hold 10002001 samples'
    'sim.t_final', '30000', 'sim.t_final: t_final/dt must be at most 50000000 steps'
    };
for i = 1:size(sets, 1)
    fxt_error(sprintf('--set %s=%s', sets{i, 1}, sets{i, 2}), ...
        @() flexarm_validate(flexarm_set(def, sets{i, 1}, sets{i, 2})), 'flexarm:invalid', sets{i, 3});
end
sc = flexarm_set(flexarm_set(def, 'name', '''my_run'''), 'reference.amplitudes', sprintf('[0.5,\n 2]'));
fxt_true(strcmp(sc.name, 'my_run') && isequal(sc.reference.amplitudes, [0.5, 2]), 'a quoted name, a list over lines');
sc = flexarm_set(def, 'description', '"caf\u00e9 \"x\""');
fxt_true(strcmp(sc.description, ['caf' char([195 169]) ' "x"']), 'a JSON string''s escapes: %s', sc.description);
sc = flexarm_set(def, 'description', '1979-05-27');
fxt_true(strcmp(sc.description, '1979-05-27'), 'a TOML date is the bare text here');
[rc, text] = fxt_wrapper_text(d, 'run --set ''plant.stiffness=10 abc'' --out o3');
fxt_true(rc == 2 && ~isempty(strfind(text, 'plant.stiffness: must be a number')), ...
    'a --set error through the wrapper: rc %d\n%s', rc, text);
fxt_true(exist(fullfile(d, 'o3'), 'dir') == 0, 'invalid --set wrote o3');
% the commit comes from the wrapper (git's HEAD of the source tree) in FLEXARM_COMMIT; a value that
% is not 40 hex digits is written null (the o5 run below)
old_commit = getenv('FLEXARM_COMMIT');
sha = '0123456789abcdef0123456789abcdef01234567';
setenv('FLEXARM_COMMIT', sha);
[rc, text] = fxt_cli_inprocess({'run', '--set', ' plant.stiffness = 12 ', '--set', 'plant.stiffness=30', ...
    '--set=name=my_run', '--set', 'actuator.max_torque=0', '--set', 'sim.t_final=1e-2', '--out', 'o4'});
setenv('FLEXARM_COMMIT', 'HEAD');
[rc5, text5] = fxt_cli_inprocess({'run', '--set', 'sim.t_final=1e-3', '--out', 'o5'});
setenv('FLEXARM_COMMIT', old_commit);
fxt_true(rc5 == 0 && isempty(jsondecode(fileread(fullfile('o5', 'summary.json'))).provenance.commit), ...
    'a commit that is not 40 hex digits: rc %d (%s)', rc5, text5);
fxt_true(rc == 0, 'spaces, last-one-wins, --set=, core default: rc %d (%s)', rc, text);
fxt_true(~isempty(strfind(text, 'my_run: ok, 20 steps')), 'name or t_final not set: %s', text);

% Trace: exactly the 13 columns of spec/CLI.md; non-finite numbers as nan, inf, -inf.
lines = strsplit(strtrim(fileread(fullfile('o4', 'trace.csv'))), sprintf('\n'));
fxt_true(strcmp(lines{1}, ['t,q,q_ref,theta,J_hat,b_hat,error,q_dot,theta_dot,filtered_error,' ...
    'elastic_torque,desired_torque,motor_torque']), 'trace header %s', lines{1});
fxt_true(numel(lines) == 22 && numel(strsplit(lines{end}, ',')) == 13, 'trace shape: %d lines', numel(lines));
% The run folder says what ran (spec/CLI.md): the resolved scenario beside the trace (its JSON form
% reads back here as the scenario that ran; the TOML form is read by tests/cross_language) and
% summary.json's provenance, the overrides and the command line as given.
names = {dir('o4').name};
fxt_true(isequal(sort(names(~strncmp(names, '.', 1))), {'scenario.json', 'scenario.toml', 'summary.json', 'trace.csv'}), ...
    'run folder: %s', strjoin(names, ' '));
want = flexarm_load_scenario('benchmark');
for kv = {{'plant.stiffness', '30'}, {'name', 'my_run'}, {'sim.t_final', '1e-2'}}
    want = flexarm_set(want, kv{1}{1}, kv{1}{2});
end
want = flexarm_validate(want);
fxt_true(isequal(flexarm_load_scenario(fullfile('o4', 'scenario.json')), want), 'scenario.json does not read back as the run');
toml = fileread(fullfile('o4', 'scenario.toml'));
fxt_true(~isempty(strfind(toml, sprintf('name = "my_run"\n'))) && ~isempty(strfind(toml, sprintf('[plant]\n'))) ...
    && ~isempty(strfind(toml, sprintf('stiffness = 30.0\n'))) && ~isempty(strfind(toml, sprintf('t_final = 0.01\n'))), ...
    'scenario.toml:\n%s', toml);
prov = jsondecode(fileread(fullfile('o4', 'summary.json'))).provenance;
fxt_true(isequal(fieldnames(prov)', {'scenario', 'overrides', 'tool', 'implementation', 'version', 'commit', 'command'}), ...
    'provenance keys: %s', strjoin(fieldnames(prov)', ' '));
fxt_true(strcmp(prov.scenario, 'benchmark') && strcmp(prov.tool, 'flexarm-octave') && strcmp(prov.implementation, 'octave') ...
    && strcmp(prov.version, flexarm_version()) && strcmp(prov.commit, sha), 'provenance: %s', jsonencode(prov));
fxt_true(isequal(prov.overrides', {' plant.stiffness = 12 ', 'plant.stiffness=30', 'name=my_run', 'actuator.max_torque=0', ...
    'sim.t_final=1e-2'}), 'provenance.overrides: %s', jsonencode(prov.overrides));
fxt_true(isequal(prov.command', {'flexarm-octave', 'run', '--set', ' plant.stiffness = 12 ', '--set', 'plant.stiffness=30', ...
    '--set=name=my_run', '--set', 'actuator.max_torque=0', '--set', 'sim.t_final=1e-2', '--out', 'o4'}), ...
    'provenance.command: %s', jsonencode(prov.command));

res = struct('columns', {{'t', 'q', 'q_ref', 'theta', 'J_hat', 'b_hat', 'error'}});
res.trace = struct('t', [0; 1], 'q', [NaN; 1], 'q_ref', [Inf; 2], 'theta', [-Inf; 3], 'J_hat', [1; -NaN], ...
    'b_hat', [0; 0], 'error', [1e300; -2.5]);
flexarm_write_csv(res, 'nf.csv');
text = fileread('nf.csv');
fxt_true(strcmp(text, sprintf('t,q,q_ref,theta,J_hat,b_hat,error\n0,nan,inf,-inf,1,0,1.0000000000000001e+300\n1,1,2,3,nan,0,-2.5\n')), ...
    'non-finite spelling:\n%s', text);
cd(old);
rmdir(d, 's');
end
