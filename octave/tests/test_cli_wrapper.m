function test_cli_wrapper()
%TEST_CLI_WRAPPER  The bash wrapper octave/flexarm: exit statuses 0 and 3 reach the shell
%   (3 with the .m backend); trace.csv and summary.json are written into a folder whose path
%   holds a space (and match the golden head), no temporary file is left. Exit 2 with one line
%   on stderr (no exit noise of Octave's) and nothing written is the contract suite's for every
%   CLI: tests/cross_language/test_cli_contract.py::test_cli_case (spec/invalid/cli_cases.json:
%   an unknown option, the --set cases) and test_agreement.py's invalid cases through each CLI.
p = fxt_paths();
if ispc()
    return;
end
out_root = fxt_tempdir('cli');
dir_ok = fullfile(out_root, 'ok dir');
[rc, text] = fxt_run_wrapper(sprintf('run --set sim.t_final=0.1 --out ''%s''', dir_ok));
fxt_true(rc == 0, 'short benchmark: exit status %d, expected 0:\n%s', rc, text);
csv = fullfile(dir_ok, 'trace.csv');
js = fullfile(dir_ok, 'summary.json');
fxt_true(exist(csv, 'file') == 2 && exist(js, 'file') == 2, 'short benchmark: trace.csv or summary.json missing');
left = dir(fullfile(dir_ok, '.*tmp'));
fxt_true(isempty(left), 'short benchmark: temporary file %s left behind', strjoin({left.name}, ', '));
s = jsondecode(fileread(js));
g = fxt_golden('benchmark');
fxt_true(s.steps == 200 && strcmp(s.status, 'ok'), 'short benchmark: summary steps %d, status %s', s.steps, s.status);
fxt_close('short benchmark: J_hat_final vs golden head', s.J_hat_final, g.head(end, 6), g.tolerance.trace_abs);
fid = fopen(csv, 'r');
header = fgetl(fid);
fclose(fid);
fxt_true(strncmp(header, 't,q,q_ref,theta,J_hat,b_hat,error', 33), 'short benchmark: CSV header %s', header);

dir_stop = fullfile(out_root, 'stop');
[rc, text] = fxt_run_wrapper(sprintf('run --set limits.max_deflection=0.02 --backend m --out ''%s''', dir_stop));
fxt_true(rc == 3, 'deflection limit: exit status %d, expected 3:\n%s', rc, text);
s = jsondecode(fileread(fullfile(dir_stop, 'summary.json')));
fxt_true(strcmp(s.status, 'deflection_limit'), 'deflection limit: status %s', s.status);
rows = numel(strsplit(strtrim(fileread(fullfile(dir_stop, 'trace.csv'))), sprintf('\n')));
fxt_true(rows == s.steps + 2, 'deflection limit: CSV has %d lines, expected steps + 2 = %d', rows, s.steps + 2);
rmdir(out_root, 's');
end
