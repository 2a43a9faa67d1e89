function test_invalid_cases()
%TEST_INVALID_CASES  Every case of spec/invalid/cases.json is rejected with
%   'flexarm:invalid' and a message that begins with the case's key: by the loader or
%   flexarm_validate, by the compiled backend given the raw loaded struct, and by the
%   command line (exit status 2, nothing written).
p = fxt_paths();
spec = jsondecode(fileread(fullfile(p.spec, 'invalid', 'cases.json')));
cases = spec.cases;
if isstruct(cases)
    cases = num2cell(cases);
end
fxt_true(numel(cases) >= 20, 'only %d invalid cases read', numel(cases));
compiled = fxt_compiled_backends();
out_root = fxt_tempdir('invalid');
for i = 1:numel(cases)
    c = cases{i};
    what = sprintf('invalid case %s', c.name);
    loaded = [];
    err = [];
    try
        loaded = flexarm_load_scenario(c.overlay);
        flexarm_validate(loaded);
    catch caught
        err = caught;
    end
    fxt_true(~isempty(err), '%s: accepted, expected a rejection naming %s', what, c.key);
    fxt_true(strcmp(err.identifier, 'flexarm:invalid'), '%s: error id %s (%s)', what, err.identifier, err.message);
    fxt_true(strncmp(err.message, [c.key ':'], numel(c.key) + 1), ...
        '%s: message "%s" does not begin with "%s:"', what, err.message, c.key);
    % The C++ core rejects it too when the loader let it through.
    if ~isempty(loaded)
        for b = 1:numel(compiled)
            fn = str2func(['flexarm_simulate_' compiled{b}]);
            fxt_error(sprintf('%s [%s]', what, compiled{b}), @() fn(loaded), 'flexarm:invalid', c.key);
        end
    end
    % Command line, in process: status 2 and nothing written.
    file = fullfile(out_root, [c.name '.json']);
    fid = fopen(file, 'w');
    fprintf(fid, '%s', jsonencode(c.overlay));
    fclose(fid);
    out = fullfile(out_root, ['out_' c.name]);
    [rc, text] = fxt_cli_inprocess({'run', file, '--out', out});
    fxt_true(rc == 2, '%s: command line exit status %d, expected 2 (%s)', what, rc, text);
    fxt_true(exist(out, 'dir') == 0, '%s: command line created %s', what, out);
end
rmdir(out_root, 's');
end
