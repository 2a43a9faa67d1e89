function results = run_tests(varargin)
%RUN_TESTS  Run the flexarm Octave/MATLAB tests in tests/test_*.m.
%   RUN_TESTS() runs every test, prints one line per test and a closing line
%   'N passed, N failed', and throws an error (so that octave-cli / matlab -batch exit
%   with status 1) when any test fails, naming each failure and what is off.
%   RUN_TESTS('csv', 'cli') runs only the tests whose names contain one of the words.
%   RESULTS is a struct array (name, ok, message, seconds).

here = fileparts(mfilename('fullpath'));
addpath(here);
addpath(fullfile(here, 'tests'));
files = dir(fullfile(here, 'tests', 'test_*.m'));
names = sort(cellfun(@(f) f(1:end - 2), {files.name}, 'UniformOutput', false));
if ~isempty(varargin)
    keep = false(size(names));
    for i = 1:numel(varargin)
        keep = keep | ~cellfun(@isempty, strfind(names, varargin{i}));
    end
    names = names(keep);
end
if isempty(names)
    error('flexarm:tests', 'run_tests: no tests found in %s', fullfile(here, 'tests'));
end

results = struct('name', names, 'ok', false, 'message', '', 'seconds', 0);
passed = 0;
failed = 0;
skipped = 0;
for i = 1:numel(names)
    t0 = tic;
    note = '';
    try
        fn = str2func(names{i});
        if nargout(names{i}) > 0
            note = fn();
        else
            fn();
        end
        results(i).ok = true;
    catch err
        results(i).message = err.message;
        if ~strcmp(err.identifier, 'flexarm:test') && ~isempty(err.stack)
            results(i).message = sprintf('%s (%s line %d)', err.message, err.stack(1).name, err.stack(1).line);
        end
    end
    results(i).seconds = toc(t0);
    if results(i).ok && ~isempty(note)
        skipped = skipped + 1;
        fprintf('SKIP  %-26s %6.2f s  %s\n', names{i}, results(i).seconds, note);
    elseif results(i).ok
        passed = passed + 1;
        fprintf('PASS  %-26s %6.2f s\n', names{i}, results(i).seconds);
    else
        failed = failed + 1;
        fprintf('FAIL  %-26s %6.2f s  %s\n', names{i}, results(i).seconds, results(i).message);
    end
end
if skipped > 0
    fprintf('%d passed, %d failed, %d skipped\n', passed, failed, skipped);
else
    fprintf('%d passed, %d failed\n', passed, failed);
end
if failed > 0
    bad = results(~[results.ok]);
    lines = cellfun(@(n, m) sprintf('  %s: %s', n, m), {bad.name}, {bad.message}, 'UniformOutput', false);
    error('flexarm:tests', 'run_tests: %d of %d tests failed:\n%s', failed, numel(names), strjoin(lines, sprintf('\n')));
end
if nargout == 0
    clear results;
end
end
