function note = test_cli_signals()
%TEST_CLI_SIGNALS  SIGTERM and SIGINT sent to the wrapper octave/flexarm while the files are
%   written: the wrapper hands the signal to Octave,
%   exits 143 or 130 only after Octave has exited, and neither the output folder nor a
%   temporary folder is left. SIGKILL of the wrapper (which cannot be handed on): Octave
%   notices and publishes nothing.
note = '';
if ispc() || system('command -v ps >/dev/null 2>&1') ~= 0
    note = 'needs a POSIX shell and ps';
    return;
end
p = fxt_paths();
helper = fullfile(p.tests, 'fxt_kill.sh');
root = fxt_tempdir('signals');
% SIGTERM and SIGINT during the simulation: the contract suite (tests/cross_language/test_cli_contract.py,
% test_a_signal_publishes_nothing_and_leaves_no_temporary_file) sends them to octave/flexarm too.
cases = {
    'TERM', 'write', '--set sim.t_final=1000', 143
    'INT', 'write', '--set sim.t_final=1000', 130
    'KILL', 'sim', '--backend m --set sim.t_final=20', 137
    };
for i = 1:size(cases, 1)
    out = fullfile(root, sprintf('out%d', i));
    [st, text] = system(sprintf('''%s'' %s %s ''%s'' %s', helper, cases{i, 1}, cases{i, 2}, out, cases{i, 3}));
    what = sprintf('SIG%s during %s', cases{i, 1}, cases{i, 2});
    fxt_true(st == 0, '%s: helper failed:\n%s', what, text);
    v = regexp(text, 'rc=(\d+) child_left=(\d) tmp_seen=(\d)', 'tokens', 'once');
    fxt_true(~isempty(v), '%s: helper printed %s', what, text);
    fxt_true(str2double(v{1}) == cases{i, 4}, '%s: wrapper exit status %s, expected %d', what, v{1}, cases{i, 4});
    fxt_true(strcmp(v{2}, '0'), '%s: Octave still runs after the wrapper exited', what);
    if strcmp(cases{i, 2}, 'write')
        fxt_true(strcmp(v{3}, '1'), '%s: the temporary folder never appeared', what);
    end
    left = dir(root);
    left = setdiff({left.name}, {'.', '..'});
    fxt_true(isempty(left), '%s: left %s', what, strjoin(left, ', '));
end
rmdir(root, 's');
end
